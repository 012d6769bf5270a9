"""A box-shaped bar along z with a regular triangulation of its surface."""

from __future__ import annotations

import numpy as np

from ._util import count, lattice, positive, quad_triangles


def bar(
    length: float = 4.0, width: float = 0.5, depth: float = 0.5, segments: tuple[int, int, int] = (40, 5, 5)
) -> tuple[np.ndarray, np.ndarray]:
    """Closed triangulated box ``[-width/2, width/2] x [-depth/2, depth/2] x [0, length]``.

    Each side is a regular grid of ``segments = (along z, along x, along y)`` cells, each split into two right
    triangles; faces point outward. With ``(nz, nx, ny)`` segments there are ``4 (nx ny + nx nz + ny nz)`` faces
    and ``F / 2 + 2`` vertices: 1700 faces, 852 vertices by default.

    Returns
    -------
    V : (n, 3) float64 vertex positions
    F : (m, 3) int64 triangles

    Examples
    --------
    >>> V, F = bar()
    >>> V.shape, F.shape
    ((852, 3), (1700, 3))
    """
    positive(length=length, width=width, depth=depth)
    nz, nx, ny = (count(f"segments[{i}]", s) for i, s in enumerate(segments))
    n = (nx, ny, nz)
    V, ids = lattice(nx, ny, nz, (-width / 2, -depth / 2, 0.0), (width / 2, depth / 2, length))
    quads: list[np.ndarray] = []
    for k in range(3):
        i_ax, j_ax = (k + 1) % 3, (k + 2) % 3
        for side in (0, n[k]):
            g = np.take(ids, side, axis=k)  # remaining axes in increasing order
            if i_ax > j_ax:
                g = g.T
            a, b, c, d = g[:-1, :-1], g[1:, :-1], g[1:, 1:], g[:-1, 1:]  # counter-clockwise about +axis k
            quads.append(quad_triangles(a, b, c, d) if side else quad_triangles(a, d, c, b))
    used, F = np.unique(np.concatenate(quads), return_inverse=True)
    return V[used], F.reshape(-1, 3).astype(np.int64)
