"""The handle set of an interactive session, with undo, its motions and its ``--handles`` JSON (no viewer needed).

A :class:`HandleSession` holds, for one rest mesh, a list of :class:`HandleSpec`: element sets that never share a
vertex (what :class:`~lieshape.deform.deformer.Deformer` requires), each fixed or moving. A moving handle's motion
is a rotation by any angle (degrees, kept whole: 540 twists one and a half turns) about an axis through its pivot
(the handle's centroid unless one is placed: :meth:`HandleSession.set_pivot`), then a translation: the ``rotate`` /
``translate`` motion of the handles JSON. Every change pushes the previous state, named, on an undo stack (undone
states go on a redo stack, which the next change empties); bad changes raise
:class:`~lieshape.errors.LieshapeError` and leave the state as it was. Handles grow and shrink by geodesic
distance (:mod:`.geodesic`) and mirror across the mesh's symmetry plane (:mod:`.regions`).

:meth:`HandleSession.to_json` writes the schema of ``lieshape deform --handles`` (pivot written out), so that
``parse_handles(session.to_json(), ...)`` gives the very motions the session deforms with.

:class:`DeformEngine` turns a snapshot of a session into vertices, keeping a few deformers (one per handle set
and weights) so that undo and repeated drags do not recompute weights.
"""

from __future__ import annotations

import copy
import threading
from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np

from ..deform.handles import Motion, check_disjoint, parse_handles
from ..errors import LieshapeError
from ..groups.quaternions import quaternion_matrix as groups_quaternion_matrix
from ..groups.se3 import rotation_to_quaternion, so3_exp, so3_log
from ..meshes.dual_graph import dual_graph
from ..meshes.unwrap import nearest_branch
from ..registry import DEFAULT_HANDLE_WEIGHTS, HANDLE_WEIGHTS
from .geodesic import ElementGeodesics, connected_to
from .picking import grow_rings, surface_of, touching
from .regions import AXES, mirror_elements, symmetry_plane

WEIGHTS = (DEFAULT_HANDLE_WEIGHTS, *(w for w in HANDLE_WEIGHTS if w != DEFAULT_HANDLE_WEIGHTS))  # default first


def _vec3(value, name: str) -> np.ndarray:
    try:
        v = np.asarray(value, dtype=float).reshape(3)
    except (TypeError, ValueError):
        raise LieshapeError(f"{name}: expected 3 numbers") from None
    if not np.isfinite(v).all():
        raise LieshapeError(f"{name}: expected 3 finite numbers, got {list(v)}")
    return v


@dataclass
class HandleSpec:
    """One handle: its elements (sorted, unique), fixed or moving, and a moving handle's motion.

    The motion maps x to R (x - center) + center + translate, R the rotation by ``angle_deg`` about ``axis``."""

    elements: np.ndarray
    center: np.ndarray
    fixed: bool = True
    axis: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    angle_deg: float = 0.0
    translate: np.ndarray = field(default_factory=lambda: np.zeros(3))
    pivot_set: bool = False  # the pivot (``center``) was placed, not the centroid: kept when the elements change

    @property
    def rotation(self) -> np.ndarray:
        """World rotation vector (radians), computed as ``parse_handles`` does from axis and angle."""
        return np.radians(self.angle_deg) * self.axis / np.linalg.norm(self.axis)

    def motion(self) -> Motion:
        """The handle's motion, built as ``parse_handles`` builds it from :meth:`to_json` (no rotation part when
        the angle is 0), so that a replay of the JSON deforms exactly alike."""
        if self.fixed:
            return Motion(fixed=True)
        if self.angle_deg == 0.0 and not self.pivot_set:
            return Motion(translation=self.translate.copy())
        return Motion(rotation=self.rotation, center=self.center.copy(), translation=self.translate.copy())

    def matrix(self) -> np.ndarray:
        """The 4x4 map of the handle (identity when fixed)."""
        return np.eye(4) if self.fixed else self.motion().matrix(1.0)

    def rest_point(self, point) -> np.ndarray:
        """The point the handle's map takes to ``point`` (a pivot there puts the gizmo at ``point``)."""
        T = self.matrix()
        return np.linalg.solve(T[:3, :3], np.asarray(point, dtype=float).reshape(3) - T[:3, 3])

    def gizmo_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """(wxyz, position) of a transform gizmo at rest at ``center`` with the world axes: the handle's map."""
        if self.fixed:
            return np.array([1.0, 0.0, 0.0, 0.0]), self.center.copy()
        xyzw = rotation_to_quaternion(so3_exp(self.rotation))
        return np.array([xyzw[3], xyzw[0], xyzw[1], xyzw[2]]), self.center + self.translate

    def to_json(self) -> dict:
        out: dict = {"faces": [int(i) for i in self.elements]}
        if self.fixed:
            out["fixed"] = True
            return out
        if self.angle_deg != 0.0 or self.pivot_set:  # a placed pivot is saved even before the handle turns
            out["rotate"] = {
                "axis": [float(x) for x in self.axis],
                "angle_deg": float(self.angle_deg),
                "center": [float(x) for x in self.center],
            }
        out["translate"] = [float(x) for x in self.translate]
        return out

    def describe(self) -> str:
        n = len(self.elements)
        text = f"{'fixed' if self.fixed else 'moving'}, {n} element{'s' if n != 1 else ''}"
        if not self.fixed and self.angle_deg != 0.0:
            text += f", {self.angle_deg:g}°"
        return text


