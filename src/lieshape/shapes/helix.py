"""A closed tube swept along a helix."""

from __future__ import annotations

import numpy as np

from ..errors import LieshapeError
from ._util import count, positive, ring_points, tube_faces


def helix(
    turns: float = 2.0,
    radius: float = 1.0,
    pitch: float = 1.0,
    tube_radius: float = 0.15,
    segments: int | None = None,
    sectors: int = 12,
) -> tuple[np.ndarray, np.ndarray]:
    """Closed tube of ``tube_radius`` around the helix ``(radius cos t, radius sin t, pitch t / (2 pi))``.

    With t in [0, 2 pi turns] the centre line starts at (radius, 0, 0) and rises along +z by ``pitch`` per turn
    (counter-clockwise seen from +z). Rings lie in the Frenet normal planes; both ends are closed by triangle fans
    (centre vertices last: start then end) and faces point outward. ``segments`` (default ``round(64 turns)``) is
    the number of tube segments. Faces ``2 sectors (segments + 1)``: 3096 faces and 1550 vertices by default. The
    tube must not touch itself: ``tube_radius`` below the curvature radius and, for more than one turn, below half
    the gap between turns.

    Returns
    -------
    V : (n, 3) float64 vertex positions
    F : (m, 3) int64 triangles

    Examples
    --------
    >>> V, F = helix()
    >>> V.shape, F.shape
    ((1550, 3), (3096, 3))
    """
    positive(turns=turns, radius=radius, tube_radius=tube_radius)
    if not (np.isfinite(pitch) and pitch >= 0):
        raise LieshapeError(f"pitch must be a finite number >= 0, got {pitch!r}")
    segments = count("segments", max(3, round(64 * turns)) if segments is None else segments, 3)
    sectors = count("sectors", sectors, 3)
    h = pitch / (2.0 * np.pi)
    speed = np.hypot(radius, h)
    if tube_radius >= speed**2 / radius:
        raise LieshapeError(f"tube_radius {tube_radius!r} must be below the curvature radius {speed**2 / radius:.6g}")
    if turns > 1 and 2 * tube_radius >= pitch * radius / speed:
        raise LieshapeError(f"tube_radius {tube_radius!r} too large: neighbouring turns would touch")
    t = np.linspace(0.0, 2.0 * np.pi * turns, segments + 1)
    c, s = np.cos(t), np.sin(t)
    centres = np.stack([radius * c, radius * s, h * t], -1)
    N = np.stack([-c, -s, np.zeros_like(t)], -1)  # towards the axis
    B = np.stack([h * s, -h * c, np.full_like(t, radius)], -1) / speed  # T x N, so (N, B, T) is right-handed
    V = ring_points(centres, N, B, tube_radius, sectors)
    V = np.concatenate([V, centres[[0, -1]]])
    return V, tube_faces(len(t), sectors, True, True)
