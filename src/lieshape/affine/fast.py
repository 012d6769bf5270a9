"""Fused numba kernels for Lie interpolation of affine maps: a fast path for ``lie.lie_path`` and
``lie.lie_from_identity``.

One scalar loop per map (single thread, no per-map arrays): decompose T = A S E (the RQ decomposition of
``elements.affine_maps.decompose_affine``), form the relative element p0^-1 p1 per factor, take its log, and for
every time t scale, exp, compose with p0 and write the 4x4 map A S E into a preallocated (len(t), n, 4, 4)
array. The from-identity kernel skips p0.

This module mirrors the numpy reference operation by operation and branch by branch: the same Taylor series and
thresholds (Rodrigues coefficients for th < 1, V^-1 coefficient for th < 0.1, Shepperd's quaternion with the
largest component, the small-|v| ratio for |v| < 1e-4, sinh(u)/u and atanh(u)/u for |u| < 1e-3, the log divided
difference's |u| < 0.5 switch, second divided differences by the farthest-pair recurrence or by the series about
the mean below a spread of ``_SERIES_SPREAD``). The numpy code stays the specification; ``tests/test_fast.py``
holds the two together (agreement to 1e-12 relative to the map norm). The only deviations are rounding-level:
libm vs numpy transcendentals, BLAS vs scalar summation order, and divided differences that the reference
evaluates twice being computed once (they are exactly symmetric in their arguments, so this changes nothing).

``available()`` says whether numba could be imported; without it the public functions call the reference.
"""

from __future__ import annotations

import math

import numpy as np

from ..groups.se3 import _A, _B, _C, _E
from ..groups.triangular_functions import _SERIES_SPREAD, _SERIES_TERMS
from .lie import _as_times, lie_from_identity, lie_path

try:
    from numba import njit

    _HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised only without numba
    _HAVE_NUMBA = False

__all__ = ["available", "lie_from_identity_fast", "lie_path_fast"]

# Series coefficients, the same numbers as the reference (frozen into the kernels as constants).
_SA = np.array(_A)
_SB = np.array(_B)
_SC = np.array(_C)
_SE = np.array(_E)
_FACT = np.array([float(math.factorial(k)) for k in range(_SERIES_TERMS + 2)])
_SPREAD = float(_SERIES_SPREAD)
_NTERMS = int(_SERIES_TERMS)

# numba's on-disk cache (cache=True) is keyed on this file only, not on the reference modules whose constants the
# kernels freeze. This literal is a fingerprint of those constants; tests/test_fast.py recomputes it, so a change
# of the reference fails the test until the literal is updated here, and editing this file invalidates the cache.
REFERENCE_FINGERPRINT = "044ddbc89e4b"


def helpers_fingerprint(names) -> str:
    """Short hash of the source of the njit helpers ``names`` of this module (and ``REFERENCE_FINGERPRINT``).

    numba's on-disk cache is keyed on the calling file alone: a module whose kernels call these helpers keeps this
    hash as a literal and a test compares the two, so a change here fails until the literal (and with it that
    module's cache) is renewed.
    """
    import hashlib
    import inspect

    parts = [REFERENCE_FINGERPRINT]
    for name in names:
        fn = globals()[name]
        parts.append(inspect.getsource(getattr(fn, "py_func", fn)))
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:12]


def reference_fingerprint() -> str:
    """Short hash of every reference constant the kernels freeze (compare with ``REFERENCE_FINGERPRINT``)."""
    import hashlib

    data = repr((_A, _B, _C, _E, _SERIES_SPREAD, _SERIES_TERMS)).encode()
    return hashlib.sha256(data).hexdigest()[:12]


def available() -> bool:
    """True when numba is installed and the compiled kernels are used."""
    return _HAVE_NUMBA


def _prepare(T, t):
    T = np.asarray(T, dtype=float)
    batch = T.shape[:-2]
    return np.ascontiguousarray(T.reshape((-1, 4, 4))), batch, np.ascontiguousarray(_as_times(t))