def quaternion_matrix(wxyz) -> np.ndarray:
    """Rotation matrix of a (w, x, y, z) quaternion (normalised first; viser's order)."""
    q = np.asarray(wxyz, dtype=float).reshape(4)
    n = np.linalg.norm(q)
    if not np.isfinite(n) or n == 0:
        raise LieshapeError(f"not a rotation quaternion: {list(q)}")
    return groups_quaternion_matrix(q[[1, 2, 3, 0]] / n)


class HandleSession:
    """Handles on one rest mesh (V, F) with undo. Thread-safe: every method holds ``lock`` (an RLock)."""

    def __init__(self, V, F, max_undo: int = 200, axis=(0.0, 0.0, 1.0)):
        self.V = np.asarray(V, dtype=float)
        self.F = np.asarray(F, dtype=np.int64)
        self.default_axis = np.asarray(axis, dtype=float)  # a new handle's rotation axis: the app's up axis
        self.handles: list[HandleSpec] = []
        self.selected: int | None = None
        self.max_undo = max_undo
        self._undo: list[tuple[list[HandleSpec], int | None, str]] = []  # (state before, its selection, change)
        self._redo: list[tuple[list[HandleSpec], int | None, str]] = []  # (state after, its selection, change)
        self._adjacency = None
        self._geodesics: ElementGeodesics | None = None
        self._planes: dict[str, tuple[np.ndarray, float]] = {}
        self.lock = threading.RLock()
        self._slow_lock = threading.Lock()  # the geodesics and symmetry planes (seconds): not the session's lock
        self.tris, self.owner = surface_of(self.F)

    # ------------------------------------------------------------------------------------------ queries

    @property
    def dim(self) -> int:
        return 12 if self.F.shape[1] == 4 else 9

    @property
    def adjacency(self):
        if self._adjacency is None:
            self._adjacency = dual_graph(self.F)
        return self._adjacency

    @property
    def geodesics(self) -> ElementGeodesics:
        """Geodesic distances over the elements (set up on first use)."""
        with self._slow_lock:
            if self._geodesics is None:
                self._geodesics = ElementGeodesics(self.V, self.F)
            return self._geodesics

    def symmetry_plane_ready(self, axis: str) -> bool:
        return axis in self._planes

    def symmetry_plane(self, axis: str) -> tuple[np.ndarray, float]:
        """The mesh's symmetry plane (n, d) near the plane through its centroid normal to ``axis`` (cached)."""
        with self._slow_lock:
            if axis not in self._planes:
                self._planes[axis] = symmetry_plane(self.V, self.F, axis)
            return self._planes[axis]

    def centroid(self, elements) -> np.ndarray:
        """Default pivot: mean of the handle's vertices (as ``Deformer.centroid`` and ``lieshape deform``)."""
        return self.V[np.unique(self.F[np.asarray(elements, dtype=np.int64)])].mean(axis=0)

    def handle_of(self, element: int) -> int | None:
        with self.lock:
            for k, h in enumerate(self.handles):
                i = np.searchsorted(h.elements, element)
                if i < len(h.elements) and h.elements[i] == element:
                    return k
            return None

    def vertex_owner(self, skip: int | None = None) -> np.ndarray:
        """(n,) index of the handle owning each vertex, -1 for free vertices (handle ``skip`` left out)."""
        with self.lock:
            owner = np.full(len(self.V), -1)
            for k, h in enumerate(self.handles):
                if k != skip:
                    owner[np.unique(self.F[h.elements])] = k
            return owner

    def blocked(self, skip: int | None = None) -> np.ndarray:
        """Elements that touch a vertex of another handle than ``skip``: they cannot join handle ``skip``."""
        return touching(self.F, self.vertex_owner(skip) >= 0)

    def element_sets(self) -> list[np.ndarray]:
        with self.lock:
            return [h.elements.copy() for h in self.handles]

    def motions(self) -> list[Motion]:
        with self.lock:
            return [h.motion() for h in self.handles]

    def snapshot(self) -> list[HandleSpec]:
        with self.lock:
            return copy.deepcopy(self.handles)

    def structure_key(self) -> tuple:
        """Changes when elements, kinds or the selection change (not when motions do)."""
        with self.lock:
            return tuple((h.elements.tobytes(), h.fixed) for h in self.handles), self.selected

    def can_undo(self) -> bool:
        return bool(self._undo)

    def can_redo(self) -> bool:
        return bool(self._redo)

    def history(self) -> tuple[list[str], list[str]]:
        """The names of the changes done (oldest first) and of those undone (the next redo first)."""
        with self.lock:
            return [u[2] for u in self._undo], [r[2] for r in reversed(self._redo)]

    # ------------------------------------------------------------------------------------------ changes

    def _push(self, what: str = "change") -> None:
        self._undo.append((copy.deepcopy(self.handles), self.selected, what))
        del self._undo[: max(len(self._undo) - self.max_undo, 0)]
        self._redo.clear()

    def checkpoint(self, what: str = "drag") -> None:
        """Save the current state for undo (e.g. at the start of a gizmo drag, whose updates then use
        ``set_pose(..., undoable=False)``)."""
        with self.lock:
            self._push(what)

    def undo(self) -> bool:
        """Go back to the state before the last change (it can be redone); False when there is none."""
        with self.lock:
            if not self._undo:
                return False
            handles, selected, what = self._undo.pop()
            self._redo.append((self.handles, self.selected, what))
            self.handles, self.selected = handles, selected
            return True

    def redo(self) -> bool:
        """Make the last undone change again; False when there is none."""
        with self.lock:
            if not self._redo:
                return False
            handles, selected, what = self._redo.pop()
            self._undo.append((self.handles, self.selected, what))
            self.handles, self.selected = handles, selected
            return True

    def go_to(self, step: int) -> None:
        """Undo or redo until ``step`` changes are done (0: the oldest state kept)."""
        with self.lock:
            if not 0 <= step <= len(self._undo) + len(self._redo):
                raise LieshapeError(f"no step {step} in the history")
            while len(self._undo) > step:
                self.undo()
            while len(self._undo) < step:
                self.redo()

    def selected_index(self) -> int:
        """The selected handle's index (LieshapeError when none is selected)."""
        return self._index(None)

    def _index(self, index: int | None) -> int:
        k = self.selected if index is None else index
        if k is None or not 0 <= k < len(self.handles):
            raise LieshapeError("no handle selected: click the mesh to add one" if k is None else f"no handle {k}")
        return k

    def _elements(self, elements) -> np.ndarray:
        try:
            el = np.unique(np.asarray(elements, dtype=np.int64).ravel())
        except (TypeError, ValueError):
            raise LieshapeError("handle elements must be integer indices") from None
        if el.size == 0:
            raise LieshapeError("a handle needs at least one element")
        if el[0] < 0 or el[-1] >= len(self.F):
            raise LieshapeError(f"element index out of range [0, {len(self.F)})")
        return el

    def _check_free(self, el: np.ndarray, skip: int | None) -> None:
        owner = self.vertex_owner(skip)[np.unique(self.F[el])]
        if (owner >= 0).any():
            other = int(owner[owner >= 0][0])
            raise LieshapeError(
                f"handles must not share vertices: this touches handle {other + 1} "
                "(pick at least one ring away, or add it to that handle)"
            )

    def add_handle(self, elements, fixed: bool = True) -> int:
        """A new handle (selected); its elements must not touch another handle's vertices."""
        with self.lock:
            el = self._elements(elements)
            self._check_free(el, None)
            self._push(f"add handle {len(self.handles) + 1}")
            self.handles.append(HandleSpec(el, self.centroid(el), fixed=bool(fixed), axis=self.default_axis.copy()))
            self.selected = len(self.handles) - 1
            return self.selected

    def add_elements(self, elements, index: int | None = None) -> int:
        """Add elements to a handle (default: the selected one); returns how many were new."""
        with self.lock:
            k = self._index(index)
            el = self._elements(elements)
            self._check_free(el, k)
            new = np.union1d(self.handles[k].elements, el)
            added = len(new) - len(self.handles[k].elements)
            if added:
                self._push(f"add {added} to handle {k + 1}")
                self._set_elements(k, new)
            return added

    def remove_elements(self, elements, index: int | None = None) -> int:
        """Drop elements from a handle; a handle left empty is removed. Returns how many were dropped."""
        with self.lock:
            k = self._index(index)
            el = self._elements(elements)
            keep = np.setdiff1d(self.handles[k].elements, el)
            dropped = len(self.handles[k].elements) - len(keep)
            if dropped:
                self._push(f"remove {dropped} from handle {k + 1}")
                if keep.size:
                    self._set_elements(k, keep)
                else:
                    self._remove(k)
            return dropped

    def _set_elements(self, k: int, el: np.ndarray) -> None:
        h = self.handles[k]
        h.elements = el
        if not h.pivot_set:
            h.center = self.centroid(el)

    def free(self, elements, index: int | None = None) -> np.ndarray:
        """The sorted elements that may join handle ``index`` (None: a new handle): those touching no other
        handle's vertices."""
        with self.lock:
            el = self._elements(elements)
            return el[~self.blocked(index)[el]]

    def grow(self, rings: int = 1, index: int | None = None) -> int:
        """Grow a handle by rings of dual-graph neighbours (never onto another handle's vertices, nor through
        them); returns how many elements were added."""
        with self.lock:
            k = self._index(index)
            grown = grow_rings(self.adjacency, self.handles[k].elements, rings, blocked=self.blocked(k))
            added = len(grown) - len(self.handles[k].elements)
            if added:
                self._push(f"grow handle {k + 1} by {rings} ring{'s' * (rings != 1)}")
                self._set_elements(k, grown)
            return added

    @staticmethod
    def _distance(distance) -> float:
        try:
            r = float(distance)
        except (TypeError, ValueError):
            raise LieshapeError("distance: expected a number") from None
        if not np.isfinite(r) or r < 0:
            raise LieshapeError(f"distance: expected a finite number >= 0, got {distance}")
        return r

    def grow_by(self, distance: float, index: int | None = None) -> int:
        """Grow a handle by every element within geodesic ``distance`` of it (a round band), never onto another
        handle's vertices nor through them; returns how many elements were added."""
        geodesics = self.geodesics  # (first: not under the session's lock)
        with self.lock:
            k = self._index(index)
            r = self._distance(distance)
            h = self.handles[k]
            near = geodesics.within_set(h.elements, r)
            near = near[~self.blocked(k)[near]]
            grown = connected_to(self.adjacency, near, h.elements)
            added = len(grown) - len(h.elements)
            if added:
                self._push(f"grow handle {k + 1} by {r:.3g}")
                self._set_elements(k, grown)
            return added

    def shrink_by(self, distance: float, index: int | None = None) -> int:
        """Drop a handle's elements within geodesic ``distance`` of its border; a handle left empty is removed.
        Returns how many were dropped."""
        geodesics = self.geodesics
        with self.lock:
            k = self._index(index)
            r = self._distance(distance)
            h = self.handles[k]
            keep = geodesics.shrink(h.elements, r)
            dropped = len(h.elements) - len(keep)
            if dropped:
                self._push(f"shrink handle {k + 1} by {r:.3g}")
                if keep.size:
                    self._set_elements(k, keep)
                else:
                    self._remove(k)
            return dropped

    def mirror(self, axis: str, index: int | None = None) -> int:
        """Mirror a handle across the mesh's symmetry plane along ``axis``: the mirrored elements join it when they
        touch it (a selection across the plane made symmetric), else they make a new handle of its kind (fixed or
        moving, at rest), selected. Elements touching other handles are left out. Returns the handle's index."""
        if axis not in AXES:
            raise LieshapeError(f"symmetry axis: expected one of {', '.join(AXES)}, got {axis!r}")
        n, d = self.symmetry_plane(axis)
        with self.lock:
            k = self._index(index)
            h = self.handles[k]
            mirrored = mirror_elements(self.V, self.F, h.elements, n, d)
            touches = bool(np.isin(self.F[mirrored], self.F[h.elements]).any())
            target = k if touches else None
            free = mirrored[~self.blocked(target)[mirrored]]
            if touches:
                free = np.setdiff1d(free, h.elements)
                if free.size:
                    self._push(f"mirror handle {k + 1} across {axis}")
                    self._set_elements(k, np.union1d(h.elements, free))
                self.selected = k
                return k
            if free.size == 0:
                raise LieshapeError("the mirrored handle would touch another handle everywhere")
            self._push(f"mirror handle {k + 1} across {axis}")
            self.handles.append(HandleSpec(free, self.centroid(free), fixed=h.fixed, axis=self.default_axis.copy()))
            self.selected = len(self.handles) - 1
            return self.selected

    def set_pivot(self, point, index: int | None = None) -> None:
        """Place a handle's pivot (its rotation centre, where its gizmo sits) at ``point``, keeping its current
        pose: the translation absorbs the move (x -> R (x - c') + c' + t' is x -> R (x - c) + c + t)."""
        with self.lock:
            k = self._index(index)
            p = _vec3(point, "pivot")
            h = self.handles[k]
            self._push(f"pivot of handle {k + 1}")
            R = np.eye(3) if h.fixed else so3_exp(h.rotation)
            h.translate = h.translate + (R - np.eye(3)) @ (p - h.center)
            h.center, h.pivot_set = p, True

    def set_fixed(self, fixed: bool, index: int | None = None) -> None:
        with self.lock:
            k = self._index(index)
            if self.handles[k].fixed != bool(fixed):
                self._push(f"{'fixed' if fixed else 'moving'} handle {k + 1}")
                self.handles[k].fixed = bool(fixed)

    def select(self, index: int | None) -> None:
        with self.lock:
            if index is not None:
                self._index(index)
            self.selected = index

    def set_motion(self, axis=None, angle_deg=None, translate=None, index: int | None = None) -> None:
        """Set a handle's rotation (any angle, degrees, about ``axis`` through its pivot) and translation; a fixed
        handle becomes moving. Arguments left None keep their value."""
        with self.lock:
            k = self._index(index)
            h = self.handles[k]
            ax = h.axis if axis is None else _vec3(axis, "rotation axis")
            if np.linalg.norm(ax) == 0:
                raise LieshapeError("rotation axis: must not be zero")
            try:
                ang = h.angle_deg if angle_deg is None else float(angle_deg)
            except (TypeError, ValueError):
                raise LieshapeError("rotation angle: expected a number") from None
            if not np.isfinite(ang):
                raise LieshapeError("rotation angle: expected a finite number")
            tr = h.translate if translate is None else _vec3(translate, "translation")
            self._push(f"motion of handle {k + 1}")
            h.fixed = False
            h.axis, h.angle_deg, h.translate = np.array(ax, dtype=float), ang, np.array(tr, dtype=float)

    def set_pose(self, wxyz, position, index: int | None = None, undoable: bool = True) -> None:
        """Set a handle's motion from a gizmo pose (rotation ``wxyz`` about the pivot, pivot moved to
        ``position``). The angle is taken on the branch nearest the handle's current rotation, so a gizmo turned
        on and on keeps counting turns, and a 540 degree motion stays 540 while its gizmo is moved."""
        with self.lock:
            k = self._index(index)
            h = self.handles[k]
            R = quaternion_matrix(wxyz)
            p = _vec3(position, "gizmo position")
            current = np.zeros(3) if h.fixed else h.rotation
            w = nearest_branch(so3_log(R)[None], current[None])[0]
            angle = float(np.linalg.norm(w))
            if undoable:
                self._push(f"pose of handle {k + 1}")
            h.fixed = False
            if angle > 1e-12:
                h.axis, h.angle_deg = w / angle, float(np.degrees(angle))
            else:
                h.angle_deg = 0.0
            h.translate = p - h.center

    def remove(self, index: int | None = None) -> None:
        with self.lock:
            k = self._index(index)
            self._push(f"remove handle {k + 1}")
            self._remove(k)

    def _remove(self, k: int) -> None:
        del self.handles[k]
        if self.selected is not None:
            if self.selected == k:
                self.selected = (len(self.handles) - 1) if self.handles else None
            elif self.selected > k:
                self.selected -= 1

    def reset_motions(self) -> None:
        """Every moving handle back to the rest pose (it stays moving)."""
        with self.lock:
            self._push("reset pose")
            for h in self.handles:
                h.angle_deg, h.translate = 0.0, np.zeros(3)

    def clear(self) -> None:
        with self.lock:
            if self.handles:
                self._push("clear handles")
                self.handles, self.selected = [], None

    # ------------------------------------------------------------------------------------------ JSON

    def to_json(self) -> dict:
        """The handle set as ``lieshape deform --handles`` JSON (raises when there is no handle)."""
        with self.lock:
            if not self.handles:
                raise LieshapeError("no handles to save: click the mesh to add some")
            return {"handles": [h.to_json() for h in self.handles]}

    def load_json(self, data, source: str = "handles") -> None:
        """Replace the handle set by a parsed handles JSON object, validated as ``lieshape deform`` does: fixed and
        rotate/translate handles, and 4x4 ``matrix`` handles when they are rigid. Undoable."""
        with self.lock:
            parsed = parse_handles(data, len(self.F), self.dim, self.centroid, source=source)
            check_disjoint(self.F, [h.elements for h in parsed], source)
            specs = []
            for i, (h, raw) in enumerate(zip(parsed, data["handles"], strict=True)):
                el = np.unique(h.elements)
                m = h.motion
                spec = HandleSpec(el, self.centroid(el), fixed=m.fixed)
                if m.tangent is not None:
                    raise LieshapeError(f"{source}: handles[{i}]: 'tangent' handles cannot be edited here")
                if m.affine is not None:
                    spec = self._rigid_spec(spec, m.affine, f"{source}: handles[{i}].matrix")
                elif not m.fixed:
                    if m.rotation is not None:
                        r = raw["rotate"]
                        spec.axis = np.asarray(r["axis"], dtype=float)
                        spec.angle_deg = float(r["angle_deg"])
                        spec.center = np.asarray(m.center, dtype=float)
                        spec.pivot_set = "center" in r and not np.allclose(spec.center, self.centroid(el))
                    spec.translate = np.asarray(m.translation, dtype=float)
                specs.append(spec)
            self._push(f"load {source}")
            self.handles = specs
            self.selected = len(specs) - 1 if specs else None

    @staticmethod
    def _rigid_spec(spec: HandleSpec, M: np.ndarray, where: str) -> HandleSpec:
        R = M[:3, :3]
        if not np.allclose(R.T @ R, np.eye(3), atol=1e-9):
            raise LieshapeError(f"{where}: only rigid maps (rotation + translation) can be edited here")
        w = so3_log(R)
        angle = float(np.linalg.norm(w))
        spec.fixed = False
        if angle > 1e-12:
            spec.axis, spec.angle_deg = w / angle, float(np.degrees(angle))
        c = spec.center
        spec.translate = R @ c + M[:3, 3] - c  # x -> R (x - c) + c + t  ==  R x + M[:3, 3]
        return spec


