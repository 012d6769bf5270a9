"""The icosphere: an icosahedron whose faces are split into four ``level`` times, projected onto the sphere."""

from __future__ import annotations

import numpy as np

from ._util import count, positive


def icosphere(level: int = 5, radius: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Closed sphere of ``20 * 4**level`` near-equilateral outward triangles and ``10 * 4**level + 2`` vertices.

    Returns
    -------
    V : (n, 3) float64 vertex positions, centred at the origin
    F : (m, 3) int64 triangles

    Examples
    --------
    >>> V, F = icosphere(2)
    >>> V.shape, F.shape
    ((162, 3), (320, 3))
    """
    level = count("level", level, 0)
    positive(radius=radius)
    p = (1.0 + np.sqrt(5.0)) / 2.0
    V = np.array(
        [[-1, p, 0], [1, p, 0], [-1, -p, 0], [1, -p, 0], [0, -1, p], [0, 1, p],
         [0, -1, -p], [0, 1, -p], [p, 0, -1], [p, 0, 1], [-p, 0, -1], [-p, 0, 1]],
        dtype=float,
    )  # fmt: skip
    F = np.array(
        [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2],
         [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5],
         [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]],
        dtype=np.int64,
    )  # fmt: skip
    for _ in range(level):
        # one midpoint per undirected edge, numbered after the existing vertices
        edges = np.sort(np.stack([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]], axis=1).reshape(-1, 2), axis=1)
        unique, inverse = np.unique(edges, axis=0, return_inverse=True)
        mid = len(V) + inverse.reshape(-1, 3)  # midpoints of edges (0 1), (1 2), (2 0) per face
        V = np.concatenate([V, 0.5 * (V[unique[:, 0]] + V[unique[:, 1]])])
        a, b, c = F.T
        ab, bc, ca = mid.T
        F = np.stack([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]], axis=1).transpose(2, 1, 0).reshape(-1, 3)
    V = radius * V / np.linalg.norm(V, axis=1, keepdims=True)
    return V, F.astype(np.int64)
