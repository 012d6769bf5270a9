"""The "cigar": a long thin capsule (a cylinder with hemispherical caps) along z."""

from __future__ import annotations

import numpy as np

from ..errors import LieshapeError
from ._util import count, positive, ring_points, tube_faces


def capsule(
    length: float = 6.0, radius: float = 0.3, rings: int = 48, sectors: int = 24, cap_rings: int = 6
) -> tuple[np.ndarray, np.ndarray]:
    """Closed capsule from z = 0 to z = ``length`` (caps included) around the z axis, faces pointing outward.

    The cylindrical part (z from ``radius`` to ``length - radius``) has ``rings`` segments, each hemisphere
    ``cap_rings`` segments of latitude ending in a pole vertex (the last two vertices: z = 0 then z = length).
    Faces ``2 sectors (rings + 2 cap_rings - 1)``: 2832 faces and 1418 vertices by default.

    Returns
    -------
    V : (n, 3) float64 vertex positions
    F : (m, 3) int64 triangles

    Examples
    --------
    >>> V, F = capsule()
    >>> V.shape, F.shape
    ((1418, 3), (2832, 3))
    """
    positive(length=length, radius=radius)
    rings, sectors, cap_rings = count("rings", rings), count("sectors", sectors, 3), count("cap_rings", cap_rings)
    if not length > 2 * radius:
        raise LieshapeError(f"length must exceed 2 * radius, got length {length!r} and radius {radius!r}")
    phi = 0.5 * np.pi * np.arange(1, cap_rings + 1) / cap_rings  # pole (excluded) to equator
    cap_r, cap_z = radius * np.sin(phi), radius * (1.0 - np.cos(phi))
    mid_z = np.linspace(radius, length - radius, rings + 1)[1:-1]
    r = np.concatenate([cap_r, np.full(len(mid_z), radius), cap_r[::-1]])
    z = np.concatenate([cap_z, mid_z, length - cap_z[::-1]])
    n = len(z)
    centres = np.stack([np.zeros(n), np.zeros(n), z], -1)
    V = ring_points(centres, np.tile([1.0, 0, 0], (n, 1)), np.tile([0, 1.0, 0], (n, 1)), r, sectors)
    V = np.concatenate([V, [[0.0, 0.0, 0.0], [0.0, 0.0, float(length)]]])
    return V, tube_faces(n, sectors, True, True)
