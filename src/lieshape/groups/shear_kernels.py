"""G_A's closed forms on scalars, for numba kernels (thesis App. A.3.3-A.3.4): the divided differences of exp and
log and the unit-(0, 0) shear's exp, log, inverse-compose and compose, beside ``groups.kernels`` (SO(3), SE(3),
quaternions, decode), as the numpy reference is split (``groups.shear`` via ``groups.triangular_functions``).

Each helper is an ``@njit(inline="always")`` function of scalars returning scalars (tuples), inlined into the
calling kernel's own IR like those of ``groups.kernels``; it mirrors the numpy reference operation by operation and
branch by branch, with the reference's series coefficients and thresholds:

- G_A (``groups.shear`` via ``groups.triangular_functions``, App. A.3.3-A.3.4): exp and log of the unit
  upper-triangular-(0, 0) shear by divided differences; sinh(u)/u, (1 - e^-h)/h and atanh(u)/u by their series
  for |u| < 1e-3, the exp divided difference's |u| < 1 switch to the form that cannot overflow before it shrinks,
  the log divided difference's |u| < 0.5 switch, second divided differences by the farthest-pair recurrence
  (for exp with e^x2 factored out) or by the series about the mean below a spread of ``_SERIES_SPREAD``.
- G_A x G_S (``groups.shear.ShearGroup.scaled_exp``): ``triangular_exp`` of an upper-triangular matrix with any
  diagonal, so that s A = exp(X + sigma I) is one exponential (the uniform scale is central).

The numpy code stays the specification; ``tests/affine/test_fast.py`` and ``tests/meshes/test_fast_frames.py`` hold
the kernels to it (1e-12), at and across every threshold above.

numba's cache of a kernel is keyed on the kernel's own file only; ``kernel_cache.guard`` (run at the end of every
kernel module, this one included) discards cached machine code built from an older version of this module.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .kernel_cache import guard
from .triangular_functions import _SERIES_SPREAD, _SERIES_TERMS

# the reference's series coefficients (frozen into the kernels as constants) and thresholds
# (groups.triangular_functions)
_FACT = np.array([float(math.factorial(k)) for k in range(_SERIES_TERMS + 2)])
_SPREAD = float(_SERIES_SPREAD)
_NTERMS = int(_SERIES_TERMS)


# ---- divided differences (groups.triangular_functions) ----------------------------------------------------------


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
def _taylor(m, em, k, is_log):
    """k-th Taylor coefficient at m: Log.taylor (is_log) or Exp.taylor (em = exp(m))."""
    if is_log:
        return (1.0 if k % 2 == 1 else -1.0) / (k * m**k)
    return em / _FACT[k]


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
def _sinhc(u):
    if abs(u) < 1e-3:
        u2 = u * u
        return 1.0 + u2 / 6.0 * (1.0 + u2 / 20.0 * (1.0 + u2 / 42.0))
    return math.sinh(u) / u


@njit(cache=True, inline="always")
def _expm1c(h):
    """(1 - e^-h)/h for h >= 0 (triangular_functions._expm1c)."""
    if h < 1e-3:
        return 1.0 - h / 2.0 * (1.0 - h / 3.0 * (1.0 - h / 4.0))
    return -math.expm1(-h) / h


@njit(cache=True, inline="always")
def _atanhc(u):
    if abs(u) < 1e-3:
        u2 = u * u
        return 1.0 + u2 * (1.0 / 3.0 + u2 * (1.0 / 5.0 + u2 / 7.0))
    return math.atanh(u) / u


@njit(cache=True, inline="always")
def exp_dd1(a, b):
    """exp[a, b] = e^((a+b)/2) sinh(u)/u, u = (b-a)/2, for |u| < 1; e^(max - log h) (1 - e^-h), h = |b - a|,
    beyond (Exp.dd1)."""
    u = 0.5 * (b - a)
    if abs(u) < 1.0:
        return math.exp(0.5 * a + 0.5 * b) * _sinhc(u)
    h = abs(b - a)
    return math.exp(max(a, b) - math.log(h)) * -math.expm1(-h)


@njit(cache=True, inline="always")
def _log_dd1(a, b, log_a, log_b):
    ha, hb = 0.5 * a, 0.5 * b
    s = ha + hb
    u = (hb - ha) / s
    if abs(u) < 0.5:
        return _atanhc(u) / s
    return 0.5 * (log_b - log_a) / (hb - ha)


@njit(cache=True, inline="always")
def _exp_dd2(l0, l1, l2, d01, d12, d02):
    x0, x1, x2, dlo, dhi = _sort3(l0, l1, l2, d01, d12, d02)
    m = (x0 + x1 + x2) / 3.0
    if x2 - x0 < _SPREAD:
        return _series_dd2(x0, x1, x2, m, math.exp(m), False)
    h12 = x2 - x1
    return math.exp(x2 - math.log(x2 - x0)) * (_expm1c(h12) - math.exp(-h12) * _expm1c(x1 - x0))


@njit(cache=True, inline="always")
def _log_dd2(l0, l1, l2, d01, d12, d02):
    x0, x1, x2, dlo, dhi = _sort3(l0, l1, l2, d01, d12, d02)
    m = (x0 + x1 + x2) / 3.0
    if (x2 - x0) / m < _SPREAD:
        return _series_dd2(x0, x1, x2, m, 1.0, True)
    return (dhi - dlo) / (x2 - x0)


# ---- G_A (groups.shear via triangular_function, App. A.3.3-A.3.4) -----------------------------------------------


@njit(cache=True, inline="always")
def shear_log(a1, a2, a3, a4, a5):
    """ShearTet.log of [[1, a1, a3], [0, a2, a4], [0, 0, a5]] -> tangent (a1, a2, a3, a4, a5)."""
    la2, la5 = math.log(a2), math.log(a5)
    d01 = _log_dd1(1.0, a2, 0.0, la2)
    d12 = _log_dd1(a2, a5, la2, la5)
    d02 = _log_dd1(1.0, a5, 0.0, la5)
    f02 = a3 * d02 + a1 * a4 * _log_dd2(1.0, a2, a5, d01, d12, d02)
    return a1 * d01, la2, f02, a4 * d12, la5


@njit(cache=True, inline="always")
def triangular_exp(l0, l1, l2, x01, x02, x12):
    """triangular_function(T, EXP) of T = [[l0, x01, x02], [0, l1, x12], [0, 0, l2]]: (F00, F01, F02, F11, F12,
    F22)."""
    d01 = exp_dd1(l0, l1)
    d12 = exp_dd1(l1, l2)
    d02 = exp_dd1(l0, l2)
    f02 = x02 * d02 + x01 * x12 * _exp_dd2(l0, l1, l2, d01, d12, d02)
    return math.exp(l0), x01 * d01, f02, math.exp(l1), x12 * d12, math.exp(l2)


@njit(cache=True, inline="always")
def shear_exp(x1, x2, x3, x4, x5):
    """ShearTet.exp of [[0, x1, x3], [0, x2, x4], [0, 0, x5]] -> (A_01, A_11, A_02, A_12, A_22), A_00 = 1."""
    _, f01, f02, f11, f12, f22 = triangular_exp(0.0, x2, x5, x1, x3, x4)
    return f01, f11, f02, f12, f22


@njit(cache=True, inline="always")
def shear_tri_exp(x1, x2):
    """ShearTri.exp of [[0, x1], [0, x2]] -> (A_01, A_11), A_00 = 1."""
    return x1 * exp_dd1(0.0, x2), math.exp(x2)


@njit(cache=True, inline="always")
def scaled_shear_exp_tri(x1, x2, sigma):
    """exp(X + sigma I) for the triangle shear tangent X = [[0, x1], [0, x2]] and log-scale sigma, as one
    exponential (``ShearGroup.scaled_exp``): (L00, L01, L11). s A with A = exp(X), s = e^sigma, without A
    overflowing while s underflows."""
    l1 = x2 + sigma
    return math.exp(sigma), x1 * exp_dd1(sigma, l1), math.exp(l1)


@njit(cache=True, inline="always")
def scaled_shear_exp_tet(x1, x2, x3, x4, x5, sigma):
    """exp(X + sigma I) for the tet shear tangent X = [[0, x1, x3], [0, x2, x4], [0, 0, x5]] and log-scale sigma,
    as one exponential: (L00, L01, L02, L11, L12, L22)."""
    return triangular_exp(sigma, x2 + sigma, x5 + sigma, x1, x3, x4)


@njit(cache=True, inline="always")
def shear_between(a1, a2, a3, a4, a5, b1, b2, b3, b4, b5):
    """ShearTet.inverse(A) @ B for unit-(0, 0) shears given as (A_01, A_11, A_02, A_12, A_22)."""
    i01 = -a1 / a2
    i11 = 1.0 / a2
    i12 = -a4 / (a2 * a5)
    i22 = 1.0 / a5
    i02 = (a1 * a4 - a2 * a3) / (a2 * a5)
    return b1 + i01 * b2, i11 * b2, b3 + i01 * b4 + i02 * b5, i11 * b4 + i12 * b5, i22 * b5


@njit(cache=True, inline="always")
def shear_compose_tri(a00, a01, a10, a11, y01, y11):
    """Upper triangle (k00, k01, k11) of A @ Y, Y = [[1, y01], [0, y11]] (ShearTri.compose)."""
    return a00, a00 * y01 + a01 * y11, a10 * y01 + a11 * y11


@njit(cache=True, inline="always")
def shear_compose_tet(a00, a01, a02, a10, a11, a12, a20, a21, a22, y01, y11, y02, y12, y22):
    """Upper triangle (k00, k01, k02, k11, k12, k22) of A @ Y, Y unit upper triangular at (0, 0)."""
    return (
        a00,
        a00 * y01 + a01 * y11,
        a00 * y02 + a01 * y12 + a02 * y22,
        a10 * y01 + a11 * y11,
        a10 * y02 + a11 * y12 + a12 * y22,
        a20 * y02 + a21 * y12 + a22 * y22,
    )


guard(__name__)
