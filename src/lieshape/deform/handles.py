"""Handles for interactive deformation (thesis sec. 3.4) and the ``--handles`` JSON schema.

A handle is a set of elements (faces or tets) moved together. Its motion is one of
- ``{"fixed": true}``: stays in place;
- ``{"rotate": {"axis": [x, y, z], "angle_deg": a, "center": [x, y, z]}, "translate": [x, y, z]}``: rotation by any
  angle (540 degrees twists one and a half turns: the angle is kept, never reduced to the short way round) about
  ``center`` (default: the handle's centroid), then the translation; either part may be omitted;
- ``{"matrix": [[...4x4...]]}``: any orientation-preserving affine map (its rotation is taken the short way);
- ``{"tangent": [...]}``: the deformation vector d_k in the Lie algebra directly (footnote 2 of sec. 3.4), 12
  numbers for tets, 9 for triangles, in the layout of ``groups.product``.

File: ``{"handles": [{"faces": [...], <motion>}, ...]}``. A bad field gives a one-line error naming it. Fields are
typed strictly (``lieshape.io.json_files``): indices are integers (12.7 is refused, not truncated), ``fixed`` is
``true`` / ``false``, and numbers lie in documented ranges: coordinates (``translate``, ``center``) within
:data:`COORD_LIMIT`, ``angle_deg`` within :data:`ANGLE_LIMIT_DEG`, ``tangent`` entries within
:data:`TANGENT_LIMIT` (its scale part is a logarithm: exp(50) ~ 5e21 already), so that every motion is
representable in float64.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..elements.affine_maps import check_affine
from ..errors import DegenerateElementError, LieshapeError
from ..groups.se3 import so3_exp
from ..io.json_files import boolean, index_list, read_json, real, reals

COORD_LIMIT = 1e12  #: largest |coordinate| of a translation or a rotation centre
ANGLE_LIMIT_DEG = 1e6  #: largest |angle| of a rotation in degrees (about 2800 turns)
TANGENT_LIMIT = 50.0  #: largest |entry| of a Lie-algebra tangent d_k


@dataclass
class Motion:
    """A handle's motion: ``matrix(t)`` for the fraction t of it, and its world rotation vector when it is given
    as an axis and an angle (kept whole, any size)."""

    rotation: np.ndarray | None = None  # world rotation vector (angle * axis), radians
    center: np.ndarray | None = None
    translation: np.ndarray = field(default_factory=lambda: np.zeros(3))
    affine: np.ndarray | None = None  # a 4x4 map given as such
    tangent: np.ndarray | None = None  # d_k given directly
    fixed: bool = False

    def matrix(self, t: float = 1.0) -> np.ndarray:
        """The 4x4 map of the fraction t of the motion (the rotation angle scales with t)."""
        T = np.eye(4)
        if self.affine is not None:
            from ..affine.lie import lie_from_identity

            return lie_from_identity(self.affine[None], [t])[0, 0]
        if self.rotation is not None:
            R = so3_exp(t * self.rotation)
            c = np.zeros(3) if self.center is None else self.center
            T[:3, :3] = R
            T[:3, 3] = c - R @ c
        T[:3, 3] += t * self.translation
        return T


@dataclass
class Handle:
    elements: np.ndarray
    motion: Motion


def handle_targets(V, F, elements, motions, t: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Where the handles' vertices go: (vertices (h,), positions (h, 3)) for element sets ``elements`` moved by
    ``motions`` (the fraction t of each), handle by handle; fixed handles stay. For position-based methods (ARAP)
    and for measuring the handle error; ``tangent`` motions have no positions.

    >>> V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    >>> idx, pos = handle_targets(V, np.array([[0, 1, 2]]), [[0]], [Motion(translation=np.array([0, 0, 2.0]))])
    >>> idx.tolist(), pos[:, 2].tolist()
    ([0, 1, 2], [2.0, 2.0, 2.0])
    """
    V = np.asarray(V, dtype=float)
    F = np.asarray(F)
    verts, pos = [], []
    for el, m in zip(elements, motions, strict=True):
        idx = np.unique(F[np.asarray(el)])
        T = np.eye(4) if m.fixed else m.matrix(t)
        verts.append(idx)
        pos.append(V[idx] @ T[:3, :3].T + T[:3, 3])
    return np.concatenate(verts), np.concatenate(pos)