class DeformEngine:
    """Vertices for handle snapshots of one rest mesh; keeps the last few deformers (per handle set, weights)."""

    def __init__(self, V, F, weights: str = DEFAULT_HANDLE_WEIGHTS, cache_size: int = 6):
        HANDLE_WEIGHTS.check(weights)
        self.V = np.asarray(V, dtype=float)
        self.F = np.asarray(F, dtype=np.int64)
        self.weights = weights
        self.cache_size = cache_size
        self._cache: OrderedDict = OrderedDict()

    @staticmethod
    def key(handles: list[HandleSpec], weights: str) -> tuple:
        return weights, tuple(h.elements.tobytes() for h in handles)

    def needs_setup(self, handles: list[HandleSpec]) -> bool:
        """True when ``vertices(handles)`` will compute weights (a handle set not seen recently)."""
        return any(not h.fixed for h in handles) and self.key(handles, self.weights) not in self._cache

    def deformer(self, handles: list[HandleSpec]):
        from ..deform.deformer import Deformer

        key = self.key(handles, self.weights)
        d = self._cache.get(key)
        if d is None:
            d = Deformer(self.V, self.F, [h.elements for h in handles], self.weights)
            self._cache[key] = d
            while len(self._cache) > self.cache_size:
                self._cache.popitem(last=False)
        else:
            self._cache.move_to_end(key)
        return d

    def vertices(self, handles: list[HandleSpec]) -> np.ndarray:
        """The deformed vertices: the rest mesh while no handle moves, else ``Deformer(...).update(motions)``."""
        if not any(not h.fixed for h in handles):
            return self.V.copy()
        return self.deformer(handles).update([h.motion() for h in handles], 1.0)
