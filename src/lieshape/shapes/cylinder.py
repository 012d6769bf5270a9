"""A closed (or open) cylinder along z."""

from __future__ import annotations

import numpy as np

from ._util import count, positive, ring_points, tube_faces


def cylinder(
    length: float = 4.0, radius: float = 0.5, rings: int = 40, sectors: int = 24, caps: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """Cylinder of ``radius`` around the z axis from z = 0 to z = ``length``, faces pointing outward.

    The side has ``rings`` segments along z (``rings + 1`` rings of ``sectors`` vertices, the first at angle 0 on
    +x); with ``caps`` each end is closed by a triangle fan around a centre vertex (the last two vertices: z = 0
    then z = length). Faces ``2 sectors (rings + caps)``: 1968 faces and 986 vertices by default.

    Returns
    -------
    V : (n, 3) float64 vertex positions
    F : (m, 3) int64 triangles

    Examples
    --------
    >>> V, F = cylinder()
    >>> V.shape, F.shape
    ((986, 3), (1968, 3))
    """
    positive(length=length, radius=radius)
    rings, sectors = count("rings", rings), count("sectors", sectors, 3)
    z = np.linspace(0.0, length, rings + 1)
    n = len(z)
    centres = np.stack([np.zeros(n), np.zeros(n), z], -1)
    V = ring_points(centres, np.tile([1.0, 0, 0], (n, 1)), np.tile([0, 1.0, 0], (n, 1)), radius, sectors)
    if caps:
        V = np.concatenate([V, [[0.0, 0.0, 0.0], [0.0, 0.0, float(length)]]])
    return V, tube_faces(n, sectors, bool(caps), bool(caps))
