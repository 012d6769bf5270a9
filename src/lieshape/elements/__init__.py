"""Elements: tetrahedra, triangles and affine maps as points of M (thesis sec. 2.3, 3.3)."""

from .affine_maps import as_map_stack, check_affine, compose_affine, decompose_affine
from .canonical import TET_CANONICAL, TRIANGLE_CANONICAL, Canonical
from .encode import decode, element_maps, encode, group_of, triangle_fourth_vertex

__all__ = [
    "TET_CANONICAL",
    "TRIANGLE_CANONICAL",
    "Canonical",
    "as_map_stack",
    "check_affine",
    "compose_affine",
    "decode",
    "decompose_affine",
    "element_maps",
    "encode",
    "group_of",
    "triangle_fourth_vertex",
]
