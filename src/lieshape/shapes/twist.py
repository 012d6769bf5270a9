"""Analytic twist about a coordinate axis: a ground-truth deformation for interpolation tests."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..errors import LieshapeError


def twist(
    V: ArrayLike, angle: float, axis_start: float | None = None, axis_end: float | None = None, axis: str = "z"
) -> np.ndarray:
    """Rotate each point about the coordinate ``axis`` (through the origin) by ``angle (s - s0) / (s1 - s0)``.

    ``s`` is the point's coordinate along ``axis``; ``s0 = axis_start`` and ``s1 = axis_end`` default to the
    min and max of ``V`` along it. Points at s0 stay in place, points at s1 turn by ``angle`` (any real: 3 pi is
    1.5 turns); points outside [s0, s1] follow the same linear law. Rotations are right-handed about +axis
    (about z: x' = x cos t - y sin t, y' = x sin t + y cos t). The coordinate along the axis and the distance to it
    are kept.

    Parameters
    ----------
    V : (..., 3) array of points
    angle : float, radians at s1

    Returns
    -------
    V' : (..., 3) float64

    Examples
    --------
    >>> from lieshape.shapes import bar
    >>> V, F = bar()
    >>> W = twist(V, np.pi)          # the z = 4 end turned half a turn, the z = 0 end fixed
    >>> bool(np.allclose(W[V[:, 2] == 4.0][:, :2], -V[V[:, 2] == 4.0][:, :2]))
    True
    """
    V = np.array(V, dtype=float)
    if V.shape[-1:] != (3,):
        raise LieshapeError(f"V must have shape (..., 3), got {V.shape}")
    if axis not in ("x", "y", "z"):
        raise LieshapeError(f"axis must be 'x', 'y' or 'z', got {axis!r}")
    k = "xyz".index(axis)
    i, j = (k + 1) % 3, (k + 2) % 3
    s = V[..., k]
    if V.size == 0:
        return V
    s0 = float(s.min()) if axis_start is None else float(axis_start)
    s1 = float(s.max()) if axis_end is None else float(axis_end)
    if not s1 != s0:
        raise LieshapeError(f"axis_start and axis_end must differ, got {s0!r} and {s1!r}")
    t = float(angle) * (s - s0) / (s1 - s0)
    c, sn = np.cos(t), np.sin(t)
    out = V.copy()
    out[..., i] = c * V[..., i] - sn * V[..., j]
    out[..., j] = sn * V[..., i] + c * V[..., j]
    return out
