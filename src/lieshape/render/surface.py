"""The triangles to draw for a mesh: its own for a triangle mesh, the boundary faces for a tet mesh, each with the
element it belongs to (so per-element values and handles colour the right triangles)."""

from __future__ import annotations

import numpy as np

from ..errors import LieshapeError

# the outward faces of a positively oriented tet (a, b, c, d), in the order of shapes.boundary_faces
_TET_FACES = [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]]


def check_mesh(V, F, name: str = "mesh") -> tuple[np.ndarray, np.ndarray]:
    """``V`` (n, 3) float and ``F`` (m, 3) or (m, 4) int with indices in range; LieshapeError naming ``name``."""
    V = np.asarray(V, dtype=float)
    F = np.asarray(F)
    if V.ndim != 2 or V.shape[1] != 3 or len(V) == 0:
        raise LieshapeError(f"{name}: vertices must be an (n, 3) array, got shape {V.shape}")
    if F.ndim != 2 or F.shape[1] not in (3, 4) or len(F) == 0 or F.dtype.kind not in "iu":
        raise LieshapeError(f"{name}: elements must be an (m, 3) or (m, 4) integer array, got {F.shape} {F.dtype}")
    if F.min() < 0 or F.max() >= len(V):
        raise LieshapeError(f"{name}: element indices out of range [0, {len(V)})")
    if not np.isfinite(V).all():
        raise LieshapeError(f"{name}: vertices are not all finite")
    return V, F.astype(np.int64)


def surface(F) -> tuple[np.ndarray, np.ndarray]:
    """``(S, owner)``: triangles (k, 3) to draw and, for each, the index of its element in ``F``."""
    F = np.asarray(F, dtype=np.int64)
    if F.shape[1] == 3:
        return F, np.arange(len(F))
    # shapes.boundary_faces, keeping which tet each face came from
    all_faces = F[:, _TET_FACES].reshape(-1, 3)
    _, inverse, counts = np.unique(np.sort(all_faces, axis=1), axis=0, return_inverse=True, return_counts=True)
    keep = counts[inverse.ravel()] == 1
    return all_faces[keep], np.repeat(np.arange(len(F)), 4)[keep]
