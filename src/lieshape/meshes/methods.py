"""Every mesh interpolation method by name (thesis ch. 5): ``interpolation(V0, V1, F, method, reconstruct)``.

This module sits above all the path modules and imports each of them; none imports it. The names and their
descriptions are ``registry.MESH_INTERPOLATION`` (what the command line, the browser app and the comparisons
offer); ``BUILDERS`` maps each name to the constructor of its path object (``tests/test_registry.py`` holds the
two equal).

>>> import numpy as np
>>> from lieshape import shapes
>>> V, F = shapes.bar(segments=(6, 2, 2))
>>> path = interpolation(V, shapes.twist(V, np.pi / 2), F, method="lie-winding")
>>> bool(np.allclose(path(0.0), V)), path(0.5).shape == V.shape
(True, True)
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from typing import Any

from ..registry import DEFAULT_MESH_INTERPOLATION, MESH_INTERPOLATION, RECONSTRUCTION
from .adaptive import AdaptiveInterpolation
from .interpolate import METHODS as MESH_INTERPOLATION_METHODS
from .interpolate import MeshInterpolation
from .segmented import SegmentedInterpolation, recommended
from .spline import spline_pair
from .winding import WindingInterpolation

__all__ = ["BUILDERS", "interpolation"]

BUILDERS: dict[str, Callable[..., Any]] = {
    # lie-winding where the element paths fit together, linear corners where they do not
    "lie-adaptive": AdaptiveInterpolation,
    # Alg. 6 with the rotation test, lie-unwrap pieces and chained stitching
    "lie-segmented": recommended,
    # Alg. 6 as published
    "lie-segmented-thesis": SegmentedInterpolation,
    # multi-turn twists and large bends
    "lie-winding": WindingInterpolation,
    # C1 through K keyframes (``spline.MeshSpline``); two keys: the lie-winding path
    "lie-spline": spline_pair,
    **{name: partial(MeshInterpolation, method=name) for name in MESH_INTERPOLATION_METHODS},
}


def interpolation(V0, V1, F, method: str = DEFAULT_MESH_INTERPOLATION, reconstruct: str = "poisson"):
    """The path object of ``method`` (any name of ``registry.MESH_INTERPOLATION``) from (V0, F) to (V1, F), with
    reconstruction ``reconstruct``; called with t it returns the vertices (n, 3) at t, for any real t."""
    MESH_INTERPOLATION.check(method)
    RECONSTRUCTION.check(reconstruct)
    return BUILDERS[method](V0, V1, F, reconstruct=reconstruct)
