"""Analytic bend of a shape along z into a circular arc: a ground-truth deformation for interpolation tests."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..errors import LieshapeError


def bend(V: ArrayLike, angle: float, length: float | None = None) -> np.ndarray:
    """Bend a shape lying along z (z = 0 to ``length``) into a circular arc of total angle ``angle`` in the xz plane.

    The centre line (0, 0, z) goes to ``(R (1 - cos t), 0, R sin t)`` with ``t = angle z / length`` and
    ``R = length / angle``: arc length along it equals z, the z = 0 end stays put with its tangent along +z, and a
    positive angle bends towards +x (centre of curvature (R, 0, 0)). The cross-section at z is turned right-handed
    about +y by t, so an offset (x, y) lands at ``centre + x (cos t, 0, -sin t) + y (0, 1, 0)``: distance R - x from
    the centre of curvature (a pure bend), y unchanged. ``length`` defaults to the max z of V. Written with
    sin(t)/t and (1 - cos t)/t, so it is smooth in ``angle`` and exactly the identity at 0.

    Parameters
    ----------
    V : (..., 3) array of points
    angle : float, radians (any real; negative bends towards -x)

    Returns
    -------
    V' : (..., 3) float64

    Examples
    --------
    >>> from lieshape.shapes import cylinder
    >>> V, F = cylinder(length=4.0)
    >>> W = bend(V, np.pi / 2)       # a quarter circle of radius R = 8 / pi; the z = 4 end lands at (R, 0, R)
    >>> bool(np.allclose(W[V[:, 2] == 4.0].mean(axis=0), [8 / np.pi, 0.0, 8 / np.pi]))
    True
    """
    V = np.array(V, dtype=float)
    if V.shape[-1:] != (3,):
        raise LieshapeError(f"V must have shape (..., 3), got {V.shape}")
    if V.size == 0:
        return V
    L = float(V[..., 2].max()) if length is None else float(length)
    if not (np.isfinite(L) and L > 0):
        raise LieshapeError(f"length must be a finite number > 0, got {L!r}")
    x, y, z = V[..., 0], V[..., 1], V[..., 2]
    t = float(angle) * z / L
    sinc = np.sinc(t / np.pi)  # sin(t) / t
    cosc = 0.5 * t * np.sinc(t / (2.0 * np.pi)) ** 2  # (1 - cos t) / t = 2 sin^2(t/2) / t
    return np.stack([z * cosc + x * np.cos(t), y, z * sinc - x * np.sin(t)], axis=-1)
