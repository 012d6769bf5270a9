"""The up axis of a mesh: one spelling (``+y``, ``-z``, ...), a guess from the geometry, and the fixed rotations
between up conventions. Every command, the browser app, the pictures and the exports read it from here.

Conventions. An up axis is a signed coordinate axis, written ``+x``, ``-x``, ``+y``, ``-y``, ``+z`` or ``-z``
(``x``, ``y``, ``z`` mean the ``+`` axis). The rotation that takes a mesh from up axis ``a`` to up axis ``b`` is
``rotation(a, b)``, a signed permutation matrix (exact in floating point, determinant +1), built from one rotation
per axis onto ``+z``:

- ``+z``: the identity; ``+y``: (x, y, z) -> (x, -z, y), Blender's reading of y-up data (its glTF and OBJ
  importers), so that ``rotation("+z", "+y")`` is (x, y, z) -> (x, z, -y), the glTF exporter's conversion and its
  exact inverse; ``+x``: (x, y, z) -> (y, z, x), a cyclic permutation;
- ``-a``: the rotation of ``+a`` followed by a half turn about x.

A y-up file written from z-up frames by ``rotation("+z", "+y")`` therefore imports into Blender (z up) equal to the
source, not turned about the vertical.

The guess (``guess_up``), for meshes that say nothing about their up axis (OBJ, PLY, OFF, STL):

1. an open surface whose faces mostly face one way (the area-weighted normals sum to more than half the area, a
   height field such as a terrain or the spiky plane) is up along that sum's largest axis;
2. a shape with two bounding-box extents equal (within 3 %) and the third different is a solid of revolution or a
   prism standing on its axis (the bundled bar, cylinder, capsule): up along the odd extent; all three equal
   (the bundled helix, a sphere): ``z``, lieshape's own convention;
3. otherwise ``y``, the convention of most OBJ data (scans, the Sumner horses and camel, the armadillo), whose
   left-right mirror plane makes the extents differ.

The sign (cases 2 and 3): figures carry more surface above their middle than below (legs and feet are thin), so
the axis points to the side where the area centroid lies, when it lies off the middle by more than 2 % of the
extent; else ``+``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from ..errors import LieshapeError

__all__ = ["UP_AXES", "UpGuess", "axis_vector", "guess_up", "parse_up", "rotate", "rotation"]

UP_AXES = ("+x", "-x", "+y", "-y", "+z", "-z")

_TO_Z = {  # rows: the rotation taking the axis onto +z
    "+z": ((1, 0, 0), (0, 1, 0), (0, 0, 1)),
    "+y": ((1, 0, 0), (0, 0, -1), (0, 1, 0)),
    "+x": ((0, 1, 0), (0, 0, 1), (1, 0, 0)),
}
_HALF_TURN_X = np.diag([1.0, -1.0, -1.0])
SYMMETRY_TOL = 0.03  # bounding-box extents within 3 % of the largest count as equal
NORMAL_SHARE = 0.5  # an open surface whose normals sum to more than this share of its area is a height field
SIGN_OFFSET = 0.02  # the area centroid off the middle by more than this share of the extent gives the sign


def parse_up(text: str, option: str = "up") -> str:
    """The canonical spelling (``+y``, ``-z``, ...) of an up axis written ``+y``, ``y``, ``-Z``, ...;
    LieshapeError naming ``option`` and the choices for anything else.

    >>> parse_up("y"), parse_up("-Z"), parse_up(" +x ")
    ('+y', '-z', '+x')
    """
    s = str(text).strip().lower()
    if s in ("x", "y", "z"):
        s = "+" + s
    if s not in UP_AXES:
        raise LieshapeError(f"{option}: expected an up axis, one of {', '.join(UP_AXES)}, got {text!r}")
    return s


def axis_vector(up: str) -> np.ndarray:
    """The unit vector of an up axis: ``axis_vector("-y")`` is (0, -1, 0)."""
    s = parse_up(up)
    v = np.zeros(3)
    v["xyz".index(s[1])] = -1.0 if s[0] == "-" else 1.0
    return v


def _to_z(up: str) -> np.ndarray:
    s = parse_up(up)
    R = np.array(_TO_Z["+" + s[1]], dtype=float)
    return _HALF_TURN_X @ R if s[0] == "-" else R


def rotation(source: str, target: str) -> np.ndarray:
    """The 3 x 3 rotation taking a mesh with up axis ``source`` to one with up axis ``target`` (column vectors:
    ``x_target = R @ x_source``); a signed permutation, exact. See the module's conventions.

    >>> rotation("+z", "+y").astype(int).tolist()   # (x, y, z) -> (x, z, -y): z-up data written as glTF
    [[1, 0, 0], [0, 0, 1], [0, -1, 0]]
    >>> bool((rotation("-x", "+y") @ axis_vector("-x") == axis_vector("+y")).all())
    True
    """
    return _to_z(target).T @ _to_z(source)


def rotate(V: ArrayLike, source: str, target: str) -> np.ndarray:
    """Vertices ``V`` (n, 3) turned from up axis ``source`` to ``target`` (a copy; V itself when they agree)."""
    V = np.asarray(V, dtype=float)
    if parse_up(source) == parse_up(target):
        return V
    return V @ rotation(source, target).T


class UpGuess(NamedTuple):
    """The guessed up axis and why, in a few words (for the one line the commands print)."""

    up: str
    reason: str


def guess_up(V: ArrayLike, F: ArrayLike) -> UpGuess:
    """Guess the up axis of the mesh (V, F) (triangles, or tetrahedra by their boundary) from its bounding box,
    face normals and area; see the module's rules.

    >>> from lieshape import shapes
    >>> guess_up(*shapes.bar()).up, guess_up(*shapes.spiky_plane()).up
    ('+z', '+z')
    >>> V, F = shapes.bar()
    >>> guess_up(rotate(V, "+z", "+y"), F).up   # the bar written y up
    '+y'
    """
    V = np.asarray(V, dtype=float)
    F = np.asarray(F)
    if V.ndim != 2 or V.shape[1] != 3 or len(V) == 0:
        raise LieshapeError(f"guess_up: expected an (n, 3) vertex array, got shape {V.shape}")
    if F.ndim == 2 and F.shape[1] == 4:
        from ..shapes import boundary_faces

        F = boundary_faces(F)
    if F.ndim != 2 or F.shape[1] != 3 or len(F) == 0:
        return UpGuess("+z", "no faces: lieshape's convention")
    T = V[F]
    n = np.cross(T[:, 1] - T[:, 0], T[:, 2] - T[:, 0])  # twice the area-weighted normals
    area = np.linalg.norm(n, axis=1)
    total = float(area.sum()) or 1.0
    lo, hi = V.min(axis=0), V.max(axis=0)
    extent = hi - lo
    if not extent.max() > 0:
        return UpGuess("+z", "a single point: lieshape's convention")
    facing = n.sum(axis=0) / total
    if np.linalg.norm(facing) > NORMAL_SHARE:
        axis = int(np.argmax(np.abs(facing)))
        up = ("+" if facing[axis] > 0 else "-") + "xyz"[axis]
        return UpGuess(up, "the faces mostly face that way (an open height field)")
    e = extent / extent.max()
    equal = [abs(e[i] - e[j]) <= SYMMETRY_TOL for i, j in ((1, 2), (0, 2), (0, 1))]  # pairs without axis k
    if all(equal):
        axis, why = 2, "the bounding box is about a cube: lieshape's convention"
    elif any(equal):
        axis = int(np.argmax(equal))
        why = "two bounding-box extents agree: standing on the third"
    else:
        axis, why = 1, "no two bounding-box extents agree: the convention of most OBJ data"
    centroid = (T.mean(axis=1) * area[:, None]).sum(axis=0) / total
    offset = (centroid[axis] - 0.5 * (lo[axis] + hi[axis])) / extent[axis] if extent[axis] > 0 else 0.0
    sign = "-" if offset < -SIGN_OFFSET else "+"
    if abs(offset) > SIGN_OFFSET:
        why += f", more surface on the {sign} side"
    return UpGuess(sign + "xyz"[axis], why)
