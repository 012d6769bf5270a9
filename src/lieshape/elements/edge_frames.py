"""Edge frames of elements: the 3x3 matrix whose columns are an element's edges from its first vertex.

Tetrahedra: [u1 - u0, u2 - u0, u3 - u0]. Triangles get a third column along the normal n = e1 x e2:
``normal="unit"`` n / |n| (the fourth vertex of sec. 3.3, ``elements.encode.triangle_fourth_vertex``), or
``normal="sqrt"`` n / sqrt(|n|) (Sumner & Popovic 2004's fourth vertex, which scales with the triangle). The
deformation gradient of an element from rest to deformed is ``edge_frames(X) @ inv(edge_frames(X_rest))``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..errors import LieshapeError


def edge_frames(corners: ArrayLike, normal: str = "unit") -> np.ndarray:
    """Element corners (m, 3 | 4, 3) -> edge frames (m, 3, 3), columns e1, e2 and e3 or the scaled normal.

    >>> F = edge_frames(np.array([[[0.0, 0, 0], [2, 0, 0], [0, 2, 0]]]), normal="sqrt")
    >>> F[0, :, 2].tolist()
    [0.0, 0.0, 2.0]
    """
    P = np.asarray(corners, dtype=float)
    if P.ndim != 3 or P.shape[1:] not in ((3, 3), (4, 3)):
        raise LieshapeError(f"expected triangles (m, 3, 3) or tetrahedra (m, 4, 3), got {P.shape}")
    e1 = P[:, 1] - P[:, 0]
    e2 = P[:, 2] - P[:, 0]
    if P.shape[1] == 4:
        e3 = P[:, 3] - P[:, 0]
    else:
        n = np.cross(e1, e2)
        length = np.linalg.norm(n, axis=1, keepdims=True)
        if normal == "unit":
            e3 = n / np.where(length > 0, length, 1.0)
        elif normal == "sqrt":
            e3 = n / np.sqrt(np.where(length > 0, length, 1.0))
        else:
            raise LieshapeError(f"normal must be 'unit' or 'sqrt', got {normal!r}")
    return np.stack([e1, e2, e3], axis=2)
