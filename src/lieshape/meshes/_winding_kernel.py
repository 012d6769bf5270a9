"""Fused numba kernel for one frame of ``lie-winding`` (``meshes.winding.WindingInterpolation.corners``).

One loop over the elements with scalar intermediates: the twist R_a(t Phi) and the swing exp(t w) as unit
quaternions, the straight stretch (1 - t) I + t U, the chord correction, and the centroid's screw path exp(t xi)
(SE(3), with the V matrix). The group algebra is ``groups.kernels``' (the series and thresholds of ``groups.se3``);
``tests/meshes/test_winding.py`` compares the kernel with the numpy reference ``corners_reference``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..groups.kernel_cache import guard
from ..groups.kernels import (
    quaternion_about,
    quaternion_exp,
    quaternion_matrix,
    quaternion_multiply,
    quaternion_to_rotvec,
    se3_exp,
    se3_log,
    sin_cos1,
)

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


@njit(cache=True)
def least_swing(b, J, axis, tie_weight, out):
    """Unit quaternions (m, 4) into ``out``: per element the rotation taking b onto the direction c of J b with the
    least swing about ``axis``, blended towards Horn's trace form of J as b turns parallel to the axis -- the
    numpy ``winding._least_swing_reference`` in one pass: the great circle q(x) = x0 q0 + x1 (c, 0) q0 (q0 the
    shortest arc), the 2 x 2 form perp (q_w^2 + (q_v . a)^2) + (tie_weight + (1 - perp) / 3) q^T N(J) q with
    perp = |b x a|^2, and its top eigenvector in closed form."""
    m = b.shape[0]
    q = np.empty((2, 4))
    N = np.empty((4, 4))
    Nq = np.empty(4)
    h = np.empty((2, 2))
    for i in range(m):
        b0, b1, b2 = b[i, 0], b[i, 1], b[i, 2]
        c0 = J[i, 0, 0] * b0 + J[i, 0, 1] * b1 + J[i, 0, 2] * b2
        c1 = J[i, 1, 0] * b0 + J[i, 1, 1] * b1 + J[i, 1, 2] * b2
        c2 = J[i, 2, 0] * b0 + J[i, 2, 1] * b1 + J[i, 2, 2] * b2
        nc = math.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
        if nc > 0.0:
            c0, c1, c2 = c0 / nc, c1 / nc, c2 / nc
        # q0: the shortest arc from b to c (a half turn about a perpendicular axis when c = -b)
        d = b0 * c0 + b1 * c1 + b2 * c2
        if 1.0 + d < 1e-12:
            if abs(b0) < 0.9:
                x0, x1, x2 = 0.0, b2, -b1  # b x (1, 0, 0)
            else:
                x0, x1, x2 = -b2, 0.0, b0  # b x (0, 1, 0)
            q[0, 0], q[0, 1], q[0, 2], q[0, 3] = x0, x1, x2, 0.0
        else:
            q[0, 0], q[0, 1], q[0, 2], q[0, 3] = b1 * c2 - b2 * c1, b2 * c0 - b0 * c2, b0 * c1 - b1 * c0, 1.0 + d
        nq = math.sqrt(q[0, 0] ** 2 + q[0, 1] ** 2 + q[0, 2] ** 2 + q[0, 3] ** 2)
        for j in range(4):
            q[0, j] /= nq
        q[1, 0], q[1, 1], q[1, 2], q[1, 3] = quaternion_multiply(c0, c1, c2, 0.0, q[0, 0], q[0, 1], q[0, 2], q[0, 3])
        # Horn's trace form of J in (x, y, z, w) order (groups.quaternions.trace_form)
        xx, xy, xz = J[i, 0, 0], J[i, 0, 1], J[i, 0, 2]
        yx, yy, yz = J[i, 1, 0], J[i, 1, 1], J[i, 1, 2]
        zx, zy, zz = J[i, 2, 0], J[i, 2, 1], J[i, 2, 2]
        N[0, 0], N[0, 1], N[0, 2], N[0, 3] = xx - yy - zz, xy + yx, zx + xz, zy - yz
        N[1, 0], N[1, 1], N[1, 2], N[1, 3] = xy + yx, -xx + yy - zz, yz + zy, xz - zx
        N[2, 0], N[2, 1], N[2, 2], N[2, 3] = zx + xz, yz + zy, -xx - yy + zz, yx - xy
        N[3, 0], N[3, 1], N[3, 2], N[3, 3] = zy - yz, xz - zx, yx - xy, xx + yy + zz
        for u in range(2):
            for r in range(4):
                Nq[r] = N[r, 0] * q[u, 0] + N[r, 1] * q[u, 1] + N[r, 2] * q[u, 2] + N[r, 3] * q[u, 3]
            for v in range(2):
                h[v, u] = q[v, 0] * Nq[0] + q[v, 1] * Nq[1] + q[v, 2] * Nq[2] + q[v, 3] * Nq[3]
        a0, a1, a2 = axis[i, 0], axis[i, 1], axis[i, 2]
        p0, p1, p2 = b1 * a2 - b2 * a1, b2 * a0 - b0 * a2, b0 * a1 - b1 * a0
        perp = p0 * p0 + p1 * p1 + p2 * p2
        tie = tie_weight + (1.0 - perp) / 3.0
        w0, w1 = q[0, 3], q[1, 3]
        v0 = q[0, 0] * a0 + q[0, 1] * a1 + q[0, 2] * a2
        v1 = q[1, 0] * a0 + q[1, 1] * a1 + q[1, 2] * a2
        k00 = perp * (w0 * w0 + v0 * v0) + tie * h[0, 0]
        k11 = perp * (w1 * w1 + v1 * v1) + tie * h[1, 1]
        k01 = perp * (w0 * w1 + v0 * v1) + tie * h[1, 0]
        # the top eigenvector of [[k00, k01], [k01, k11]]: (lam - k11, k01) or (k01, lam - k00), the longer
        half = 0.5 * (k00 - k11)
        lam = 0.5 * (k00 + k11) + math.sqrt(half * half + k01 * k01)
        if k00 >= k11:
            e0, e1 = lam - k11, k01
        else:
            e0, e1 = k01, lam - k00
        if e0 == 0.0 and e1 == 0.0:
            e0 = 1.0
        o0 = e0 * q[0, 0] + e1 * q[1, 0]
        o1 = e0 * q[0, 1] + e1 * q[1, 1]
        o2 = e0 * q[0, 2] + e1 * q[1, 2]
        o3 = e0 * q[0, 3] + e1 * q[1, 3]
        no = math.sqrt(o0 * o0 + o1 * o1 + o2 * o2 + o3 * o3)
        if o3 < 0.0:
            no = -no
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = o0 / no, o1 / no, o2 / no, o3 / no
    return out


@njit(cache=True)
def winding_frames(q, axis, phi, shift, J, normals, c0, c1, swing, U, xi):
    """Steps 3, 4 and 6 of ``WindingInterpolation`` per element from its least-swing quaternion q (m, 4), twist
    angle phi about ``axis`` and the shift referring it to the centroid: Q = R_a(shift) R(q); into ``swing`` the
    rotation vector of R_a(-phi - shift) Q = R_a(-phi) R(q); into ``U`` the stretch Q^T J, J with its normal column
    replaced by Q n for triangles (``normals`` (m, 3) their rest unit normals, (0, 3) for tets); into ``xi`` the
    SE(3) log of the centroid's motion (Q, c1 - Q c0)."""
    m = q.shape[0]
    tri = normals.shape[0] == m and m > 0
    Jn = np.empty((3, 3))
    for i in range(m):
        a0, a1, a2 = axis[i, 0], axis[i, 1], axis[i, 2]
        qx, qy, qz, qw = q[i, 0], q[i, 1], q[i, 2], q[i, 3]
        sx, sy, sz, sw = quaternion_about(-phi[i], a0, a1, a2)
        px, py, pz, pw = quaternion_multiply(sx, sy, sz, sw, qx, qy, qz, qw)
        if pw < 0.0:
            px, py, pz, pw = -px, -py, -pz, -pw
        swing[i, 0], swing[i, 1], swing[i, 2], _ = quaternion_to_rotvec(px, py, pz, pw)
        sx, sy, sz, sw = quaternion_about(shift[i], a0, a1, a2)
        rx, ry, rz, rw = quaternion_multiply(sx, sy, sz, sw, qx, qy, qz, qw)
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = quaternion_matrix(rx, ry, rz, rw)
        for r in range(3):
            for s in range(3):
                Jn[r, s] = J[i, r, s]
        if tri:
            n0, n1, n2 = normals[i, 0], normals[i, 1], normals[i, 2]
            g0 = r00 * n0 + r01 * n1 + r02 * n2 - (Jn[0, 0] * n0 + Jn[0, 1] * n1 + Jn[0, 2] * n2)
            g1 = r10 * n0 + r11 * n1 + r12 * n2 - (Jn[1, 0] * n0 + Jn[1, 1] * n1 + Jn[1, 2] * n2)
            g2 = r20 * n0 + r21 * n1 + r22 * n2 - (Jn[2, 0] * n0 + Jn[2, 1] * n1 + Jn[2, 2] * n2)
            for s in range(3):
                ns = normals[i, s]
                Jn[0, s] += g0 * ns
                Jn[1, s] += g1 * ns
                Jn[2, s] += g2 * ns
        for s in range(3):
            U[i, 0, s] = r00 * Jn[0, s] + r10 * Jn[1, s] + r20 * Jn[2, s]
            U[i, 1, s] = r01 * Jn[0, s] + r11 * Jn[1, s] + r21 * Jn[2, s]
            U[i, 2, s] = r02 * Jn[0, s] + r12 * Jn[1, s] + r22 * Jn[2, s]
        x0, x1, x2 = c0[i, 0], c0[i, 1], c0[i, 2]
        d0 = c1[i, 0] - (r00 * x0 + r01 * x1 + r02 * x2)
        d1 = c1[i, 1] - (r10 * x0 + r11 * x1 + r12 * x2)
        d2 = c1[i, 2] - (r20 * x0 + r21 * x1 + r22 * x2)
        xi[i, 0], xi[i, 1], xi[i, 2], xi[i, 3], xi[i, 4], xi[i, 5] = se3_log(
            r00, r01, r02, r10, r11, r12, r20, r21, r22, d0, d1, d2
        )
    return swing, U, xi


guard(__name__)
