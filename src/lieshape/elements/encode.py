"""Elements <-> points of M (thesis sec. 2.3, 3.3; Theorem 2.3.1 and eq. A.1-A.2 in closed, batched form).

``encode(V)`` turns tetrahedra (n, 4, 3) or triangles (n, 3, 3) into ``Element(E, A, s)`` with T = A S E mapping
each onto the canonical element; ``decode`` inverts it. For a triangle the fourth vertex is u0 + unit normal;
its 2x2 shear (sec. 3.3) leaves the normal direction scaled by s.

With aligned edge matrix V (upper triangular) and canonical C, the linear map after alignment is L = C V^-1
(upper triangular): s = L_11, A = L / s. For the default canonical element this is eq. A.1-A.2.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..errors import DegenerateElementError, LieshapeError
from ..groups import TET, TRIANGLE, Element, ProductGroup
from ..groups.triangular_functions import upper_inverse
from .canonical import Canonical, default_canonical
from .frames import aligned_frame, degenerate_kind


def group_of(vertices_per_element: int) -> ProductGroup:
    return TET if vertices_per_element == 4 else TRIANGLE


def _check_shape(V: ArrayLike) -> np.ndarray:
    V = np.asarray(V, dtype=float)
    if V.ndim != 3 or V.shape[1:] not in ((4, 3), (3, 3)):
        raise LieshapeError(f"expected tetrahedra (n, 4, 3) or triangles (n, 3, 3), got shape {V.shape}")
    return V


def split_scale_shear(L: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Upper-triangular L with positive diagonal -> (A with A_11 = 1, s) such that L = s A."""
    s = L[..., 0, 0]
    return L / s[..., None, None], s


def encode(vertices: ArrayLike, canonical: Canonical | None = None) -> Element:
    """Tetrahedra (n, 4, 3) or triangles (n, 3, 3) -> Element(E, A, s) of M^n.

    Raises DegenerateElementError naming how many and which elements are degenerate or inverted.

    >>> e = encode(np.array([[[0.0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 0, 2]]]))
    >>> float(e.s[0]), bool(np.allclose(e.A[0], np.eye(3)))
    (0.5, True)
    """
    V = _check_shape(vertices)
    canonical = canonical or default_canonical(V.shape[1])
    if canonical.vertices.shape[0] != V.shape[1]:
        raise LieshapeError("canonical element and elements differ in kind (tetrahedron vs triangle)")
    E, Vm, bad = aligned_frame(V)
    if bad.any():
        raise DegenerateElementError(degenerate_kind(V, bad), np.flatnonzero(bad), len(V))
    L = canonical.C @ upper_inverse(Vm)
    A, s = split_scale_shear(L)
    return Element(E, A, s)


def decode(element: Element, canonical: Canonical | None = None) -> np.ndarray:
    """Element(E, A, s) -> vertices (n, 4, 3) for tets (3x3 shear) or (n, 3, 3) for triangles (2x2 shear)."""
    E, A, s = element
    m = A.shape[-1]
    canonical = canonical or default_canonical(m + 1)
    return decode_aligned(E, upper_inverse(A * np.asarray(s)[..., None, None]) @ canonical.C)


def decode_aligned(E: np.ndarray, Vm: np.ndarray) -> np.ndarray:
    """Rigid parts E (..., 4, 4) and aligned edge matrices V_m (..., m, m) (columns: the edges after the alignment
    E) -> vertices (..., m + 1, 3): u0 = -R^T d, u0 + R^T[:, :m] V_m."""
    m = Vm.shape[-1]
    R = E[..., :3, :3]
    d = E[..., :3, 3]
    Rt = np.swapaxes(R, -1, -2)
    u0 = -np.einsum("...ij,...j->...i", Rt, d)
    edges = np.einsum("...ij,...jk->...ki", Rt[..., :, :m], Vm)  # (..., m, 3)
    return np.concatenate([u0[..., None, :], u0[..., None, :] + edges], axis=-2)


def element_maps(element: Element, canonical: Canonical | None = None) -> np.ndarray:
    """The affine maps (n, 4, 4) taking each element onto the canonical one: E_Delta^-1 A S E (eq. 2.1, 2.7)."""
    m = element.A.shape[-1]
    canonical = canonical or default_canonical(m + 1)
    T = group_of(m + 1).to_matrix4(element)
    return np.linalg.inv(canonical.E) @ T


def triangle_fourth_vertex(triangles: ArrayLike) -> np.ndarray:
    """Triangles (n, 3, 3) -> tetrahedra (n, 4, 3) with u3 = u0 + unit normal (sec. 3.3, Fig. 3.1)."""
    T = _check_shape(triangles)
    nrm = np.cross(T[:, 1] - T[:, 0], T[:, 2] - T[:, 0])
    length = np.linalg.norm(nrm, axis=-1, keepdims=True)
    return np.concatenate([T, (T[:, 0] + nrm / np.where(length > 0, length, 1.0))[:, None]], axis=1)
