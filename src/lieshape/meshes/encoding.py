"""A mesh as a point of M^n, its tangent space, exp and log (thesis sec. 3.3.1, Alg. 5 lines 1-4).

``encode_mesh(V, F)`` encodes every element at once (tetrahedra, or triangles with the fourth vertex on the unit
normal). The tangent from mesh P0 to P1 is D = (log(M_P0,i^-1 M_P1,i))_i, left-trivialised per element; the point
at t is exp_{M_P0}(t D) = (M_P0,i exp(t d_i))_i. Multi-target morphing blends tangents with weights (Fig. 5.2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..elements import Canonical, decode, encode, group_of
from ..errors import LieshapeError, NonFiniteError, UnrepresentableError
from ..groups import Element, ProductGroup


def element_vertices(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Vertices (n, 3) and elements (m, k) -> element corner positions (m, k, 3)."""
    V = np.asarray(V, dtype=float)
    F = np.asarray(F)
    if V.ndim != 2 or V.shape[1] != 3:
        raise LieshapeError(f"vertices must have shape (n, 3), got {V.shape}")
    if F.ndim != 2 or F.shape[1] not in (3, 4):
        raise LieshapeError(f"elements must be triangles (m, 3) or tetrahedra (m, 4), got {F.shape}")
    return V[F]


def encode_mesh(V, F, canonical: Canonical | None = None) -> Element:
    """Encode every element of the mesh (V, F) into M^n in one batched call: Element with leading axis m."""
    return encode(element_vertices(V, F), canonical)


@dataclass
class MeshTangent:
    """A base mesh's elements ``base`` and a tangent ``D`` (m, dim) at it, on ``group``."""

    group: ProductGroup
    base: Element
    D: np.ndarray

    def at(self, t: float) -> Element:
        """exp_{base}(t D) for one t: Element with leading axis m."""
        return self.group.compose(self.base, self.group.exp(float(t) * self.D))

    def corners(self, t: float, canonical: Canonical | None = None) -> np.ndarray:
        """Corner positions (m, k, 3) of the elements at t (each element placed on its own)."""
        return decode(self.at(t), canonical)


def mesh_log(V0, V1, F, canonical: Canonical | None = None) -> MeshTangent:
    """The tangent D from mesh (V0, F) to (V1, F): log(M_P0,i^-1 M_P1,i) per element (sec. 3.3.1)."""
    G = group_of(np.shape(F)[1])
    p = encode_mesh(V0, F, canonical)
    q = encode_mesh(V1, F, canonical)
    return MeshTangent(G, p, G.between(p, q))


def mesh_exp(tangent: MeshTangent, t: float) -> Element:
    """exp_{M_P0}(t D) (Alg. 5 line 4)."""
    return tangent.at(t)


def blend_tangents(tangents: list[MeshTangent], weights) -> MeshTangent:
    """Weighted sum of tangents at one base mesh (multi-target morphing, Fig. 5.2/5.5)."""
    w = np.asarray(weights, dtype=float)
    if len(tangents) == 0 or w.shape != (len(tangents),):
        raise LieshapeError(f"need one weight per target: {len(tangents)} targets, weights {w.tolist()}")
    if not np.isfinite(w).all():
        raise NonFiniteError(f"morph weights must be finite numbers, got {w[~np.isfinite(w)][0]}")
    with np.errstate(over="ignore", invalid="ignore"):
        D = sum(wi * tg.D for wi, tg in zip(w, tangents, strict=True))
    if not np.isfinite(D).all():
        raise UnrepresentableError(
            f"the weighted tangent overflows float64 (weights {w.tolist()}): use smaller weights"
        )
    return MeshTangent(tangents[0].group, tangents[0].base, D)
