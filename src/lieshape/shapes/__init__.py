"""Bundled meshes generated in code and analytic deformations that serve as ground truth for interpolation.

Meshes return ``(V, F)`` with V (n, 3) float64 and F (m, 3) int64 outward triangles (or (m, 4) int64 tetrahedra
with positive volume); deformations map (..., 3) points to (..., 3) points.

>>> import numpy as np
>>> from lieshape.shapes import bar, twist
>>> V, F = bar()
>>> twist(V, 3 * np.pi).shape
(852, 3)
"""

from .bar import bar
from .bend import bend
from .boundary_faces import boundary_faces
from .capsule import capsule
from .collapse import collapse
from .cylinder import cylinder
from .helix import helix
from .icosphere import icosphere
from .spiky_plane import spiky_plane
from .tet_bar import tet_bar
from .twist import twist

__all__ = [
    "bar",
    "bend",
    "boundary_faces",
    "capsule",
    "collapse",
    "cylinder",
    "helix",
    "icosphere",
    "spiky_plane",
    "tet_bar",
    "twist",
]
