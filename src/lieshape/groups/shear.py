"""G_A, the shear groups (thesis sec. 2.3 and sec. 3.3; exp/log of App. A.3.3-A.3.4 by divided differences).

Tetrahedra: upper-triangular 3x3 ``[[1, a1, a3], [0, a2, a4], [0, 0, a5]]`` with a2, a5 > 0; tangent
``(a1, a2, a3, a4, a5)`` read off the algebra matrix ``[[0, a1, a3], [0, a2, a4], [0, 0, a5]]``.
Triangles: 2x2 ``[[1, a1], [0, a2]]``, tangent ``(a1, a2)``.

exp and log are ``triangular_function(X, EXP)`` and ``triangular_function(A, LOG)``: one formula, stable when the
diagonal entries are equal to each other or to 1 (the appendix's five cases, and its typo in the last one, are
gone). G_A is an exponential group: exp is a bijection from the whole algebra, so log(exp x) = x for every x.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ArrayShapeError
from .base import MatrixGroup
from .triangular_functions import EXP, LOG, triangular_function, upper_inverse


class ShearGroup(MatrixGroup):
    """G_A of n x n upper-triangular matrices with (0, 0) entry 1 and positive diagonal (n = 3: tetrahedra, 5-dim;
    n = 2: triangles, 2-dim, sec. 3.3, embedded in the upper-left block of the 4x4 identity)."""

    def __init__(self, n: int):
        if n not in _SLOTS:
            raise ArrayShapeError(f"the shear groups are 2x2 or 3x3, not {n}x{n}")
        self.name = f"GA{n}"
        self.matrix_size = n
        self._slots = _SLOTS[n]
        self.dim = len(self._slots)

    def inverse(self, g: np.ndarray) -> np.ndarray:
        """Closed-form inverse of the upper-triangular matrix (unit (1,1) entry stays 1)."""
        return upper_inverse(np.asarray(g, dtype=float))

    def hat(self, x: ArrayLike) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        n = self.matrix_size
        X = np.zeros(x.shape[:-1] + (n, n))
        for k, (i, j) in enumerate(self._slots):
            X[..., i, j] = x[..., k]
        return X

    def vee(self, X: ArrayLike) -> np.ndarray:
        X = np.asarray(X, dtype=float)
        return np.stack([X[..., i, j] for i, j in self._slots], axis=-1)

    def exp(self, x: ArrayLike) -> np.ndarray:
        """App. A.3.3 as f(T) of an upper-triangular T by divided differences (``triangular_functions``)."""
        return triangular_function(self.hat(x), EXP)

    def log(self, g: np.ndarray) -> np.ndarray:
        """App. A.3.4, the same way."""
        return self.vee(triangular_function(np.asarray(g, dtype=float), LOG))

    def scaled_exp(self, x: ArrayLike, sigma: ArrayLike) -> np.ndarray:
        """s A for A = exp(x) in G_A and s = exp(sigma) in G_S, as the single exponential exp(hat(x) + sigma I).

        G_S is central, so hat(x) and sigma I commute and exp(hat(x)) e^sigma = exp(hat(x) + sigma I) (eq. 2.1,
        T = A S E). Evaluated this way the scale enters every divided difference as a shift of its points
        (exp[a + sigma, b + sigma] = e^sigma exp[a, b]) instead of multiplying entries of A that may overflow by
        an s that underflows (large t: A^t ~ 1e300, s^t ~ 1e-300, a representable product but inf * 0 = NaN).
        """
        X = self.hat(x)
        sigma = np.asarray(sigma, dtype=float)
        for i in range(self.matrix_size):
            X[..., i, i] += sigma
        return triangular_function(X, EXP)

    def to_matrix4(self, g: np.ndarray) -> np.ndarray:
        g = np.asarray(g, dtype=float)
        n = self.matrix_size
        M = np.zeros(g.shape[:-2] + (4, 4))
        M[..., :n, :n] = g
        for i in range(n, 4):
            M[..., i, i] = 1.0
        return M


# The algebra entries (row, column) of the tangent layout: tets (a1, a2, a3, a4, a5), triangles (a1, a2).
_SLOTS = {3: ((0, 1), (1, 1), (0, 2), (1, 2), (2, 2)), 2: ((0, 1), (1, 1))}

ShearTet = ShearGroup(3)
ShearTri = ShearGroup(2)
