"""G_S = R+, uniform scaling (thesis sec. 2.3, App. A.3.5). Elements are positive scalars (...,); tangent (..., 1)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .base import LieGroup


class ScaleGroup(LieGroup[np.ndarray]):
    """G_S: s > 0 stored as itself; exp / log are the scalar ones (App. A.3.5); abelian, so the adjoint is 1."""

    name = "GS"
    dim = 1
    matrix_size = 1

    def identity(self, shape: tuple[int, ...] = ()) -> np.ndarray:
        return np.ones(tuple(shape))

    def compose(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.multiply(a, b)

    def inverse(self, g: np.ndarray) -> np.ndarray:
        return 1.0 / np.asarray(g, dtype=float)

    def exp(self, x: ArrayLike) -> np.ndarray:
        return np.exp(np.asarray(x, dtype=float)[..., 0])

    def log(self, g: np.ndarray) -> np.ndarray:
        return np.log(np.asarray(g, dtype=float))[..., None]

    def hat(self, x: ArrayLike) -> np.ndarray:
        return np.asarray(x, dtype=float)[..., None]

    def vee(self, X: ArrayLike) -> np.ndarray:
        return np.asarray(X, dtype=float)[..., 0]

    def matrix(self, g: np.ndarray) -> np.ndarray:
        return np.asarray(g, dtype=float)[..., None, None]

    def from_matrix(self, M: ArrayLike) -> np.ndarray:
        return np.array(M, dtype=float)[..., 0, 0]

    def adjoint(self, g: np.ndarray) -> np.ndarray:
        return np.ones(np.shape(g) + (1, 1))

    def to_matrix4(self, g: np.ndarray) -> np.ndarray:
        """diag(s, s, s, 1)."""
        g = np.asarray(g, dtype=float)
        M = np.zeros(g.shape + (4, 4))
        for i in range(3):
            M[..., i, i] = g
        M[..., 3, 3] = 1.0
        return M


Scale = ScaleGroup()
