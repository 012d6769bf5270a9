"""The boundary triangles of a tetrahedral mesh."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..errors import LieshapeError


def boundary_faces(T: ArrayLike) -> np.ndarray:
    """Triangles that belong to exactly one tetrahedron of ``T``, oriented outward.

    ``T`` (m, 4) int holds positively oriented tetrahedra (a, b, c, d) (``(b - a) x (c - a) . (d - a) > 0``); the
    outward faces of each are (b, c, d), (a, d, c), (a, b, d), (a, c, b). The result indexes the same vertices as T,
    in tetrahedron order.

    Returns
    -------
    F : (k, 3) int64 triangles

    Examples
    --------
    >>> from lieshape.shapes import tet_bar
    >>> V, T = tet_bar()
    >>> boundary_faces(T).shape
    (516, 3)
    """
    T = np.asarray(T)
    if T.ndim != 2 or T.shape[1] != 4 or T.dtype.kind not in "iu":
        raise LieshapeError(f"T must be an (m, 4) integer array, got shape {T.shape} dtype {T.dtype}")
    F = T[:, [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]]].reshape(-1, 3).astype(np.int64)
    if len(F) == 0:
        return F
    _, inverse, counts = np.unique(np.sort(F, axis=1), axis=0, return_inverse=True, return_counts=True)
    return F[counts[inverse.ravel()] == 1]
