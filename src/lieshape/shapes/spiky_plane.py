"""An open square plane with a few smooth raised spikes (thesis sec. 3.6, Fig. 3.13)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..errors import LieshapeError
from ._util import count, positive, quad_triangles


def spiky_plane(
    size: float = 2.0, resolution: int = 40, spikes: ArrayLike | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Square ``[-size/2, size/2]^2`` in the z = 0 plane with smooth spikes, triangles facing +z.

    ``spikes`` is a sequence of ``(x, y, height, radius)``; each adds ``height (1 - (d / radius)^2)^3`` within
    distance d < radius of (x, y) (a C2 bump, exactly flat outside). The default is three spikes near the +x side:
    x = 0.3 size, y in {-0.25, 0, 0.25} size, height 0.2 size, radius 0.1 size. The grid has ``resolution`` cells a
    side: ``(resolution + 1)^2`` vertices (1681) and ``2 resolution^2`` faces (3200) by default.

    Returns
    -------
    V : (n, 3) float64 vertex positions (vertex ``i (resolution + 1) + j`` at x index i, y index j)
    F : (m, 3) int64 triangles

    Examples
    --------
    >>> V, F = spiky_plane()
    >>> V.shape, F.shape, round(float(V[:, 2].max()), 3)
    ((1681, 3), (3200, 3), 0.4)
    """
    positive(size=size)
    n = count("resolution", resolution)
    if spikes is None:
        spikes = [(0.3 * size, y * size, 0.2 * size, 0.1 * size) for y in (-0.25, 0.0, 0.25)]
    bumps = np.asarray(spikes, dtype=float).reshape(-1, 4)
    if not np.isfinite(bumps).all() or (bumps[:, 3] <= 0).any():
        raise LieshapeError("spikes must be finite (x, y, height, radius) with radius > 0")
    u = np.linspace(-size / 2, size / 2, n + 1)
    X, Y = np.meshgrid(u, u, indexing="ij")
    Z = np.zeros_like(X)
    for x, y, height, r in bumps:
        q = np.clip(1.0 - ((X - x) ** 2 + (Y - y) ** 2) / r**2, 0.0, None)
        Z += height * q**3
    V = np.stack([X, Y, Z], -1).reshape(-1, 3)
    ids = np.arange(len(V), dtype=np.int64).reshape(n + 1, n + 1)
    F = quad_triangles(ids[:-1, :-1], ids[1:, :-1], ids[1:, 1:], ids[:-1, 1:])
    return V, F
