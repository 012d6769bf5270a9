"""The Lie groups of the thesis, batched: SE(3), the shear groups G_A, the scale group G_S and their product M.

Every group is an instance of a :class:`LieGroup` subclass with the same maps (``base``); ``ALL_GROUPS`` lists them.
"""

from .base import LieGroup, MatrixGroup
from .product import TET, TRIANGLE, Element, ProductGroup
from .scale import Scale, ScaleGroup
from .se3 import SE3, SE3Group
from .shear import ShearGroup, ShearTet, ShearTri

ALL_GROUPS: tuple[LieGroup, ...] = (SE3, ShearTet, ShearTri, Scale, TET, TRIANGLE)

__all__ = [
    "ALL_GROUPS",
    "SE3",
    "TET",
    "TRIANGLE",
    "Element",
    "LieGroup",
    "MatrixGroup",
    "ProductGroup",
    "SE3Group",
    "Scale",
    "ScaleGroup",
    "ShearGroup",
    "ShearTet",
    "ShearTri",
]
