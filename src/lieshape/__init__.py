"""lieshape: deform, interpolate, morph and transfer deformations of 3D triangle and tetrahedral meshes.

Every element (tetrahedron, or triangle with a fourth vertex on its unit normal) is a point of the Lie group
M = SE(3) x G_A x G_S (Bansal, *3D Shape Deformations: A Lie Group Based Approach*, ch. 2-5). Arrays in and out:
vertices (n, 3) float64, faces (m, 3) or tets (m, 4) int.

The layers, each importing only those before it: ``groups`` (the Lie groups and their closed forms, App. A) ->
``elements`` (one element <-> (E, A, s), sec. 2.3) -> ``affine`` (interpolating affine maps, ch. 2) -> ``meshes``
(M^n, ch. 5) -> ``deform`` (ch. 3) -> ``transfer`` (ch. 4); ``linalg`` (sparse solvers), ``io``, ``shapes``
(bundled meshes) and ``registry`` (method names) beside them; ``render``, ``gui``, ``bench``, ``compare`` and
``cli`` on top. The names below are imported from their modules on first use, so ``import lieshape`` stays cheap.

>>> import numpy as np
>>> import lieshape
>>> V, F = lieshape.shapes.bar()
>>> path = lieshape.interpolation(V, lieshape.shapes.twist(V, np.pi), F)
>>> path(0.0).shape
(852, 3)
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

from .errors import ArrayShapeError, LieshapeError, NumericalError

__version__ = "0.1.0"

_SUBPACKAGES = ("affine", "deform", "elements", "groups", "io", "linalg", "meshes", "registry", "shapes", "transfer")
_NAMES = {  # public name -> the module that defines it
    "interpolate_maps": "affine",
    "interpolate_elements": "affine",
    "affine_spline": "affine",
    "encode": "elements",
    "decode": "elements",
    "decompose_affine": "elements",
    "interpolation": "meshes",
    "MeshMorph": "meshes",
    "encode_mesh": "meshes",
    "Deformer": "deform",
    "DeformationSpace": "deform",
    "Motion": "deform",
    "make_transfer": "transfer",
    "DeformationTransfer": "transfer",
    "read_markers": "transfer",
    "read_mesh": "io",
    "write_mesh": "io",
    "read_sequence": "io",
}

__all__ = ["ArrayShapeError", "LieshapeError", "NumericalError", "__version__", *_SUBPACKAGES, *_NAMES]

if TYPE_CHECKING:
    from . import affine, deform, elements, groups, io, linalg, meshes, registry, shapes, transfer  # noqa: F401
    from .affine import affine_spline, interpolate_elements, interpolate_maps  # noqa: F401
    from .deform import DeformationSpace, Deformer, Motion  # noqa: F401
    from .elements import decode, decompose_affine, encode  # noqa: F401
    from .io import read_mesh, read_sequence, write_mesh  # noqa: F401
    from .meshes import MeshMorph, encode_mesh, interpolation  # noqa: F401
    from .transfer import DeformationTransfer, make_transfer, read_markers  # noqa: F401


def __getattr__(name: str) -> Any:
    if name in _SUBPACKAGES:
        return import_module(f"{__name__}.{name}")
    if name in _NAMES:
        return getattr(import_module(f"{__name__}.{_NAMES[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