def lie_path_fast(T0: np.ndarray, T1: np.ndarray, t) -> np.ndarray:
    """Maps (n, 4, 4) -> paths (len(t), n, 4, 4): ``lie.lie_path(T0, T1, t)[0]`` (eq. 2.4), fused.

    Inputs are assumed validated (finite, last row [0 0 0 1], det > 0).
    """
    if not _HAVE_NUMBA:
        return lie_path(T0, T1, t)[0]
    T0, T1 = np.broadcast_arrays(np.asarray(T0, dtype=float), np.asarray(T1, dtype=float))
    A, batch, tt = _prepare(T0, t)
    B, _, _ = _prepare(T1, t)
    out = np.empty((len(tt), len(A), 4, 4))
    _path_kernel(A, B, tt, out)
    return out.reshape((len(tt),) + (batch or (1,)) + (4, 4))  # one 4x4 map: (len(t), 1, 4, 4) like lie.py


def lie_from_identity_fast(T: np.ndarray, t) -> np.ndarray:
    """T_t of eq. 2.2 for maps (n, 4, 4): (len(t), n, 4, 4), i.e. ``lie.lie_from_identity(T, t)``, fused.

    Inputs are assumed validated (finite, last row [0 0 0 1], det > 0).
    """
    if not _HAVE_NUMBA:
        return lie_from_identity(T, t)
    A, batch, tt = _prepare(T, t)
    out = np.empty((len(tt), len(A), 4, 4))
    _identity_kernel(A, tt, out)
    return out.reshape((len(tt),) + (batch or (1,)) + (4, 4))  # one 4x4 map: (len(t), 1, 4, 4) like lie.py


