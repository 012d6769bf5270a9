"""Fused numba kernel for one frame of ``lie-winding`` (``meshes.winding.WindingInterpolation.corners``).

One loop over the elements with scalar intermediates: the twist R_a(t Phi) and the swing exp(t w) as unit
quaternions, the straight stretch (1 - t) I + t U, the chord correction, and the centroid's screw path exp(t xi)
(SE(3), with the V matrix). The group algebra is ``groups.kernels``' (the series and thresholds of ``groups.se3``);
``tests/meshes/test_winding.py`` compares the kernel with the numpy reference ``corners_reference``.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ..groups.kernel_cache import guard
from ..groups.kernels import quaternion_about, quaternion_exp, quaternion_matrix, quaternion_multiply, se3_exp, sin_cos1

_CHUNK = 1024  # elements per parallel task; the placement sums are per chunk, then added in chunk order


@njit(cache=True, parallel=True)
def winding_corners(t, Phi, axis, w_swing, stretched, offsets, rate, r_centre, xi, c0, placed, out, weights,
                    labels, placement):  # fmt: skip
    """Corners (m, k, 3) of every element at t into ``out`` (see ``WindingInterpolation.corners``), and per
    component the placement's weighted corner sum ``sum_i weights_i sum_v corner_iv`` into ``placement``
    (n_components, 3; element i's component ``labels[i]``). The chord terms are rebuilt per corner from
    ``rate`` and ``r_centre`` (cheaper than reading them: the loop is memory-bound); elements not ``placed``
    keep their rest centroid, which the Poisson right-hand side does not see. ``offsets`` (m, k - 1, 3) are the
    first corners' offsets e_v from the centroid and ``stretched`` their images U e_v (the last corner's are
    minus their sums): (1 - t) e_v + t U e_v is the straight stretch, with less to read than U and e.
    Chunks of ``_CHUNK`` elements in parallel, each with its own placement sums, added in chunk order: the same
    bits at any thread count."""
    m = offsets.shape[0]
    chunks = (m + _CHUNK - 1) // _CHUNK
    partial = np.zeros((chunks, placement.shape[0], 3))
    for c in prange(chunks):
        _winding_chunk(t, Phi, axis, w_swing, stretched, offsets, rate, r_centre, xi, c0, placed, out, weights,
                       labels, partial[c], c * _CHUNK, min(m, (c + 1) * _CHUNK))  # fmt: skip
    placement[:] = 0.0
    for c in range(chunks):
        for j in range(placement.shape[0]):
            for a in range(3):
                placement[j, a] += partial[c, j, a]
    return out


@njit(cache=True)
def _winding_chunk(t, Phi, axis, w_swing, stretched, offsets, rate, r_centre, xi, c0, placed, out, weights,
                   labels, placement, lo, hi):  # fmt: skip
    """Elements lo..hi-1 of ``winding_corners``, their placement sums added to ``placement``."""
    k = offsets.shape[1] + 1
    o, y, se, su = np.empty(3), np.empty((k, 3)), np.empty(3), np.empty(3)
    s = 1.0 - t
    for i in range(lo, hi):
        a0, a1, a2 = axis[i, 0], axis[i, 1], axis[i, 2]
        # R = R_a(t Phi) exp(t w): the product of two unit quaternions, then its matrix
        ax, ay, az, aw = quaternion_about(t * Phi[i], a0, a1, a2)
        bx, by, bz, bw = quaternion_exp(t * w_swing[i, 0], t * w_swing[i, 1], t * w_swing[i, 2])
        qx, qy, qz, qw = quaternion_multiply(ax, ay, az, aw, bx, by, bz, bw)
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = quaternion_matrix(qx, qy, qz, qw)
        g0, g1, g2 = c0[i, 0], c0[i, 1], c0[i, 2]
        if placed[i]:  # centroid: exp(t xi) applied to c0, xi = (omega, v): R_c c0 + V v
            e00, e01, e02, e10, e11, e12, e20, e21, e22, d0, d1, d2 = se3_exp(
                t * xi[i, 0], t * xi[i, 1], t * xi[i, 2], t * xi[i, 3], t * xi[i, 4], t * xi[i, 5]
            )
            g0 = e00 * c0[i, 0] + e01 * c0[i, 1] + e02 * c0[i, 2] + d0
            g1 = e10 * c0[i, 0] + e11 * c0[i, 1] + e12 * c0[i, 2] + d1
            g2 = e20 * c0[i, 0] + e21 * c0[i, 1] + e22 * c0[i, 2] + d2
        kr = rate[i]
        se[:] = 0.0
        su[:] = 0.0
        for v in range(k):
            if v < k - 1:
                e0, e1, e2 = offsets[i, v, 0], offsets[i, v, 1], offsets[i, v, 2]
                u0, u1, u2 = stretched[i, v, 0], stretched[i, v, 1], stretched[i, v, 2]
                se[0] += e0
                se[1] += e1
                se[2] += e2
                su[0] += u0
                su[1] += u1
                su[2] += u2
            else:
                e0, e1, e2 = -se[0], -se[1], -se[2]
                u0, u1, u2 = -su[0], -su[1], -su[2]
            o[0] = s * e0 + t * u0
            o[1] = s * e1 + t * u1
            o[2] = s * e2 + t * u2
            if kr != 0.0:
                along = e0 * a0 + e1 * a1 + e2 * a2
                d = kr * along
                r0 = r_centre[i, 0] + e0 - along * a0
                r1 = r_centre[i, 1] + e1 - along * a1
                r2 = r_centre[i, 2] + e2 - along * a2
                st, ct1 = sin_cos1(t * d)
                s1, c1 = sin_cos1(d)
                f1 = st - t * s1
                f2 = ct1 - t * c1
                o[0] += f1 * (a1 * r2 - a2 * r1) + f2 * r0
                o[1] += f1 * (a2 * r0 - a0 * r2) + f2 * r1
                o[2] += f1 * (a0 * r1 - a1 * r0) + f2 * r2
            y[v, 0] = r00 * o[0] + r01 * o[1] + r02 * o[2]
            y[v, 1] = r10 * o[0] + r11 * o[1] + r12 * o[2]
            y[v, 2] = r20 * o[0] + r21 * o[1] + r22 * o[2]
        for v in range(k):
            out[i, v, 0] = y[v, 0] + g0
            out[i, v, 1] = y[v, 1] + g1
            out[i, v, 2] = y[v, 2] + g2
        w = weights[i]
        if w != 0.0:
            j = labels[i]
            s0, s1, s2 = k * g0, k * g1, k * g2
            for v in range(k):
                s0 += y[v, 0]
                s1 += y[v, 1]
                s2 += y[v, 2]
            placement[j, 0] += w * s0
            placement[j, 1] += w * s1
            placement[j, 2] += w * s2


@njit(cache=True)
def ring_moments(indptr, indices, points, values):
    """Per row i of a CSR pattern (its entries j in the row's order): ``G_i = sum dp dp^T`` and ``g_i = sum dp dv``
    with dp = points_j - points_i, dv = values_j - values_i, and each entry's |dp|^2 (for the Tikhonov scale) --
    the moments of ``winding.angle_gradient`` without its (entries, 3, 3) temporaries."""
    m = indptr.shape[0] - 1
    G = np.zeros((m, 3, 3))
    g = np.zeros((m, 3))
    d2 = np.empty(indices.shape[0])
    dp = np.empty(3)
    for i in range(m):
        for t in range(indptr[i], indptr[i + 1]):
            j = indices[t]
            for a in range(3):
                dp[a] = points[j, a] - points[i, a]
            dv = values[j] - values[i]
            for a in range(3):
                for b in range(3):
                    G[i, a, b] += dp[a] * dp[b]
                g[i, a] += dp[a] * dv
            d2[t] = dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2]
    return G, g, d2


guard(__name__)
