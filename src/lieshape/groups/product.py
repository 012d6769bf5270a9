"""M = SE(3) x G_A x G_S, the group of one mesh element (thesis sec. 2.3.2, 3.3; eq. 2.1 T = A S E).

Element: ``Element(E, A, s)`` with E (..., 4, 4), A (..., 3, 3) for tetrahedra or (..., 2, 2) for triangles, and
s (...,). Tangent layout, written down once here::

    tets      (12,): [ omega(3), v(3) | a1, a2, a3, a4, a5 | sigma ]   = SE3 | ShearTet | Scale
    triangles  (9,): [ omega(3), v(3) | a1, a2             | sigma ]   = SE3 | ShearTri | Scale

``TET`` and ``TRIANGLE`` are the two instances. Tangents are left-trivialised (see ``base``). ``matrix`` is the
block-diagonal faithful representation (8x8 for tets, 7x7 for triangles), so expm(hat(x)) == matrix(exp(x)).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from .base import LieGroup
from .scale import Scale
from .se3 import SE3
from .shear import ShearGroup, ShearTet, ShearTri


class Element(NamedTuple):
    """A batch of elements of M: rigid part E, shear A, scale s."""

    E: np.ndarray
    A: np.ndarray
    s: np.ndarray

    def take(self, index: Any) -> Element:
        """Select along the batch axes (fancy indexing or slices)."""
        return Element(self.E[index], self.A[index], self.s[index])


class ProductGroup(LieGroup[Element]):
    """SE3 x shear x Scale with the tangent layout of the module docstring: every map acts factor by factor
    (M is a direct product), the tangent is the concatenation and ``matrix`` / ``hat`` the block diagonal."""

    def __init__(self, shear: ShearGroup, name: str):
        self.shear = shear
        self.factors: tuple[LieGroup[np.ndarray], ...] = (SE3, shear, Scale)
        self.name = name
        self.dim = sum(f.dim for f in self.factors)
        self.matrix_size = sum(f.matrix_size for f in self.factors)
        sizes = np.cumsum([0] + [f.dim for f in self.factors])
        self.slices = tuple(slice(int(a), int(b)) for a, b in zip(sizes[:-1], sizes[1:], strict=True))
        blocks = np.cumsum([0] + [f.matrix_size for f in self.factors])
        self._blocks = tuple(slice(int(a), int(b)) for a, b in zip(blocks[:-1], blocks[1:], strict=True))

    def _split(self, x: np.ndarray) -> tuple[np.ndarray, ...]:
        return tuple(x[..., s] for s in self.slices)

    def identity(self, shape: tuple[int, ...] = ()) -> Element:
        return Element(*(f.identity(shape) for f in self.factors))

    def compose(self, a: Element, b: Element) -> Element:
        return Element(*(f.compose(x, y) for f, x, y in zip(self.factors, a, b, strict=True)))

    def inverse(self, g: Element) -> Element:
        return Element(*(f.inverse(x) for f, x in zip(self.factors, g, strict=True)))

    def exp(self, x: ArrayLike) -> Element:
        x = np.asarray(x, dtype=float)
        return Element(*(f.exp(xi) for f, xi in zip(self.factors, self._split(x), strict=True)))

    def log(self, g: Element) -> np.ndarray:
        return np.concatenate([f.log(gi) for f, gi in zip(self.factors, g, strict=True)], axis=-1)

    def _block_diag(self, blocks: list[np.ndarray]) -> np.ndarray:
        lead = blocks[0].shape[:-2]
        n = self.matrix_size
        out = np.zeros(lead + (n, n))
        for b, s in zip(blocks, self._blocks, strict=True):
            out[..., s, s] = b
        return out

    def _diagonal_blocks(self, X: np.ndarray) -> tuple[np.ndarray, ...]:
        return tuple(X[..., s, s] for s in self._blocks)

    def hat(self, x: ArrayLike) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return self._block_diag([f.hat(xi) for f, xi in zip(self.factors, self._split(x), strict=True)])

    def vee(self, X: ArrayLike) -> np.ndarray:
        blocks = self._diagonal_blocks(np.asarray(X))
        return np.concatenate([f.vee(b) for f, b in zip(self.factors, blocks, strict=True)], axis=-1)

    def matrix(self, g: Element) -> np.ndarray:
        return self._block_diag([f.matrix(gi) for f, gi in zip(self.factors, g, strict=True)])

    def from_matrix(self, M: ArrayLike) -> Element:
        blocks = self._diagonal_blocks(np.asarray(M, dtype=float))
        return Element(*(f.from_matrix(b) for f, b in zip(self.factors, blocks, strict=True)))

    def adjoint(self, g: Element) -> np.ndarray:
        lead = np.shape(g.s)
        Ad = np.zeros(lead + (self.dim, self.dim))
        for f, gi, s in zip(self.factors, g, self.slices, strict=True):
            Ad[..., s, s] = f.adjoint(gi)
        return Ad

    def to_matrix4(self, g: Element) -> np.ndarray:
        """The affine map T = A S E of eq. 2.1 (maps the element onto the canonical one), (..., 4, 4).

        Not a homomorphism of M (whose product is factorwise); its inverse on orientation-preserving maps is the
        RQ decomposition ``lieshape.elements.decompose_affine`` (Theorem 2.3.1).
        """
        E, A, s = g
        L = self.shear.to_matrix4(A)[..., :3, :3] * np.asarray(s)[..., None, None]
        return affine_compose_linear(L, E)


NEAR_RANGE = 2.0**960  #: beyond it affine_compose_linear scales L by a power of 2 around the products


def affine_compose_linear(L: np.ndarray, E: np.ndarray) -> np.ndarray:
    """[L 0; 0 1] @ E for linear parts L (..., 3, 3) and rigid motions E (..., 4, 4). A map whose L comes near the
    float64 range (entries beyond 2^960) is composed with L scaled by a power of 2 and the result scaled back
    (exact): the terms of L d would overflow where their sum, the result, is representable (issue 15)."""
    out = np.zeros(np.broadcast_shapes(L.shape[:-2], E.shape[:-2]) + (4, 4))
    with np.errstate(invalid="ignore"):
        size = np.abs(L).max(axis=(-2, -1), keepdims=True)
        e = np.where(size > NEAR_RANGE, np.frexp(size)[1], 0)
    out[..., :3, :] = np.ldexp(np.ldexp(L, -e) @ E[..., :3, :], e)
    out[..., 3, 3] = 1.0
    return out


TET = ProductGroup(ShearTet, "M_tet")
TRIANGLE = ProductGroup(ShearTri, "M_tri")
