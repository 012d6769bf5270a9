"""Private helpers shared by the mesh generators: quad splitting, tube faces, rings of points, argument checks."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from ..errors import LieshapeError


def positive(**values: float) -> None:
    """Raise LieshapeError unless every keyword value is a finite number > 0."""
    for name, v in values.items():
        if not (np.isfinite(v) and v > 0):
            raise LieshapeError(f"{name} must be a finite number > 0, got {v!r}")


def count(name: str, value: float, minimum: int = 1) -> int:
    """``value`` as an int >= ``minimum``, else LieshapeError."""
    if int(value) != value or value < minimum:
        raise LieshapeError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def quad_triangles(a: ArrayLike, b: ArrayLike, c: ArrayLike, d: ArrayLike) -> np.ndarray:
    """Split quads (a, b, c, d), counter-clockwise seen from their front, into triangles (a, b, c), (a, c, d)."""
    a, b, c, d = (np.asarray(x).ravel() for x in (a, b, c, d))
    return np.stack([np.stack([a, b, c], -1), np.stack([a, c, d], -1)], axis=1).reshape(-1, 3).astype(np.int64)


def ring_points(centers: np.ndarray, e1: np.ndarray, e2: np.ndarray, radius: ArrayLike, sectors: int) -> np.ndarray:
    """Points ``c + r (cos t e1 + sin t e2)``, t = 2 pi j / sectors, ring after ring: (n * sectors, 3)."""
    t = 2.0 * np.pi * np.arange(sectors) / sectors
    r = np.broadcast_to(np.asarray(radius, dtype=float), (len(centers),))[:, None, None]
    cos, sin = np.cos(t)[None, :, None], np.sin(t)[None, :, None]
    P = centers[:, None, :] + r * (cos * e1[:, None, :] + sin * e2[:, None, :])
    return P.reshape(-1, 3)


def tube_faces(n_rings: int, sectors: int, start_cap: bool, end_cap: bool) -> np.ndarray:
    """Triangles of a tube of ``n_rings`` rings (vertex ``i * sectors + j``), optionally closed by fans.

    Rings run along the tube's tangent and the sector angle turns counter-clockwise about it, so the faces point
    outward. The fan centres are vertices ``n_rings * sectors`` (start) and the next one (end), in that order.
    """
    idx = np.arange(n_rings * sectors, dtype=np.int64).reshape(n_rings, sectors)
    nxt = np.roll(idx, -1, axis=1)
    F: list[np.ndarray] = [quad_triangles(idx[:-1], nxt[:-1], nxt[1:], idx[1:])]
    centre = n_rings * sectors
    if start_cap:
        F.append(np.stack([np.full(sectors, centre), nxt[0], idx[0]], -1))
        centre += 1
    if end_cap:
        F.append(np.stack([np.full(sectors, centre), idx[-1], nxt[-1]], -1))
    return np.concatenate(F).astype(np.int64)


def lattice(nx: int, ny: int, nz: int, lo: Sequence[float], hi: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """Points of a regular (nx+1, ny+1, nz+1) lattice in the box [lo, hi] and their ids, shaped like the lattice."""
    axes = [np.linspace(lo[k], hi[k], n + 1) for k, n in enumerate((nx, ny, nz))]
    V = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    return V, np.arange(len(V), dtype=np.int64).reshape(nx + 1, ny + 1, nz + 1)
