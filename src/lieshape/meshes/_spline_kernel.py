"""Fused numba kernels for one frame of ``lie-spline`` (``meshes.spline.MeshSpline``).

``spline_corners`` writes the corners (m, k, 3) of every element's N(tau) = K exp(tau X) exp(h), h = a (d W0 - X) +
b (d W1 - X) (the segment's geodesic and its Hermite correction, eq. 2.5-2.6 lifted), in one loop over the elements
with every intermediate a scalar: the two exponentials per factor (SE(3), the scaled shear), composed with the key
element, the scaled shear inverted and decoded with the canonical edge matrix C, the corners placed by the rigid
part. It is ``fast_frames``' kernel with a second exponential, from the same ``groups.kernels`` algebra.

``place_components`` is ``PoissonReconstructor.__call__``'s placement for weights that change every frame: per
free component the weighted mean of corner minus vertex, unit weights where a component has no positive weight.
``tests/meshes/test_spline.py`` compares both with the numpy reference (``MeshSpline.elements``, ``decode``, the
reconstructor).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..groups.kernel_cache import guard
from ..groups.kernels import (
    decode_tet,
    decode_tri,
    first_corner,
    rigid_compose,
    rotate_edges_tet,
    rotate_edges_tri,
    se3_exp,
    upper_times_tet,
    upper_times_tri,
)
from ..groups.shear_kernels import scaled_shear_exp_tet, scaled_shear_exp_tri


@njit(cache=True, inline="always")
def _rigid_two(E, i, y, h):
    """Top 3 rows of E_i @ SE3.exp(y[:6]) @ SE3.exp(h[:6]) as 12 scalars (R row-major, then d)."""
    e = se3_exp(y[0], y[1], y[2], y[3], y[4], y[5])
    g = rigid_compose(
        E[i, 0, 0], E[i, 0, 1], E[i, 0, 2], E[i, 1, 0], E[i, 1, 1], E[i, 1, 2],
        E[i, 2, 0], E[i, 2, 1], E[i, 2, 2], E[i, 0, 3], E[i, 1, 3], E[i, 2, 3],
        e[0], e[1], e[2], e[3], e[4], e[5], e[6], e[7], e[8], e[9], e[10], e[11],
    )  # fmt: skip
    f = se3_exp(h[0], h[1], h[2], h[3], h[4], h[5])
    return rigid_compose(
        g[0], g[1], g[2], g[3], g[4], g[5], g[6], g[7], g[8], g[9], g[10], g[11],
        f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7], f[8], f[9], f[10], f[11],
    )  # fmt: skip


@njit(cache=True)
def spline_corners(E, A, s, X, W0, W1, tau, a, b, d, C, out):
    """Corners (m, k, 3) into ``out`` of K_i exp(tau X_i) exp(a (d W0_i - X_i) + b (d W1_i - X_i)) for the key
    elements (E, A, s) (triangles: A (m, 2, 2); tets: (m, 3, 3)) and tangents X, W0, W1 (m, 9 or 12). With
    a = b = 0 the correction is exactly the identity (the extrapolation along one velocity)."""
    m, dim = X.shape[0], X.shape[1]
    y, h = np.empty(dim), np.empty(dim)
    tri = dim == 9
    for i in range(m):
        for j in range(dim):
            x = X[i, j]
            y[j] = tau * x
            h[j] = a * (d * W0[i, j] - x) + b * (d * W1[i, j] - x)
        r00, r01, r02, r10, r11, r12, r20, r21, r22, d0, d1, d2 = _rigid_two(E, i, y, h)
        p0, p1, p2 = first_corner(r00, r01, r02, r10, r11, r12, r20, r21, r22, d0, d1, d2)
        out[i, 0, 0], out[i, 0, 1], out[i, 0, 2] = p0, p1, p2
        if tri:
            # (A s exp(Y) exp(H))^-1 C = exp(-H) exp(-Y) (A s)^-1 C
            u00, u01, u11 = scaled_shear_exp_tri(-y[6], -y[7], -y[8])
            w00, w01, w11 = scaled_shear_exp_tri(-h[6], -h[7], -h[8])
            b00, b01, b10, b11 = decode_tri(
                A[i, 0, 0], A[i, 0, 1], A[i, 1, 1], s[i], C[0, 0], C[0, 1], C[1, 0], C[1, 1]
            )
            b00, b01, b10, b11 = upper_times_tri(u00, u01, u11, b00, b01, b10, b11)
            v00, v01, v10, v11 = upper_times_tri(w00, w01, w11, b00, b01, b10, b11)
            f0, f1, f2, g0, g1, g2 = rotate_edges_tri(v00, v01, v10, v11, r00, r01, r02, r10, r11, r12)
            out[i, 1, 0], out[i, 1, 1], out[i, 1, 2] = p0 + f0, p1 + f1, p2 + f2
            out[i, 2, 0], out[i, 2, 1], out[i, 2, 2] = p0 + g0, p1 + g1, p2 + g2
        else:
            u = scaled_shear_exp_tet(-y[6], -y[7], -y[8], -y[9], -y[10], -y[11])
            w = scaled_shear_exp_tet(-h[6], -h[7], -h[8], -h[9], -h[10], -h[11])
            q = decode_tet(
                A[i, 0, 0], A[i, 0, 1], A[i, 0, 2], A[i, 1, 1], A[i, 1, 2], A[i, 2, 2], s[i],
                C[0, 0], C[0, 1], C[0, 2], C[1, 0], C[1, 1], C[1, 2], C[2, 0], C[2, 1], C[2, 2],
            )  # fmt: skip
            q = upper_times_tet(u[0], u[1], u[2], u[3], u[4], u[5],
                                q[0], q[1], q[2], q[3], q[4], q[5], q[6], q[7], q[8])  # fmt: skip
            v = upper_times_tet(w[0], w[1], w[2], w[3], w[4], w[5],
                                q[0], q[1], q[2], q[3], q[4], q[5], q[6], q[7], q[8])  # fmt: skip
            f = rotate_edges_tet(v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8],
                                 r00, r01, r02, r10, r11, r12, r20, r21, r22)  # fmt: skip
            out[i, 1, 0], out[i, 1, 1], out[i, 1, 2] = p0 + f[0], p1 + f[1], p2 + f[2]
            out[i, 2, 0], out[i, 2, 1], out[i, 2, 2] = p0 + f[3], p1 + f[4], p2 + f[5]
            out[i, 3, 0], out[i, 3, 1], out[i, 3, 2] = p0 + f[6], p1 + f[7], p2 + f[8]
    return out


@njit(cache=True)
def place_components(x, corners, F, weights, labels, n_components):
    """Shift each free component of x (n, 3) (element i's component ``labels[i]``, -1 for none) by the mean of
    corner minus vertex over its elements' corners weighted by ``weights`` (m,), or unweighted where the
    component's weights are all 0: the placement of ``PoissonReconstructor.__call__``. x changes in place."""
    m, k = F.shape
    acc = np.zeros((n_components, 3))
    plain = np.zeros((n_components, 3))
    total = np.zeros(n_components)
    count = np.zeros(n_components)
    for i in range(m):
        c = labels[i]
        if c < 0:
            continue
        w = weights[i]
        for v in range(k):
            r = F[i, v]
            for j in range(3):
                g = corners[i, v, j] - x[r, j]
                plain[c, j] += g
                if w > 0:
                    acc[c, j] += w * g
            if w > 0:
                total[c] += w
            count[c] += 1.0
    shift = np.empty((n_components, 3))
    for c in range(n_components):
        for j in range(3):
            shift[c, j] = acc[c, j] / total[c] if total[c] > 0 else plain[c, j] / count[c]
    return shift


guard(__name__)