def parse_handles(data, n_elements: int, dim: int, centroid=None, source: str = "handles") -> list[Handle]:
    """Handles from the parsed JSON object; ``centroid(elements)`` gives the default rotation centre."""
    if not isinstance(data, dict) or not isinstance(data.get("handles"), list) or not data["handles"]:
        raise LieshapeError(f'{source}: expected {{"handles": [ ... ]}} with at least one handle')
    out = []
    for i, h in enumerate(data["handles"]):
        where = f"{source}: handles[{i}]"
        if not isinstance(h, dict):
            raise LieshapeError(f"{where}: expected an object")
        unknown = set(h) - {"faces", "elements", "fixed", "rotate", "translate", "matrix", "tangent", "name"}
        if unknown:
            raise LieshapeError(f"{where}: unknown field {sorted(unknown)[0]!r}")
        key = "faces" if "faces" in h else "elements"
        el = index_list(h.get(key), f"{where}.{key}", 2**53)
        if el.max() >= n_elements:
            raise LieshapeError(
                f"{where}.{key}: face indices are out of range for this mesh ({n_elements} faces; index "
                f"{int(el.max())}): were the handles made for another mesh?"
            )
        if "name" in h and not isinstance(h["name"], str):
            raise LieshapeError(f"{where}.name: expected a string, got {h['name']!r:.40}")
        fixed = boolean(h["fixed"], f"{where}.fixed") if "fixed" in h else False
        kinds = [k for k in ("matrix", "tangent") if k in h] + (["fixed"] if fixed else [])
        moving = "rotate" in h or "translate" in h
        if len(kinds) + moving > 1:
            raise LieshapeError(f"{where}: give one of fixed, rotate/translate, matrix, tangent")
        m = Motion()
        if fixed:
            m.fixed = True
        elif "matrix" in h:
            M = h["matrix"]
            if not isinstance(M, list) or len(M) != 4:
                raise LieshapeError(f"{where}.matrix: expected a 4x4 matrix")
            M = np.array([reals(row, f"{where}.matrix[{j}]", 4, np.inf) for j, row in enumerate(M)])
            if not np.allclose(M[3], [0, 0, 0, 1]):
                raise LieshapeError(f"{where}.matrix: expected a 4x4 affine matrix with last row [0 0 0 1]")
            try:
                check_affine(M)  # det > 0 relative to the rows' norms: no overflow / underflow at any scale
            except DegenerateElementError:
                raise LieshapeError(f"{where}.matrix: not orientation-preserving (det <= 0)") from None
            m.affine = M
        elif "tangent" in h:
            m.tangent = reals(h["tangent"], f"{where}.tangent", dim, TANGENT_LIMIT)
        elif moving:
            if "rotate" in h:
                r = h["rotate"]
                if not isinstance(r, dict) or "axis" not in r or "angle_deg" not in r:
                    raise LieshapeError(f"{where}.rotate: expected {{'axis': [x, y, z], 'angle_deg': a}}")
                extra = set(r) - {"axis", "angle_deg", "center"}
                if extra:
                    raise LieshapeError(f"{where}.rotate: unknown field {sorted(extra)[0]!r}")
                axis = reals(r["axis"], f"{where}.rotate.axis", 3, np.inf)
                if np.abs(axis).max() == 0:
                    raise LieshapeError(f"{where}.rotate.axis: must not be zero")
                axis = axis / np.abs(axis).max()  # first scaled: |[1e308, 1e308, 0]| would overflow
                angle = real(r["angle_deg"], f"{where}.rotate.angle_deg", ANGLE_LIMIT_DEG)
                m.rotation = np.radians(angle) * axis / np.linalg.norm(axis)
                m.center = (
                    reals(r["center"], f"{where}.rotate.center", 3, COORD_LIMIT)
                    if "center" in r
                    else (None if centroid is None else centroid(el))
                )
            if "translate" in h:
                m.translation = reals(h["translate"], f"{where}.translate", 3, COORD_LIMIT)
        else:
            raise LieshapeError(f"{where}: no motion (give fixed, rotate/translate, matrix or tangent)")
        out.append(Handle(el, m))
    return out


def check_disjoint(F: np.ndarray, elements: list[np.ndarray], source: str = "handles") -> None:
    """Refuse handles that share a vertex (each handle vertex is a hard constraint of one handle), in one line
    naming both; handles made for another mesh whose indices happen to fit usually fail here, hence the hint."""
    owner = np.full(int(F.max()) + 1 if F.size else 0, -1)
    for k, el in enumerate(elements):
        verts = np.unique(F[np.asarray(el, dtype=np.int64)])
        taken = owner[verts]
        if (taken >= 0).any():
            raise LieshapeError(
                f"{source}: handles[{k}] shares vertices with handles[{int(taken[taken >= 0][0])}] (handles must not "
                f"touch; were they made for another mesh? this one has {len(F)} faces)"
            )
        owner[verts] = k


def read_handles(path, n_elements: int, dim: int, centroid=None) -> list[Handle]:
    """Read and validate a handles JSON file (see the module docstring)."""
    p = Path(path)
    data = read_json(p, "handles file")
    return parse_handles(data, n_elements, dim, centroid, source=str(p))


def read_mesh_handles(path, V: np.ndarray, F: np.ndarray) -> list[Handle]:
    """:func:`read_handles` for the mesh (V, F): tangents of its element kind (12 numbers for tets, 9 for
    triangles), rotations about the centroid of each handle's vertices unless a ``center`` is given."""
    return read_handles(path, len(F), 12 if F.shape[1] == 4 else 9, lambda el: V[np.unique(F[el])].mean(axis=0))
