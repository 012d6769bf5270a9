"""The interface every Lie group in lieshape implements (one abstract class, one instance per group, as in jaxlie).

A group is an object: ``SE3``, ``ShearTet`` / ``ShearTri`` (G_A), ``Scale`` (G_S) and the products ``TET`` /
``TRIANGLE`` (M = SE(3) x G_A x G_S, thesis sec. 2.3.2) are instances of subclasses of :class:`LieGroup`, which
declares every map abstract: a group that misses one cannot be instantiated. Elements and tangent vectors are plain
numpy arrays (an ``Element`` of arrays for the products) with any leading batch shape, so the same call works on one
element or on a whole mesh. Each group fixes its element storage (``SE3``: (..., 4, 4); G_A: (..., 3, 3) or
(..., 2, 2); ``Scale``: (...,)) and its tangent layout (a (..., dim) vector). ``matrix`` is a faithful matrix
representation and ``from_matrix`` its inverse, so ``expm(hat(x)) == matrix(exp(x))``; ``to_matrix4`` embeds an
element as the 4x4 affine map it stands for (for M the map T = A S E of eq. 2.1).

Trivialisation: tangent vectors are **left-trivialised** (body frame). The tangent from p to q is
``log(inverse(p) @ q)`` and the geodesic is ``p exp(t x)`` (thesis eq. 2.4, App. A.1 "Geodesics", sec. 3.3.1
``exp_p(d) = p exp(d)``). Blending such vectors (chapter 3) blends body-frame velocities; ``adjoint(p)`` moves them
to the spatial frame.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Generic, TypeVar

import numpy as np
from numpy.typing import ArrayLike

ElementT = TypeVar("ElementT")


class LieGroup(ABC, Generic[ElementT]):
    """The maps every group implements; ``between`` and ``geodesic`` follow from them, the same for every group.

    Attributes: ``name`` (short, used in test ids and messages), ``dim`` (tangent size) and ``matrix_size`` (k of
    the faithful k x k representation).
    """

    name: str
    dim: int
    matrix_size: int

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name})"

    # --- group structure -------------------------------------------------------------------------------------
    @abstractmethod
    def identity(self, shape: tuple[int, ...] = ()) -> ElementT:
        """The identity, repeated over the batch shape ``shape``."""

    @abstractmethod
    def compose(self, a: ElementT, b: ElementT) -> ElementT:
        """a · b (batched; broadcasting over leading axes)."""

    @abstractmethod
    def inverse(self, g: ElementT) -> ElementT:
        """g^-1, in closed form."""

    # --- exp / log -------------------------------------------------------------------------------------------
    @abstractmethod
    def exp(self, x: ArrayLike) -> ElementT:
        """Tangent (..., dim) -> element: exp(hat(x)) in closed form (App. A.3)."""

    @abstractmethod
    def log(self, g: ElementT) -> np.ndarray:
        """Element -> tangent (..., dim), the principal logarithm (App. A.3); log(exp(x)) = x on the injectivity
        domain (every x for G_A and G_S, rotation angle < pi for SE(3))."""

    # --- algebra ---------------------------------------------------------------------------------------------
    @abstractmethod
    def hat(self, x: ArrayLike) -> np.ndarray:
        """Tangent vector (..., dim) -> algebra matrix (..., k, k) in the representation of ``matrix``."""

    @abstractmethod
    def vee(self, X: ArrayLike) -> np.ndarray:
        """Inverse of ``hat``."""

    @abstractmethod
    def matrix(self, g: ElementT) -> np.ndarray:
        """Faithful matrix representation (..., k, k) of an element."""

    @abstractmethod
    def from_matrix(self, M: ArrayLike) -> ElementT:
        """Inverse of ``matrix``: the element whose representation is M (..., k, k)."""

    @abstractmethod
    def adjoint(self, g: ElementT) -> np.ndarray:
        """Ad_g as a (..., dim, dim) matrix: ``vee(g hat(x) g^-1) = adjoint(g) @ x``."""

    # --- embedding as a 4x4 affine map -----------------------------------------------------------------------
    @abstractmethod
    def to_matrix4(self, g: ElementT) -> np.ndarray:
        """The 4x4 affine map (..., 4, 4) the element stands for (rigid motion, shear, uniform scale; T = A S E)."""

    # --- derived: the same for every group -------------------------------------------------------------------
    def between(self, a: ElementT, b: ElementT) -> np.ndarray:
        """Left-trivialised tangent from a to b: log(a^-1 b) (eq. 2.4)."""
        return self.log(self.compose(self.inverse(a), b))

    def geodesic(self, a: ElementT, x: np.ndarray, t: ArrayLike) -> ElementT:
        """a exp(t x) (eq. 2.4) for an array of t: result has shape t.shape + batch shape of a."""
        t = np.asarray(t, dtype=float)
        tx = t.reshape(t.shape + (1,) * (x.ndim)) * x
        return self.compose(a, self.exp(tx))


class MatrixGroup(LieGroup[np.ndarray]):
    """A group whose elements are stored as their own faithful matrices (SE(3), G_A): the identity is the identity
    matrix, compose the matrix product, and the adjoint, unless a subclass has a closed form, conjugation."""

    def identity(self, shape: tuple[int, ...] = ()) -> np.ndarray:
        n = self.matrix_size
        return np.broadcast_to(np.eye(n), tuple(shape) + (n, n)).copy()

    def compose(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.matmul(a, b)

    def matrix(self, g: np.ndarray) -> np.ndarray:
        return np.asarray(g)

    def from_matrix(self, M: ArrayLike) -> np.ndarray:
        return np.array(M, dtype=float)

    def adjoint(self, g: np.ndarray) -> np.ndarray:
        """Ad_g by conjugating the basis of the algebra: column i is vee(g hat(e_i) g^-1)."""
        G = self.matrix(g)
        Gi = self.matrix(self.inverse(g))
        basis = self.hat(np.eye(self.dim))  # (dim, k, k)
        conj = G[..., None, :, :] @ basis @ Gi[..., None, :, :]  # (..., dim, k, k)
        return np.swapaxes(self.vee(conj), -1, -2)
