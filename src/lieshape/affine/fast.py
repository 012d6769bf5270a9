"""Fused numba kernels for Lie interpolation of affine maps: a fast path for ``lie.lie_path`` and
``lie.lie_from_identity``.

One scalar loop per map (single thread, no per-map arrays): decompose T = A S E (the RQ decomposition of
``elements.affine_maps.decompose_affine``), form the relative element p0^-1 p1 per factor, take its log, and for
every time t scale, exp, compose with p0 and write the 4x4 map A S E into a preallocated (len(t), n, 4, 4)
array (eqs. 2.2 and 2.4). The from-identity kernel skips p0. As in ``lie.affine_geodesic``, the shear and the scale
are one exponential, s A = exp(t (X + sigma I)) (``shear_kernels.triangular_exp``), so that no entry overflows
while its scale underflows, and for 1/2 < t < 3/2 the path is evaluated from its end point, p1 exp((t - 1) x)
(``lie.nearer_end``); results that are not representable become NaN (``lie.finite_or_nan``).

The group algebra (SE(3) and G_A exp and log, rigid and shear composition) is ``groups.kernels``', which mirrors
the numpy reference branch by branch; this module adds the decomposition and the output. ``tests/affine/test_fast.py``
holds the kernels to the reference (agreement to 1e-12 relative to the map norm). The only deviations are
rounding-level: libm vs numpy transcendentals, BLAS vs scalar summation order, and divided differences that the
reference evaluates twice being computed once (they are exactly symmetric in their arguments).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..groups.kernel_cache import guard
from ..groups.kernels import rigid_compose, se3_exp, se3_log
from ..groups.product import NEAR_RANGE
from ..groups.shear_kernels import scaled_shear_exp_tet, shear_between, shear_log
from .lie import _as_times, finite_or_nan

__all__ = ["lie_from_identity_fast", "lie_path_fast"]


def _prepare(T, t):
    T = np.asarray(T, dtype=float)
    batch = T.shape[:-2]
    return np.ascontiguousarray(T.reshape((-1, 4, 4))), batch, np.ascontiguousarray(_as_times(t))


def lie_path_fast(T0: np.ndarray, T1: np.ndarray, t) -> np.ndarray:
    """Maps (n, 4, 4) -> paths (len(t), n, 4, 4): ``lie.lie_path(T0, T1, t)[0]`` (eq. 2.4), fused.

    Inputs are assumed validated (finite, last row [0 0 0 1], det > 0).
    """
    T0, T1 = np.broadcast_arrays(np.asarray(T0, dtype=float), np.asarray(T1, dtype=float))
    A, batch, tt = _prepare(T0, t)
    B, _, _ = _prepare(T1, t)
    out = np.empty((len(tt), len(A), 4, 4))
    _path_kernel(A, B, tt, out)
    out = finite_or_nan(out)[0]
    return out.reshape((len(tt),) + (batch or (1,)) + (4, 4))  # one 4x4 map: (len(t), 1, 4, 4) like lie.py


def lie_from_identity_fast(T: np.ndarray, t) -> np.ndarray:
    """T_t of eq. 2.2 for maps (n, 4, 4): (len(t), n, 4, 4), i.e. ``lie.lie_from_identity(T, t)``, fused.

    Inputs are assumed validated (finite, last row [0 0 0 1], det > 0).
    """
    A, batch, tt = _prepare(T, t)
    out = np.empty((len(tt), len(A), 4, 4))
    _identity_kernel(A, tt, out)
    out = finite_or_nan(out)[0]
    return out.reshape((len(tt),) + (batch or (1,)) + (4, 4))  # one 4x4 map: (len(t), 1, 4, 4) like lie.py


# ---- decomposition T = A S E (elements.affine_maps.decompose_affine) --------------------------------------


@njit(cache=True)
def _decompose(T, i):
    # scaled by a power of 2 to a largest entry in [0.5, 1), s scaled back (decompose_affine)
    big = 0.0
    for r in range(3):
        for c in range(3):
            big = max(big, abs(T[i, r, c]))
    ex = math.frexp(big)[1]
    l00, l01, l02 = math.ldexp(T[i, 0, 0], -ex), math.ldexp(T[i, 0, 1], -ex), math.ldexp(T[i, 0, 2], -ex)
    l10, l11, l12 = math.ldexp(T[i, 1, 0], -ex), math.ldexp(T[i, 1, 1], -ex), math.ldexp(T[i, 1, 2], -ex)
    l20, l21, l22 = math.ldexp(T[i, 2, 0], -ex), math.ldexp(T[i, 2, 1], -ex), math.ldexp(T[i, 2, 2], -ex)
    n3 = math.sqrt(l20 * l20 + l21 * l21 + l22 * l22)
    q30, q31, q32 = l20 / n3, l21 / n3, l22 / n3
    u23 = l10 * q30 + l11 * q31 + l12 * q32
    p0, p1, p2 = l10 - u23 * q30, l11 - u23 * q31, l12 - u23 * q32
    again = p0 * q30 + p1 * q31 + p2 * q32  # re-orthogonalise once, as decompose_affine does
    p0, p1, p2 = p0 - again * q30, p1 - again * q31, p2 - again * q32
    u23 = u23 + again
    n2 = math.sqrt(p0 * p0 + p1 * p1 + p2 * p2)
    q20, q21, q22 = p0 / n2, p1 / n2, p2 / n2
    q10 = q21 * q32 - q22 * q31
    q11 = q22 * q30 - q20 * q32
    q12 = q20 * q31 - q21 * q30
    u00 = l00 * q10 + l01 * q11 + l02 * q12
    u01 = l00 * q20 + l01 * q21 + l02 * q22
    u02 = l00 * q30 + l01 * q31 + l02 * q32
    # translation (U^-1) t, U^-1 as in groups.triangular_functions.upper_inverse
    x00, x11, x22 = 1.0 / u00, 1.0 / n2, 1.0 / n3
    x01 = -u01 * x00 * x11
    x12 = -u23 * x11 * x22
    x02 = -(u01 * x12 + u02 * x22) * x00
    t0, t1, t2 = math.ldexp(T[i, 0, 3], -ex), math.ldexp(T[i, 1, 3], -ex), math.ldexp(T[i, 2, 3], -ex)
    d0 = x00 * t0 + x01 * t1 + x02 * t2
    d1 = x11 * t1 + x12 * t2
    d2 = x22 * t2
    s = u00  # split_scale_shear: A = U / U_00, s = U_00
    return (
        q10, q11, q12, q20, q21, q22, q30, q31, q32, d0, d1, d2,
        u01 / s, n2 / s, u02 / s, u23 / s, n3 / s, math.ldexp(s, ex),
    )  # fmt: skip


# ---- output: T = A S E (groups.product.ProductGroup.to_matrix4) ---------------------------------------------


@njit(cache=True)
def _write(out, j, i, r00, r01, r02, r10, r11, r12, r20, r21, r22, d0, d1, d2, l00, l01, l02, l11, l12, l22):
    """out[j, i] = [L 0; 0 1] E for the upper-triangular L = s A and E = [R d] (affine_compose_linear). Where L's
    entries come near the float64 range, L is scaled by a power of 2 before the products and the result scaled back
    (exact), so L d does not overflow in a term when the sum (the result) is representable."""
    m = max(abs(l00), abs(l01), abs(l02), abs(l11), abs(l12), abs(l22))
    k = 0
    if m > NEAR_RANGE:
        k = math.frexp(m)[1]
        l00, l01, l02 = math.ldexp(l00, -k), math.ldexp(l01, -k), math.ldexp(l02, -k)
        l11, l12, l22 = math.ldexp(l11, -k), math.ldexp(l12, -k), math.ldexp(l22, -k)
    out[j, i, 0, 0] = l00 * r00 + l01 * r10 + l02 * r20
    out[j, i, 0, 1] = l00 * r01 + l01 * r11 + l02 * r21
    out[j, i, 0, 2] = l00 * r02 + l01 * r12 + l02 * r22
    out[j, i, 0, 3] = l00 * d0 + l01 * d1 + l02 * d2
    out[j, i, 1, 0] = l11 * r10 + l12 * r20
    out[j, i, 1, 1] = l11 * r11 + l12 * r21
    out[j, i, 1, 2] = l11 * r12 + l12 * r22
    out[j, i, 1, 3] = l11 * d1 + l12 * d2
    out[j, i, 2, 0] = l22 * r20
    out[j, i, 2, 1] = l22 * r21
    out[j, i, 2, 2] = l22 * r22
    out[j, i, 2, 3] = l22 * d2
    if k != 0:
        for r in range(3):
            for c in range(4):
                out[j, i, r, c] = math.ldexp(out[j, i, r, c], k)
    out[j, i, 3, 0] = 0.0
    out[j, i, 3, 1] = 0.0
    out[j, i, 3, 2] = 0.0
    out[j, i, 3, 3] = 1.0


@njit(cache=True, inline="always")
def _exp_tangent(tau, w0, w1, w2, v0, v1, v2, x1, x2, x3, x4, x5, sigma):
    """exp(tau x) of a tangent x = (w, v | x1..x5 | sigma) of M: the SE(3) part (12 numbers, R row-major then d)
    and exp(tau (X + sigma I)), the scaled shear as one upper-triangular exponential (6 numbers)."""
    e00, e01, e02, e10, e11, e12, e20, e21, e22, f0, f1, f2 = se3_exp(
        tau * w0, tau * w1, tau * w2, tau * v0, tau * v1, tau * v2
    )
    l00, l01, l02, l11, l12, l22 = scaled_shear_exp_tet(tau * x1, tau * x2, tau * x3, tau * x4, tau * x5, tau * sigma)
    return e00, e01, e02, e10, e11, e12, e20, e21, e22, f0, f1, f2, l00, l01, l02, l11, l12, l22


@njit(cache=True)
def _scaled_shear_times(s, a1, a2, a3, a4, a5, b00, b01, b02, b11, b12, b22):
    """The upper triangle of (s A) @ B, A = [[1, a1, a3], [0, a2, a4], [0, 0, a5]] and B upper triangular (the
    matrix products of lie.affine_geodesic)."""
    a01, a02, a11, a12, a22 = s * a1, s * a3, s * a2, s * a4, s * a5
    return (
        s * b00,
        s * b01 + a01 * b11,
        s * b02 + a01 * b12 + a02 * b22,
        a11 * b11,
        a11 * b12 + a12 * b22,
        a22 * b22,
    )


# ---- kernels ------------------------------------------------------------------------------------------------


@njit(cache=True)
def _identity_kernel(T, t, out):
    for i in range(T.shape[0]):
        r00, r01, r02, r10, r11, r12, r20, r21, r22, d0, d1, d2, a1, a2, a3, a4, a5, s = _decompose(T, i)
        w0, w1, w2, v0, v1, v2 = se3_log(r00, r01, r02, r10, r11, r12, r20, r21, r22, d0, d1, d2)
        x1, x2, x3, x4, x5 = shear_log(a1, a2, a3, a4, a5)
        sigma = math.log(s)
        for j in range(t.shape[0]):
            late = 0.5 < t[j] < 1.5  # lie.nearer_end: from T itself, T exp((t - 1) x)
            tau = t[j] - 1.0 if late else t[j]
            e00, e01, e02, e10, e11, e12, e20, e21, e22, f0, f1, f2, l00, l01, l02, l11, l12, l22 = _exp_tangent(
                tau, w0, w1, w2, v0, v1, v2, x1, x2, x3, x4, x5, sigma
            )
            if late:  # T's own E and L, translation Y tau_q + L(t) R_q d_g (lie.affine_geodesic)
                y00, y01, y02, y11, y12, y22 = l00, l01, l02, l11, l12, l22
                e00, e01, e02, e10, e11, e12, e20, e21, e22, f0, f1, f2 = rigid_compose(
                    r00, r01, r02, r10, r11, r12, r20, r21, r22, 0.0, 0.0, 0.0,
                    e00, e01, e02, e10, e11, e12, e20, e21, e22, f0, f1, f2,
                )  # fmt: skip
                l00, l01, l02, l11, l12, l22 = _scaled_shear_times(s, a1, a2, a3, a4, a5, y00, y01, y02, y11, y12, y22)
            _write(
                out, j, i, e00, e01, e02, e10, e11, e12, e20, e21, e22, f0, f1, f2,
                l00, l01, l02, l11, l12, l22,
            )  # fmt: skip
            if late:
                c0, c1, c2 = T[i, 0, 3], T[i, 1, 3], T[i, 2, 3]
                out[j, i, 0, 3] += y00 * c0 + y01 * c1 + y02 * c2
                out[j, i, 1, 3] += y11 * c1 + y12 * c2
                out[j, i, 2, 3] += y22 * c2


@njit(cache=True)
def _path_kernel(T0, T1, t, out):
    for i in range(T0.shape[0]):
        p00, p01, p02, p10, p11, p12, p20, p21, p22, pd0, pd1, pd2, a1, a2, a3, a4, a5, s0 = _decompose(T0, i)
        q00, q01, q02, q10, q11, q12, q20, q21, q22, qd0, qd1, qd2, b1, b2, b3, b4, b5, s1 = _decompose(T1, i)
        # SE(3): inverse(E0) @ E1 = [R0^T R1, R0^T (d1 - d0)]
        r00, r01, r02, r10, r11, r12, r20, r21, r22, rd0, rd1, rd2 = rigid_compose(
            p00, p10, p20, p01, p11, p21, p02, p12, p22, 0.0, 0.0, 0.0,
            q00, q01, q02, q10, q11, q12, q20, q21, q22, qd0 - pd0, qd1 - pd1, qd2 - pd2,
        )  # fmt: skip
        w0, w1, w2, v0, v1, v2 = se3_log(r00, r01, r02, r10, r11, r12, r20, r21, r22, rd0, rd1, rd2)
        # G_A: ShearTet.inverse(A0) @ A1
        c01, c11, c02, c12, c22 = shear_between(a1, a2, a3, a4, a5, b1, b2, b3, b4, b5)
        x1, x2, x3, x4, x5 = shear_log(c01, c11, c02, c12, c22)
        # G_S
        sigma = math.log(1.0 / s0 * s1)
        for j in range(t.shape[0]):
            late = 0.5 < t[j] < 1.5  # lie.nearer_end: from the end point, p1 exp((t - 1) x)
            tau = t[j] - 1.0 if late else t[j]
            e00, e01, e02, e10, e11, e12, e20, e21, e22, f0, f1, f2, y00, y01, y02, y11, y12, y22 = _exp_tangent(
                tau, w0, w1, w2, v0, v1, v2, x1, x2, x3, x4, x5, sigma
            )
            ts = tau * sigma
            if late:  # E1 @ exp, (s1 A1) @ exp; translation below (lie.affine_geodesic)
                g00, g01, g02, g10, g11, g12, g20, g21, g22, h0, h1, h2 = rigid_compose(
                    q00, q01, q02, q10, q11, q12, q20, q21, q22, 0.0, 0.0, 0.0,
                    e00, e01, e02, e10, e11, e12, e20, e21, e22, f0, f1, f2,
                )  # fmt: skip
                k00, k01, k02, k11, k12, k22 = _scaled_shear_times(s1, b1, b2, b3, b4, b5, y00, y01, y02, y11, y12, y22)
            else:  # E0 @ exp, (s0 A0) @ exp
                g00, g01, g02, g10, g11, g12, g20, g21, g22, h0, h1, h2 = rigid_compose(
                    p00, p01, p02, p10, p11, p12, p20, p21, p22, pd0, pd1, pd2,
                    e00, e01, e02, e10, e11, e12, e20, e21, e22, f0, f1, f2,
                )  # fmt: skip
                k00, k01, k02, k11, k12, k22 = _scaled_shear_times(s0, a1, a2, a3, a4, a5, y00, y01, y02, y11, y12, y22)
            _write(
                out, j, i, g00, g01, g02, g10, g11, g12, g20, g21, g22, h0, h1, h2,
                k00, k01, k02, k11, k12, k22,
            )  # fmt: skip
            if late:  # + tau_1 + L_1 (Y - I) d_1
                m0 = math.expm1(ts) * qd0 + y01 * qd1 + y02 * qd2
                m1 = math.expm1(tau * x2 + ts) * qd1 + y12 * qd2
                m2 = math.expm1(tau * x5 + ts) * qd2
                out[j, i, 0, 3] += T1[i, 0, 3] + (s1 * m0 + s1 * b1 * m1 + s1 * b3 * m2)
                out[j, i, 1, 3] += T1[i, 1, 3] + (s1 * b2 * m1 + s1 * b4 * m2)
                out[j, i, 2, 3] += T1[i, 2, 3] + s1 * b5 * m2


guard(__name__)
