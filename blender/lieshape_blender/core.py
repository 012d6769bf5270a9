"""The extension's work, apart from Blender's UI: shape keys and meshes <-> numpy arrays, and the bodies of the
three operators (in-between, transfer, handles) as plain functions of Blender objects.

Nothing here imports ``bpy``: the objects come in as arguments and are read and written through their RNA
(``foreach_get`` / ``foreach_set``), so the functions are called the same way by the operators and by the headless
tests (``blender/tests``). Coordinates are the object's local ones (what shape keys store); faces are Blender's
loop triangles, so quads and n-gons are split the way Blender draws them.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lieshape.errors import LieshapeError
from lieshape.registry import DEFAULT_HANDLE_WEIGHTS

# -- arrays <-> Blender ------------------------------------------------------------------------------------------


def mesh_vertices(mesh) -> np.ndarray:
    """The vertex positions (n, 3) float64 of a Blender mesh (its base coordinates, not a shape key)."""
    co = np.empty(3 * len(mesh.vertices), dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    return co.reshape(-1, 3).astype(np.float64)


def mesh_triangles(mesh) -> np.ndarray:
    """The triangles (m, 3) int64 of a Blender mesh: its loop triangles (quads and n-gons split as Blender does)."""
    mesh.calc_loop_triangles()
    tris = np.empty(3 * len(mesh.loop_triangles), dtype=np.int32)
    mesh.loop_triangles.foreach_get("vertices", tris)
    if len(tris) == 0:
        raise LieshapeError(f"{mesh.name}: the mesh has no faces")
    return tris.reshape(-1, 3).astype(np.int64)


def key_vertices(key_block) -> np.ndarray:
    """The positions (n, 3) float64 a shape key stores."""
    co = np.empty(3 * len(key_block.data), dtype=np.float32)
    key_block.data.foreach_get("co", co)
    return co.reshape(-1, 3).astype(np.float64)


def rest_vertices(obj) -> np.ndarray:
    """The rest shape of a mesh object: its reference (Basis) shape key, or its vertices when it has no keys."""
    keys = obj.data.shape_keys
    if keys is None:
        return mesh_vertices(obj.data)
    return key_vertices(keys.reference_key)


def shape_key(obj, name: str):
    """The shape key ``name`` of ``obj``; LieshapeError naming the keys it has when there is none."""
    keys = obj.data.shape_keys
    blocks = {} if keys is None else {b.name: b for b in keys.key_blocks}
    if name not in blocks:
        have = ", ".join(blocks) or "none"
        raise LieshapeError(f"{obj.name}: no shape key {name!r} (it has: {have})")
    return blocks[name]


def set_shape_key(obj, name: str, V: np.ndarray, relative_to: str | None = None):
    """Write the vertices V (n, 3) into the shape key ``name`` of ``obj`` (made when missing, with a Basis first
    when the object has no keys at all); its value is left at 0. Returns the key block."""
    V = np.asarray(V, dtype=np.float64)
    if V.shape != (len(obj.data.vertices), 3):
        raise LieshapeError(f"{obj.name}: {V.shape} positions for a mesh of {len(obj.data.vertices)} vertices")
    if not np.isfinite(V).all():
        raise LieshapeError(f"{obj.name}: shape key {name!r} would get non-finite positions")
    if obj.data.shape_keys is None:
        obj.shape_key_add(name="Basis", from_mix=False)
    block = obj.data.shape_keys.key_blocks.get(name)
    if block is None:
        block = obj.shape_key_add(name=name, from_mix=False)
        block.value = 0.0
    if relative_to is not None:
        block.relative_key = shape_key(obj, relative_to)
    block.data.foreach_set("co", V.astype(np.float32).ravel())
    obj.data.update()
    return block


def check_same_topology(a, b) -> None:
    """LieshapeError unless the meshes of objects a and b have the same vertex count and the same triangles."""
    if len(a.data.vertices) != len(b.data.vertices):
        raise LieshapeError(
            f"{b.name}: {len(b.data.vertices)} vertices, {a.name} has {len(a.data.vertices)}: in-betweens need "
            "the same topology"
        )
    if not np.array_equal(mesh_triangles(a.data), mesh_triangles(b.data)):
        raise LieshapeError(f"{b.name}: its faces differ from {a.name}'s: in-betweens need the same topology")


# -- (a) in-betweens ---------------------------------------------------------------------------------------------


def inbetween_times(count: int, start: float = 0.0, end: float = 1.0) -> np.ndarray:
    """``count`` evenly spaced parameters from ``start`` to ``end`` (outside [0, 1]: extrapolation)."""
    if count < 1:
        raise LieshapeError(f"in-betweens: the count must be at least 1, got {count}")
    if not (np.isfinite(start) and np.isfinite(end)):
        raise LieshapeError("in-betweens: the range must be finite")
    return np.linspace(start, end, count) if count > 1 else np.array([start], dtype=float)


def inbetween_frames(V0, V1, F, times, method: str = "lie-winding") -> list[np.ndarray]:
    """The vertices along the Lie path of ``method`` (``registry.MESH_INTERPOLATION``) at each of ``times``."""
    from lieshape.meshes.methods import interpolation

    path = interpolation(V0, V1, F, method=method)
    return [np.asarray(path(float(t)), dtype=np.float64) for t in times]


def key_name(prefix: str, t: float) -> str:
    """The name of the baked key at t: ``prefix`` and t with 3 decimals (``lie 0.250``, ``lie -0.125``)."""
    return f"{prefix} {t:.3f}"


def bake_inbetweens(
    obj,
    key_from: str | None,
    key_to: str | None = None,
    *,
    target=None,
    count: int = 9,
    start: float = 0.0,
    end: float = 1.0,
    method: str = "lie-winding",
    prefix: str = "lie",
    usd_path: str | Path | None = None,
    fps: float = 24.0,
    meters_per_unit: float = 1.0,
) -> list[str] | Path:
    """In-between two shape keys of ``obj`` (``key_from`` -> ``key_to``; None: the rest shape) or ``obj``'s rest
    shape and the object ``target`` of the same topology: ``count`` shapes at t from ``start`` to ``end``.

    Without ``usd_path`` they become shape keys of ``obj`` named ``key_name(prefix, t)`` (relative to the Basis,
    value 0: Blender blends shape keys linearly, so the Lie path is baked); returns their names. With ``usd_path``
    they are written as a USD point cache (``io.usd.write_usd``, Blender's +Z up, frame k at k / fps) instead, and
    the path is returned."""
    F = mesh_triangles(obj.data)
    V0 = rest_vertices(obj) if key_from is None else key_vertices(shape_key(obj, key_from))
    if target is not None:
        check_same_topology(obj, target)
        V1 = rest_vertices(target)
    elif key_to is None:
        raise LieshapeError("in-betweens: give a second shape key or a target object")
    else:
        V1 = key_vertices(shape_key(obj, key_to))
    times = inbetween_times(count, start, end)
    frames = inbetween_frames(V0, V1, F, times, method)
    if usd_path is not None:
        from lieshape.io.usd import write_usd

        return write_usd(
            usd_path, frames, F, np.arange(len(frames)) / float(fps), up="+z", meters_per_unit=meters_per_unit
        )
    names = []
    basis = obj.data.shape_keys.reference_key.name if obj.data.shape_keys else "Basis"
    for t, V in zip(times, frames, strict=True):
        names.append(set_shape_key(obj, key_name(prefix, float(t)), V, relative_to=basis).name)
    return names


# -- (b) transfer ------------------------------------------------------------------------------------------------


def pose_keys(obj, reference: str | None = None) -> list[str]:
    """The names of ``obj``'s shape keys other than its reference one (``reference``, default the Basis)."""
    keys = obj.data.shape_keys
    if keys is None:
        return []
    ref = keys.reference_key.name if reference is None else reference
    return [b.name for b in keys.key_blocks if b.name != ref]


def vertex_group_vertices(obj, name: str) -> tuple[np.ndarray, np.ndarray]:
    """(vertex indices, weights) of the vertex group ``name`` of ``obj``, vertices in increasing order."""
    group = obj.vertex_groups.get(name)
    if group is None:
        raise LieshapeError(f"{obj.name}: no vertex group {name!r}")
    gi = group.index
    idx, w = [], []
    for v in obj.data.vertices:  # Blender keeps group memberships per vertex; no bulk accessor exists
        for g in v.groups:
            if g.group == gi and g.weight > 0.0:
                idx.append(v.index)
                w.append(g.weight)
    return np.asarray(idx, dtype=np.int64), np.asarray(w, dtype=np.float64)


def marker_groups(obj, prefix: str) -> list[str]:
    """The names of ``obj``'s vertex groups that start with ``prefix``, sorted."""
    return sorted(g.name for g in obj.vertex_groups if g.name.startswith(prefix))


def group_marker_pairs(source, target, prefix: str = "marker"):
    """Marker pairs from vertex groups of the same name (starting with ``prefix``) on both objects: each group's
    vertex of greatest weight (the lowest index among equals) is the marker. Returns ``transfer.Markers``."""
    from lieshape.transfer import Markers

    names = marker_groups(source, prefix)
    missing = sorted(set(names) ^ set(marker_groups(target, prefix)))
    if missing:
        raise LieshapeError(f"marker groups must come in pairs of one name on both objects; unpaired: {missing}")
    if not names:
        raise LieshapeError(f"{source.name}: no vertex groups named {prefix}* to pair with {target.name}'s")
    pairs = []
    for name in names:
        ends = []
        for obj in (source, target):
            idx, w = vertex_group_vertices(obj, name)
            if len(idx) == 0:
                raise LieshapeError(f"{obj.name}: vertex group {name!r} is empty")
            ends.append(int(idx[np.argmax(w)]))
        pairs.append(ends)
    return Markers(np.asarray(pairs), kind="vertex")


def transfer_poses(
    source,
    target,
    *,
    poses: list[str] | None = None,
    method: str = "lie",
    markers: str = "registered",
    marker_prefix: str = "marker",
    marker_file: str | Path | None = None,
    pose_transfer: bool = False,
    prefix: str = "",
) -> dict[str, np.ndarray]:
    """Carry the deformations of ``source``'s shape keys (``poses``; default all but its Basis) from its rest
    shape onto ``target``'s rest shape, as shape keys of ``target`` named ``prefix + pose``.

    ``markers``: ``"registered"`` (same topology, face i <-> face i), ``"groups"`` (paired vertex groups, see
    ``group_marker_pairs``) or ``"file"`` (``marker_file``, a ``.cons`` / ``.json`` of ``transfer.read_markers``).
    ``method``: a name of ``registry.TRANSFER``; ``pose_transfer``: move the rest shapes' difference onto each pose
    instead (thesis sec. 4.3; registered meshes only). Returns {key name: the target's vertices (n, 3) float64}
    (the keys hold them rounded to float32)."""
    from lieshape.transfer import make_transfer, marker_correspondence, read_markers

    FP, FQ = mesh_triangles(source.data), mesh_triangles(target.data)
    P0, Q0 = rest_vertices(source), rest_vertices(target)
    names = pose_keys(source) if poses is None else list(poses)
    if not names:
        raise LieshapeError(f"{source.name}: no shape keys to transfer (it needs a Basis and at least one pose)")
    correspondence = None
    if markers == "registered":
        if len(P0) != len(Q0) or not np.array_equal(FP, FQ):
            raise LieshapeError(f"{target.name}: its faces differ from {source.name}'s: pair markers to transfer")
    elif markers in ("groups", "file"):
        if pose_transfer:
            raise LieshapeError("pose transfer needs registered meshes: choose registered markers")
        if markers == "groups":
            pairs = group_marker_pairs(source, target, marker_prefix)
        elif marker_file is None or not str(marker_file):
            raise LieshapeError("markers from a file: choose a .cons or .json file")
        else:
            pairs = read_markers(marker_file)
        correspondence = marker_correspondence(P0, FP, Q0, FQ, pairs, name=str(marker_file or "marker groups"))
    else:
        raise LieshapeError(f"markers must be registered, groups or file, got {markers!r}")
    tr = make_transfer(method, P0, FP, Q0, FQ, correspondence=correspondence, pose=pose_transfer)
    basis = target.data.shape_keys.reference_key.name if target.data.shape_keys else "Basis"
    written = {}
    for name in names:
        Q1 = np.asarray(tr(key_vertices(shape_key(source, name))), dtype=np.float64)
        written[set_shape_key(target, prefix + name, Q1, relative_to=basis).name] = Q1
    return written


# -- (c) handles -------------------------------------------------------------------------------------------------

DEFORM_KEY = "lieshape handles"  # the shape key the handle deformation is written to (value 1)


def handle_groups(obj, prefix: str = "handle") -> list[str]:
    """The names of ``obj``'s vertex groups that are handles (start with ``prefix``), sorted."""
    return marker_groups(obj, prefix)


def group_faces(F: np.ndarray, vertices: np.ndarray, n: int) -> np.ndarray:
    """The triangles (indices into F) whose three vertices all lie in ``vertices``."""
    inside = np.zeros(n, dtype=bool)
    inside[vertices] = True
    return np.flatnonzero(inside[F].all(axis=1))


def local_motion(obj_matrix, rest_matrix, now_matrix):
    """The handle's motion in the object's local coordinates: Obj^-1 Empty_now Empty_rest^-1 Obj (4 x 4), as a
    ``deform.Motion`` of that matrix; the identity (an Empty not moved) is a fixed handle."""
    from lieshape.deform import Motion

    O = np.asarray(obj_matrix, dtype=np.float64)
    A = np.linalg.solve(O, np.asarray(now_matrix, dtype=np.float64)) @ np.linalg.solve(
        np.asarray(rest_matrix, dtype=np.float64), O
    )
    if np.allclose(A, np.eye(4), rtol=0.0, atol=1e-12):
        return Motion(fixed=True)
    return Motion(affine=A)


@dataclass
class HandleRig:
    """A ``Deformer`` built once for an object's rest shape and handle groups, and what its Empties were at bind
    time (world matrices); ``pose`` gives the deformed vertices for the Empties' present matrices."""

    deformer: object
    groups: list[str]
    rest_matrices: list[np.ndarray]
    last: list[np.ndarray] = field(default_factory=list)  # the Empties' matrices at the last pose
    last_pose: np.ndarray | None = None  # the vertices (n, 3) float64 of the last pose

    def motions(self, obj_matrix, matrices) -> list:
        return [local_motion(obj_matrix, r, m) for r, m in zip(self.rest_matrices, matrices, strict=True)]

    def pose(self, obj_matrix, matrices) -> np.ndarray:
        return self.deformer.update(self.motions(obj_matrix, matrices))


def build_rig(obj, groups: list[str], empty_matrices: list, weights: str = DEFAULT_HANDLE_WEIGHTS) -> HandleRig:
    """The ``HandleRig`` of ``obj``: each vertex group of ``groups`` is a handle (the triangles all of whose
    vertices are in it), its Empty's world matrix now is its rest; the Deformer is set up once here."""
    from lieshape.deform import Deformer

    if len(groups) < 1:
        raise LieshapeError(f"{obj.name}: no handle vertex groups (name them handle*)")
    V, F = rest_vertices(obj), mesh_triangles(obj.data)
    handles = []
    for name in groups:
        idx, _ = vertex_group_vertices(obj, name)
        faces = group_faces(F, idx, len(V))
        if len(faces) == 0:
            raise LieshapeError(f"{obj.name}: vertex group {name!r} holds no whole face: a handle needs one")
        handles.append(faces)
    rest = [np.array(m, dtype=np.float64) for m in empty_matrices]
    return HandleRig(Deformer(V, F, handles, weights=weights), list(groups), rest, [m.copy() for m in rest])


def group_centre(obj, name: str) -> np.ndarray:
    """The mean rest position (local coordinates) of the vertices of the vertex group ``name``."""
    idx, _ = vertex_group_vertices(obj, name)
    if len(idx) == 0:
        raise LieshapeError(f"{obj.name}: vertex group {name!r} is empty")
    return rest_vertices(obj)[idx].mean(axis=0)


def empty_name(obj_name: str, group: str) -> str:
    """The name of the Empty that drives handle ``group`` of the object ``obj_name``."""
    return f"{obj_name}.{re.sub(r'[^A-Za-z0-9_.-]+', '_', group)}"