if _HAVE_NUMBA:

    @njit(cache=True)
    def _horner(x, c):
        """groups.se3._series: sum_k c[k] x^k by Horner from the top coefficient."""
        out = 0.0
        for k in range(len(c) - 1, -1, -1):
            out = out * x + c[k]
        return out

    # ---- decomposition T = A S E (elements.affine_maps.decompose_affine) --------------------------------------

    @njit(cache=True)
    def _decompose(T, i):
        l00, l01, l02 = T[i, 0, 0], T[i, 0, 1], T[i, 0, 2]
        l10, l11, l12 = T[i, 1, 0], T[i, 1, 1], T[i, 1, 2]
        l20, l21, l22 = T[i, 2, 0], T[i, 2, 1], T[i, 2, 2]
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
        t0, t1, t2 = T[i, 0, 3], T[i, 1, 3], T[i, 2, 3]
        d0 = x00 * t0 + x01 * t1 + x02 * t2
        d1 = x11 * t1 + x12 * t2
        d2 = x22 * t2
        s = u00  # split_scale_shear: A = U / U_00, s = U_00
        return (
            q10, q11, q12, q20, q21, q22, q30, q31, q32, d0, d1, d2,
            u01 / s, n2 / s, u02 / s, u23 / s, n3 / s, s,
        )  # fmt: skip

    # ---- SE(3) log / exp (groups.se3) ----------------------------------------------------------------------

    @njit(cache=True)
    def _se3_log(r00, r01, r02, r10, r11, r12, r20, r21, r22, d0, d1, d2):
        # rotation_to_quaternion (Shepperd): the largest of (m00, m11, m22, tr), first on ties
        tr = r00 + r11 + r22
        k, best = 0, r00
        if r11 > best:
            k, best = 1, r11
        if r22 > best:
            k, best = 2, r22
        if tr > best:
            k = 3
        if k == 0:
            s = 2.0 * math.sqrt(max(1 + 2 * r00 - tr, 0.0))
            qx, qy, qz, qw = 0.25 * s, (r01 + r10) / s, (r02 + r20) / s, (r21 - r12) / s
        elif k == 1:
            s = 2.0 * math.sqrt(max(1 + 2 * r11 - tr, 0.0))
            qx, qy, qz, qw = (r01 + r10) / s, 0.25 * s, (r12 + r21) / s, (r02 - r20) / s
        elif k == 2:
            s = 2.0 * math.sqrt(max(1 + 2 * r22 - tr, 0.0))
            qx, qy, qz, qw = (r02 + r20) / s, (r12 + r21) / s, 0.25 * s, (r10 - r01) / s
        else:
            s = 2.0 * math.sqrt(max(1 + tr, 0.0))
            qx, qy, qz, qw = (r21 - r12) / s, (r02 - r20) / s, (r10 - r01) / s, 0.25 * s
        qn = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
        qx, qy, qz, qw = qx / qn, qy / qn, qz / qn, qw / qn
        if qw < 0:
            qx, qy, qz, qw = -qx, -qy, -qz, -qw
        # quaternion_to_rotvec
        n = math.sqrt(qx * qx + qy * qy + qz * qz)
        theta = 2.0 * math.atan2(n, qw)
        if n < 1e-4:
            nw = n / qw
            ratio = 2.0 / qw * (1.0 - nw * nw / 3.0)
        else:
            ratio = theta / n
        w0, w1, w2 = qx * ratio, qy * ratio, qz * ratio
        # SE3.log: v = V^-1 d
        if theta < 0.1:
            e = _horner(theta * theta, _SE)
        else:
            half = 0.5 * theta
            e = (1.0 - half / math.tan(half)) / (theta * theta)
        c0 = w1 * d2 - w2 * d1
        c1 = w2 * d0 - w0 * d2
        c2 = w0 * d1 - w1 * d0
        cc0 = w1 * c2 - w2 * c1
        cc1 = w2 * c0 - w0 * c2
        cc2 = w0 * c1 - w1 * c0
        v0 = d0 - 0.5 * c0 + e * cc0
        v1 = d1 - 0.5 * c1 + e * cc1
        v2 = d2 - 0.5 * c2 + e * cc2
        return w0, w1, w2, v0, v1, v2

    @njit(cache=True)
    def _se3_exp(w0, w1, w2, v0, v1, v2):
        theta = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
        t2 = theta * theta
        if theta < 1.0:
            a = _horner(t2, _SA)
            b = _horner(t2, _SB)
            c = _horner(t2, _SC)
        else:
            st = math.sin(theta)
            sh = math.sin(0.5 * theta)
            a = st / theta
            b = 2.0 * (sh * sh) / (theta * theta)
            c = (theta - st) / (theta * theta * theta)
        c0 = w1 * v2 - w2 * v1
        c1 = w2 * v0 - w0 * v2
        c2 = w0 * v1 - w1 * v0
        cc0 = w1 * c2 - w2 * c1
        cc1 = w2 * c0 - w0 * c2
        cc2 = w0 * c1 - w1 * c0
        d0 = v0 + b * c0 + c * cc0
        d1 = v1 + b * c1 + c * cc1
        d2 = v2 + b * c2 + c * cc2
        diag = 1.0 - b * theta * theta
        r00 = b * (w0 * w0) + diag
        r01 = b * (w0 * w1) + a * -w2
        r02 = b * (w0 * w2) + a * w1
        r10 = b * (w1 * w0) + a * w2
        r11 = b * (w1 * w1) + diag
        r12 = b * (w1 * w2) + a * -w0
        r20 = b * (w2 * w0) + a * -w1
        r21 = b * (w2 * w1) + a * w0
        r22 = b * (w2 * w2) + diag
        return r00, r01, r02, r10, r11, r12, r20, r21, r22, d0, d1, d2

    # ---- divided differences (groups.triangular_functions) ---------------------------------------------------

    @njit(cache=True)
    def _sort3(l0, l1, l2, d01, d12, d02):
        """Sorted points x0 <= x1 <= x2 with f[x0, x1] and f[x1, x2], from the three (symmetric) f[li, lj]."""
        if l0 <= l1:
            if l1 <= l2:
                return l0, l1, l2, d01, d12
            if l0 <= l2:
                return l0, l2, l1, d02, d12
            return l2, l0, l1, d02, d01
        if l0 <= l2:
            return l1, l0, l2, d01, d02
        if l1 <= l2:
            return l1, l2, l0, d12, d02
        return l2, l1, l0, d12, d01

    @njit(cache=True)
    def _taylor(m, em, k, is_log):
        """k-th Taylor coefficient at m: Log.taylor (is_log) or Exp.taylor (em = exp(m))."""
        if is_log:
            return (1.0 if k % 2 == 1 else -1.0) / (k * m**k)
        return em / _FACT[k]

    @njit(cache=True)
    def _series_dd2(x0, x1, x2, m, em, is_log):
        """ScalarFunction.dd2's series about the mean: sum_k taylor(m, k + 2) h_k(x - m)."""
        e0, e1, e2_ = x0 - m, x1 - m, x2 - m
        e2 = e0 * e1 + e1 * e2_ + e2_ * e0
        e3 = e0 * e1 * e2_
        h0, h1, h2 = 1.0, 0.0, -e2  # h_{k-3}, h_{k-2}, h_{k-1} once the loop starts
        total = 0.0 + _taylor(m, em, 2, is_log) * h0
        total = total + _taylor(m, em, 3, is_log) * h1
        total = total + _taylor(m, em, 4, is_log) * h2
        for k in range(3, _NTERMS):
            h3 = -e2 * h1 + e3 * h0
            total = total + _taylor(m, em, k + 2, is_log) * h3
            h0, h1, h2 = h1, h2, h3
        return total

    @njit(cache=True)
    def _sinhc(u):
        if abs(u) < 1e-3:
            u2 = u * u
            return 1.0 + u2 / 6.0 * (1.0 + u2 / 20.0 * (1.0 + u2 / 42.0))
        return math.sinh(u) / u

    @njit(cache=True)
    def _atanhc(u):
        if abs(u) < 1e-3:
            u2 = u * u
            return 1.0 + u2 * (1.0 / 3.0 + u2 * (1.0 / 5.0 + u2 / 7.0))
        return math.atanh(u) / u

    @njit(cache=True)
    def _exp_dd1(a, b):
        return math.exp(0.5 * (a + b)) * _sinhc(0.5 * (b - a))

    @njit(cache=True)
    def _log_dd1(a, b, log_a, log_b):
        s = a + b
        u = (b - a) / s
        if abs(u) < 0.5:
            return 2.0 * _atanhc(u) / s
        return (log_b - log_a) / (b - a)

    @njit(cache=True)
    def _exp_dd2(l0, l1, l2, d01, d12, d02):
        x0, x1, x2, dlo, dhi = _sort3(l0, l1, l2, d01, d12, d02)
        m = (x0 + x1 + x2) / 3.0
        if x2 - x0 < _SPREAD:
            return _series_dd2(x0, x1, x2, m, math.exp(m), False)
        return (dhi - dlo) / (x2 - x0)

    @njit(cache=True)
    def _log_dd2(l0, l1, l2, d01, d12, d02):
        x0, x1, x2, dlo, dhi = _sort3(l0, l1, l2, d01, d12, d02)
        m = (x0 + x1 + x2) / 3.0
        if (x2 - x0) / m < _SPREAD:
            return _series_dd2(x0, x1, x2, m, 1.0, True)
        return (dhi - dlo) / (x2 - x0)

    # ---- G_A log / exp (groups.shear via triangular_function) ------------------------------------------------

    @njit(cache=True)
    def _shear_log(a1, a2, a3, a4, a5):
        """log of [[1, a1, a3], [0, a2, a4], [0, 0, a5]] -> tangent (a1, a2, a3, a4, a5)."""
        la2, la5 = math.log(a2), math.log(a5)
        d01 = _log_dd1(1.0, a2, 0.0, la2)
        d12 = _log_dd1(a2, a5, la2, la5)
        d02 = _log_dd1(1.0, a5, 0.0, la5)
        f02 = a3 * d02 + a1 * a4 * _log_dd2(1.0, a2, a5, d01, d12, d02)
        return a1 * d01, la2, f02, a4 * d12, la5

    @njit(cache=True)
    def _shear_exp(x1, x2, x3, x4, x5):
        """exp of [[0, x1, x3], [0, x2, x4], [0, 0, x5]] -> (A_01, A_11, A_02, A_12, A_22), A_00 = 1."""
        d01 = _exp_dd1(0.0, x2)
        d12 = _exp_dd1(x2, x5)
        d02 = _exp_dd1(0.0, x5)
        f02 = x3 * d02 + x1 * x4 * _exp_dd2(0.0, x2, x5, d01, d12, d02)
        return x1 * d01, math.exp(x2), f02, x4 * d12, math.exp(x5)

    # ---- decode: the aligned edge matrix Vm = upper_inverse(K s) @ C (elements.encode.decode) ------------------

    @njit(cache=True)
    def _decode_tri(k00, k01, k11, sc, c00, c01, c10, c11):
        """Vm (2 x 2, row-major) of an upper-triangular K = [[k00, k01], [0, k11]] scaled by sc."""
        x00, x11 = 1.0 / (k00 * sc), 1.0 / (k11 * sc)
        x01 = -(k01 * sc) * x00 * x11
        return x00 * c00 + x01 * c10, x00 * c01 + x01 * c11, x11 * c10, x11 * c11

    @njit(cache=True)
    def _decode_tet(k00, k01, k02, k11, k12, k22, sc, c00, c01, c02, c10, c11, c12, c20, c21, c22):
        """Vm (3 x 3, row-major) of an upper-triangular K (entries k_ij, i <= j) scaled by sc."""
        u01, u02, u12 = k01 * sc, k02 * sc, k12 * sc
        x00, x11, x22 = 1.0 / (k00 * sc), 1.0 / (k11 * sc), 1.0 / (k22 * sc)
        x01 = -u01 * x00 * x11
        x12 = -u12 * x11 * x22
        x02 = -(u01 * x12 + u02 * x22) * x00
        return (
            x00 * c00 + x01 * c10 + x02 * c20,
            x00 * c01 + x01 * c11 + x02 * c21,
            x00 * c02 + x01 * c12 + x02 * c22,
            x11 * c10 + x12 * c20,
            x11 * c11 + x12 * c21,
            x11 * c12 + x12 * c22,
            x22 * c20,
            x22 * c21,
            x22 * c22,
        )

    # ---- output: T = A S E (groups.product.ProductGroup.to_matrix4) ---------------------------------------------

    @njit(cache=True)
    def _write(out, j, i, r00, r01, r02, r10, r11, r12, r20, r21, r22, d0, d1, d2, b01, b11, b02, b12, b22, s):
        l00, l01, l02 = s, b01 * s, b02 * s
        l11, l12, l22 = b11 * s, b12 * s, b22 * s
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
        out[j, i, 3, 0] = 0.0
        out[j, i, 3, 1] = 0.0
        out[j, i, 3, 2] = 0.0
        out[j, i, 3, 3] = 1.0

    @njit(cache=True)
    def _rigid_compose(
        a00, a01, a02, a10, a11, a12, a20, a21, a22, ad0, ad1, ad2,
        b00, b01, b02, b10, b11, b12, b20, b21, b22, bd0, bd1, bd2,
    ):  # fmt: skip
        """[Ra da] @ [Rb db] = [Ra Rb, Ra db + da], all entries as scalars."""
        return (
            a00 * b00 + a01 * b10 + a02 * b20, a00 * b01 + a01 * b11 + a02 * b21, a00 * b02 + a01 * b12 + a02 * b22,
            a10 * b00 + a11 * b10 + a12 * b20, a10 * b01 + a11 * b11 + a12 * b21, a10 * b02 + a11 * b12 + a12 * b22,
            a20 * b00 + a21 * b10 + a22 * b20, a20 * b01 + a21 * b11 + a22 * b21, a20 * b02 + a21 * b12 + a22 * b22,
            a00 * bd0 + a01 * bd1 + a02 * bd2 + ad0,
            a10 * bd0 + a11 * bd1 + a12 * bd2 + ad1,
            a20 * bd0 + a21 * bd1 + a22 * bd2 + ad2,
        )  # fmt: skip

    # ---- kernels ------------------------------------------------------------------------------------------------

    @njit(cache=True)
    def _identity_kernel(T, t, out):
        for i in range(T.shape[0]):
            r00, r01, r02, r10, r11, r12, r20, r21, r22, d0, d1, d2, a1, a2, a3, a4, a5, s = _decompose(T, i)
            w0, w1, w2, v0, v1, v2 = _se3_log(r00, r01, r02, r10, r11, r12, r20, r21, r22, d0, d1, d2)
            x1, x2, x3, x4, x5 = _shear_log(a1, a2, a3, a4, a5)
            sigma = math.log(s)
            for j in range(t.shape[0]):
                tj = t[j]
                e00, e01, e02, e10, e11, e12, e20, e21, e22, f0, f1, f2 = _se3_exp(
                    tj * w0, tj * w1, tj * w2, tj * v0, tj * v1, tj * v2
                )
                b01, b11, b02, b12, b22 = _shear_exp(tj * x1, tj * x2, tj * x3, tj * x4, tj * x5)
                _write(
                    out, j, i, e00, e01, e02, e10, e11, e12, e20, e21, e22, f0, f1, f2,
                    b01, b11, b02, b12, b22, math.exp(tj * sigma),
                )  # fmt: skip

    @njit(cache=True)
    def _path_kernel(T0, T1, t, out):
        for i in range(T0.shape[0]):
            p00, p01, p02, p10, p11, p12, p20, p21, p22, pd0, pd1, pd2, a1, a2, a3, a4, a5, s0 = _decompose(T0, i)
            q00, q01, q02, q10, q11, q12, q20, q21, q22, qd0, qd1, qd2, b1, b2, b3, b4, b5, s1 = _decompose(T1, i)
            # SE(3): inverse(E0) @ E1 = [R0^T R1, R0^T (d1 - d0)]
            r00, r01, r02, r10, r11, r12, r20, r21, r22, rd0, rd1, rd2 = _rigid_compose(
                p00, p10, p20, p01, p11, p21, p02, p12, p22, 0.0, 0.0, 0.0,
                q00, q01, q02, q10, q11, q12, q20, q21, q22, qd0 - pd0, qd1 - pd1, qd2 - pd2,
            )  # fmt: skip
            w0, w1, w2, v0, v1, v2 = _se3_log(r00, r01, r02, r10, r11, r12, r20, r21, r22, rd0, rd1, rd2)
            # G_A: ShearTet.inverse(A0) @ A1
            i01 = -a1 / a2
            i11 = 1.0 / a2
            i12 = -a4 / (a2 * a5)
            i22 = 1.0 / a5
            i02 = (a1 * a4 - a2 * a3) / (a2 * a5)
            c01 = b1 + i01 * b2
            c11 = i11 * b2
            c02 = b3 + i01 * b4 + i02 * b5
            c12 = i11 * b4 + i12 * b5
            c22 = i22 * b5
            x1, x2, x3, x4, x5 = _shear_log(c01, c11, c02, c12, c22)
            # G_S
            sigma = math.log(1.0 / s0 * s1)
            for j in range(t.shape[0]):
                tj = t[j]
                e00, e01, e02, e10, e11, e12, e20, e21, e22, f0, f1, f2 = _se3_exp(
                    tj * w0, tj * w1, tj * w2, tj * v0, tj * v1, tj * v2
                )
                # E0 @ exp
                g00, g01, g02, g10, g11, g12, g20, g21, g22, h0, h1, h2 = _rigid_compose(
                    p00, p01, p02, p10, p11, p12, p20, p21, p22, pd0, pd1, pd2,
                    e00, e01, e02, e10, e11, e12, e20, e21, e22, f0, f1, f2,
                )  # fmt: skip
                # A0 @ exp (upper triangular, unit (0, 0))
                y01, y11, y02, y12, y22 = _shear_exp(tj * x1, tj * x2, tj * x3, tj * x4, tj * x5)
                k01 = y01 + a1 * y11
                k11 = a2 * y11
                k02 = y02 + a1 * y12 + a3 * y22
                k12 = a2 * y12 + a4 * y22
                k22 = a5 * y22
                _write(
                    out, j, i, g00, g01, g02, g10, g11, g12, g20, g21, g22, h0, h1, h2,
                    k01, k11, k02, k12, k22, s0 * math.exp(tj * sigma),
                )  # fmt: skip
