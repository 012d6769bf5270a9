"""A tetrahedral bar along z (each cube cell split into 6 tetrahedra, Kuhn/Freudenthal)."""

from __future__ import annotations

import itertools

import numpy as np

from ._util import count, lattice, positive


def _kuhn_tets() -> np.ndarray:
    """The 6 tetrahedra of the unit cube around its main diagonal, as corner offsets (6, 4, 3), positive volume."""
    tets = []
    for perm in itertools.permutations(range(3)):
        p = np.zeros((4, 3), dtype=np.int64)
        for step, axis in enumerate(perm):
            p[step + 1 :] += np.eye(3, dtype=np.int64)[axis]
        if np.linalg.det((p[1:] - p[0]).astype(float)) < 0:
            p[[2, 3]] = p[[3, 2]]
        tets.append(p)
    return np.array(tets)


def tet_bar(
    length: float = 4.0, width: float = 0.5, depth: float = 0.5, segments: tuple[int, int, int] = (20, 3, 3)
) -> tuple[np.ndarray, np.ndarray]:
    """Tetrahedral box ``[-width/2, width/2] x [-depth/2, depth/2] x [0, length]``, conforming, volumes > 0.

    A regular lattice of ``segments = (along z, along x, along y)`` cube cells, each split into 6 tetrahedra
    around its diagonal from the (min x, min y, min z) corner; every cell uses the same split, so shared faces match.
    With ``(nz, nx, ny)`` segments: ``(nx+1)(ny+1)(nz+1)`` vertices (336) and ``6 nx ny nz`` tets (1080) by default.

    Returns
    -------
    V : (n, 3) float64 vertex positions
    T : (m, 4) int64 tetrahedra

    Examples
    --------
    >>> V, T = tet_bar()
    >>> V.shape, T.shape
    ((336, 3), (1080, 4))
    """
    positive(length=length, width=width, depth=depth)
    nz, nx, ny = (count(f"segments[{i}]", s) for i, s in enumerate(segments))
    V, ids = lattice(nx, ny, nz, (-width / 2, -depth / 2, 0.0), (width / 2, depth / 2, length))
    base = np.stack(np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij"), -1).reshape(-1, 1, 1, 3)
    corners = base + _kuhn_tets()[None]  # (cells, 6, 4, 3)
    T = ids[corners[..., 0], corners[..., 1], corners[..., 2]]
    return V, T.reshape(-1, 4).astype(np.int64)
