"""Meshes as points of M^n (thesis sec. 3.3.1): encoding, tangents, reconstruction, interpolation and morphing.

``interpolation(V0, V1, F, method=...)`` (``methods``) builds the path object of any method of
``registry.MESH_INTERPOLATION``: ``MeshInterpolation`` (``lie``, Alg. 5; ``lie-unwrap``; ``linear``; ``lie-bodies``),
``SegmentedInterpolation`` (Alg. 6) or ``WindingInterpolation`` (multi-turn twists and large bends); each does all
per-pair work once and returns the vertices at any real t. ``MeshSpline(keys, F, times)`` is the C1 curve through K
key meshes (sec. 2.4.1). ``MeshMorph`` blends several targets (Fig. 5.2, 5.5).

>>> import numpy as np
>>> from lieshape import shapes
>>> from lieshape.meshes import interpolation
>>> V, F = shapes.cylinder()
>>> path = interpolation(V, shapes.twist(V, 3 * np.pi), F)  # lie-winding, set up once
>>> bool(np.abs(path(0.5) - shapes.twist(V, 1.5 * np.pi)).max() < 0.01)  # then per frame
True
"""

from .encoding import MeshTangent, blend_tangents, element_vertices, encode_mesh, mesh_exp, mesh_log
from .interpolate import MeshInterpolation, MeshMorph
from .methods import interpolation
from .reconstruct import LeastSquaresReconstructor, PoissonReconstructor, make_reconstructor
from .segmented import SegmentedInterpolation
from .spline import MeshSpline
from .winding import WindingInterpolation

__all__ = [
    "LeastSquaresReconstructor",
    "MeshInterpolation",
    "MeshMorph",
    "MeshSpline",
    "MeshTangent",
    "PoissonReconstructor",
    "SegmentedInterpolation",
    "WindingInterpolation",
    "blend_tangents",
    "element_vertices",
    "encode_mesh",
    "interpolation",
    "make_reconstructor",
    "mesh_exp",
    "mesh_log",
]
