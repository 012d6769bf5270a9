"""Functions of small upper-triangular matrices by divided differences (thesis App. A.3.3-A.3.4, done right).

For an upper-triangular T with diagonal l (Higham, *Functions of Matrices*, 2008, Thm. 4.11 / eq. 4.18)::

    f(T)_ii = f(l_i)
    f(T)_ij = t_ij f[l_i, l_j]                                   (j = i + 1)
    f(T)_13 = t_13 f[l_1, l_3] + t_12 t_23 f[l_1, l_2, l_3]

This single formula covers every case of the thesis' piecewise G_A exp/log (equal diagonal entries, entries equal
to 0 or 1) without thresholds between cases: the divided differences themselves are evaluated stably.

- first divided differences use closed forms without cancellation: ``exp[a,b] = e^((a+b)/2) sinh(u)/u`` with
  ``u = (b-a)/2`` while |u| < 1, and ``exp[a,b] = e^(b - log h) (1 - e^-h)``, h = b - a > 2 (a < b) beyond, which
  cannot overflow where the result is representable (e^((a+b)/2) and sinh(u) can, each on its own, when |a| or
  |b - a| exceeds ~709 while their product does not: the NaN of large t, issue 15);
  ``log[a,b] = 2 atanh(u)/(u (a+b))`` with ``u = (b-a)/(b+a)`` (direct difference when far apart), both with
  halved points so that a + b cannot overflow;
- second divided differences use the recurrence on the two points farthest apart, and a Taylor series about
  the mean when all three nearly coincide (complete homogeneous symmetric polynomials of the offsets). For exp
  the recurrence is taken with e^(x2) factored out, ``exp[x0,x1,x2] = e^(x2 - log w) (g(h12) - e^-h12 g(h01))``
  with w = x2 - x0, h_ij = x_j - x_i and g(h) = (1 - e^-h)/h: the same recurrence (exp[x1,x2] = e^x2 g(h12),
  exp[x0,x1] = e^x2 e^-h12 g(h01)) without the two first differences that overflow before their difference
  shrinks.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ArrayShapeError

# |offsets| (relative, for log) below which the second divided difference uses its series.
# Below it the recurrence would lose log10(1/spread) digits times the off-diagonal size; above it loses < 2.
_SERIES_SPREAD = 3e-2
_SERIES_TERMS = 14  # h_0 .. h_13; truncation ~ C(15,2) spread^14 / 16 < 1e-20 for log, far less for exp


def _sinhc(u: np.ndarray) -> np.ndarray:
    """sinh(u)/u, exact at u = 0."""
    small = np.abs(u) < 1e-3
    safe = np.where(small, 1.0, u)
    u2 = u * u
    series = 1.0 + u2 / 6.0 * (1.0 + u2 / 20.0 * (1.0 + u2 / 42.0))
    return np.where(small, series, np.sinh(safe) / safe)


def _expm1c(h: np.ndarray) -> np.ndarray:
    """g(h) = (1 - e^-h)/h for h >= 0, exact at h = 0 (series below 1e-3)."""
    small = h < 1e-3
    safe = np.where(small, 1.0, h)
    series = 1.0 - h / 2.0 * (1.0 - h / 3.0 * (1.0 - h / 4.0))
    return np.where(small, series, -np.expm1(-safe) / safe)


def _atanhc(u: np.ndarray) -> np.ndarray:
    """atanh(u)/u, exact at u = 0."""
    small = np.abs(u) < 1e-3
    safe = np.where(small, 0.5, u)
    u2 = u * u
    series = 1.0 + u2 * (1.0 / 3.0 + u2 * (1.0 / 5.0 + u2 / 7.0))
    return np.where(small, series, np.arctanh(safe) / safe)


def _complete_homogeneous(d0: np.ndarray, d1: np.ndarray, d2: np.ndarray, terms: int) -> list[np.ndarray]:
    """h_0..h_{terms-1} of three mean-centred offsets (e_1 = 0): h_k = -e_2 h_{k-2} + e_3 h_{k-3}."""
    e2 = d0 * d1 + d1 * d2 + d2 * d0
    e3 = d0 * d1 * d2
    h = [np.ones_like(d0), np.zeros_like(d0), -e2]
    for k in range(3, terms):
        h.append(-e2 * h[k - 2] + e3 * h[k - 3])
    return h[:terms]


class ScalarFunction(ABC):
    """A scalar function with stable divided differences of order 1 and 2 (see module docstring)."""

    name = "f"

    @abstractmethod
    def value(self, x: np.ndarray) -> np.ndarray:
        """f(x), elementwise."""

    @abstractmethod
    def dd1(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """f[a, b] = (f(b) - f(a)) / (b - a), and f'(a) at a = b, without cancellation."""

    @abstractmethod
    def taylor(self, m: np.ndarray, k: int) -> np.ndarray:
        """k-th Taylor coefficient f^(k)(m)/k! at the centre m."""

    def spread(self, x0: np.ndarray, x2: np.ndarray, m: np.ndarray) -> np.ndarray:
        """How far apart the points are, in the variable the series converges in."""
        return x2 - x0

    def far_dd2(self, x0: np.ndarray, x1: np.ndarray, x2: np.ndarray, width: np.ndarray) -> np.ndarray:
        """f[x0, x1, x2] of sorted points by the recurrence over the farthest pair, width = x2 - x0."""
        return (self.dd1(x1, x2) - self.dd1(x0, x1)) / width

    def dd2(self, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
        """f[a, b, c]: recurrence over the farthest pair, or the series about the mean when they nearly meet."""
        pts = np.sort(np.stack(np.broadcast_arrays(a, b, c), axis=-1), axis=-1)
        x0, x1, x2 = pts[..., 0], pts[..., 1], pts[..., 2]
        m = (x0 + x1 + x2) / 3.0
        close = self.spread(x0, x2, m) < _SERIES_SPREAD
        recurrence = self.far_dd2(x0, x1, x2, np.where(close, 1.0, x2 - x0))
        h = _complete_homogeneous(x0 - m, x1 - m, x2 - m, _SERIES_TERMS)
        series = sum(self.taylor(m, k + 2) * h[k] for k in range(_SERIES_TERMS))
        return np.where(close, series, recurrence)


class Exp(ScalarFunction):
    name = "exp"

    def value(self, x: np.ndarray) -> np.ndarray:
        return np.exp(x)

    def dd1(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """e^((a+b)/2) sinh(u)/u (|u| < 1), else e^(hi - log h) (1 - e^-h): see the module docstring."""
        u = 0.5 * (b - a)
        near = np.abs(u) < 1.0
        h = np.where(near, 3.0, np.abs(b - a))
        far = np.exp(np.maximum(a, b) - np.log(h)) * -np.expm1(-h)
        return np.where(near, np.exp(0.5 * a + 0.5 * b) * _sinhc(np.where(near, u, 0.0)), far)

    def far_dd2(self, x0: np.ndarray, x1: np.ndarray, x2: np.ndarray, width: np.ndarray) -> np.ndarray:
        """The recurrence with e^x2 factored out (module docstring): no overflow before the difference."""
        h12 = x2 - x1
        return np.exp(x2 - np.log(width)) * (_expm1c(h12) - np.exp(-h12) * _expm1c(x1 - x0))

    def taylor(self, m: np.ndarray, k: int) -> np.ndarray:
        return np.exp(m) / math.factorial(k)


class Log(ScalarFunction):
    """Natural log on positive reals; offsets are measured relative to the centre."""

    name = "log"

    def value(self, x: np.ndarray) -> np.ndarray:
        return np.log(x)

    def dd1(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """2 atanh(u)/(u (a+b)), u = (b-a)/(b+a), near; the direct difference far; points halved (no overflow)."""
        ha, hb = 0.5 * a, 0.5 * b
        s = ha + hb
        u = (hb - ha) / s
        near = np.abs(u) < 0.5
        far = 0.5 * (np.log(b) - np.log(a)) / np.where(near, 1.0, hb - ha)
        return np.where(near, _atanhc(np.where(near, u, 0.0)) / s, far)

    def taylor(self, m: np.ndarray, k: int) -> np.ndarray:
        return (-1.0) ** (k + 1) / (k * m**k)

    def spread(self, x0: np.ndarray, x2: np.ndarray, m: np.ndarray) -> np.ndarray:
        return (x2 - x0) / m


EXP = Exp()
LOG = Log()


def triangular_function(T: ArrayLike, f: ScalarFunction) -> np.ndarray:
    """f(T) for a batch of upper-triangular 2x2 or 3x3 matrices T (..., n, n), n in {2, 3}.

    >>> T = np.array([[0.0, 2.0], [0.0, 0.0]])
    >>> triangular_function(T, EXP)
    array([[1., 2.],
           [0., 1.]])
    """
    T = np.asarray(T, dtype=float)
    n = T.shape[-1]
    if n not in (2, 3) or T.shape[-2] != n:
        raise ArrayShapeError(f"triangular_function: T must have shape (..., 2, 2) or (..., 3, 3), got {T.shape}")
    lam = [T[..., i, i] for i in range(n)]
    F = np.zeros_like(T)
    for i in range(n):
        F[..., i, i] = f.value(lam[i])
    for i in range(n - 1):
        F[..., i, i + 1] = T[..., i, i + 1] * f.dd1(lam[i], lam[i + 1])
    if n == 3:
        F[..., 0, 2] = T[..., 0, 2] * f.dd1(lam[0], lam[2]) + T[..., 0, 1] * T[..., 1, 2] * f.dd2(*lam)
    return F


def upper_inverse(U: np.ndarray) -> np.ndarray:
    """Inverse of a batch of upper-triangular 2x2/3x3 matrices, in closed form."""
    m = U.shape[-1]
    X = np.zeros_like(U)
    for i in range(m):
        X[..., i, i] = 1.0 / U[..., i, i]
    X[..., 0, 1] = -U[..., 0, 1] * X[..., 0, 0] * X[..., 1, 1]
    if m == 3:
        X[..., 1, 2] = -U[..., 1, 2] * X[..., 1, 1] * X[..., 2, 2]
        X[..., 0, 2] = -(U[..., 0, 1] * X[..., 1, 2] + U[..., 0, 2] * X[..., 2, 2]) * X[..., 0, 0]
    return X
