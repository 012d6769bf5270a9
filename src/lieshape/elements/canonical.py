"""The canonical element that every element is mapped onto (thesis sec. 2.3, 2.5.1, eq. 2.7).

Default tetrahedron (0,0,0), (1,0,0), (1,1,0), (0,0,1); default triangle (0,0,0), (1,0,0), (1,1,0). Another
canonical element Delta_1 is supported as in sec. 2.5.1: an element keeps its rigid part E_p, and its shear and
scale become those of the linear map from the aligned element to the aligned Delta_1, so that the map onto
Delta_1 is ``T_1 = E_Delta1^-1 A_p1 S_p1 E_p`` (eq. 2.7).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..errors import LieshapeError
from .frames import aligned_frame

DEFAULT_TET = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 0, 1]])
DEFAULT_TRIANGLE = DEFAULT_TET[:3].copy()


@dataclass(frozen=True)
class Canonical:
    """A canonical element: its vertices, its rigid alignment E (4x4) and its aligned edge matrix C.

    C is upper triangular (3x3 for tets, 2x2 for triangles) with positive diagonal: the coordinates of
    u1 - u0, u2 - u0 (, u3 - u0) after the alignment E.
    """

    vertices: np.ndarray
    E: np.ndarray
    C: np.ndarray

    @property
    def is_tet(self) -> bool:
        return self.vertices.shape[0] == 4

    @classmethod
    def from_vertices(cls, vertices: ArrayLike) -> Canonical:
        v = np.asarray(vertices, dtype=float)
        if v.shape not in ((4, 3), (3, 3)):
            raise LieshapeError(f"canonical element must be (4, 3) or (3, 3) vertices, got {v.shape}")
        E, C, bad = aligned_frame(v[None])
        if bad.any():
            raise LieshapeError("canonical element is degenerate or inverted")
        return cls(v.copy(), E[0], C[0])


TET_CANONICAL = Canonical.from_vertices(DEFAULT_TET)
TRIANGLE_CANONICAL = Canonical.from_vertices(DEFAULT_TRIANGLE)


def default_canonical(n_vertices: int) -> Canonical:
    return TET_CANONICAL if n_vertices == 4 else TRIANGLE_CANONICAL
