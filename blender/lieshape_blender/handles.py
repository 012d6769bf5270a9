"""Posing with handles, like Hooks: each vertex group named ``handle*`` is a handle driven by an Empty. "Bind"
builds the ``Deformer`` once per object (``core.build_rig``) and records the Empties' world matrices; whenever an
Empty moves, the depsgraph handler re-poses the mesh into the shape key ``core.DEFORM_KEY`` (value 1, the Basis
stays the rest shape). "Re-bind" takes the present Empties as the new rest; "Free" removes the binding."""

from __future__ import annotations

import bpy
import numpy as np
from bpy.app.handlers import persistent
from mathutils import Matrix, Vector

from lieshape.errors import LieshapeError
from lieshape.registry import DEFAULT_HANDLE_WEIGHTS

from . import core

RIGS: dict[str, core.HandleRig] = {}  # object name -> its rig (built at bind, or on the first update after a load)
_busy = False  # set while the handler writes a shape key (that write triggers another depsgraph update)


def _matrix(m) -> np.ndarray:
    return np.array([list(row) for row in m], dtype=np.float64)


def bind(obj, prefix: str = "handle", weights: str = DEFAULT_HANDLE_WEIGHTS) -> core.HandleRig:
    """Bind ``obj``'s handle groups: an Empty for each group that has none (at the group's centre), the Empties'
    present world matrices as the rest, the Deformer built once. Returns the rig."""
    groups = core.handle_groups(obj, prefix)
    if not groups:
        raise LieshapeError(f"{obj.name}: no vertex groups named {prefix}*: make one per handle")
    old = {h.group: h.empty for h in obj.lieshape_handles if h.empty is not None}
    empties = [old.get(name) or bpy.data.objects.get(core.empty_name(obj.name, name)) for name in groups]
    bpy.context.view_layer.update()
    matrices = []  # the rest: an Empty's present place, or for a new one the group's centre
    for name, empty in zip(groups, empties, strict=True):
        if empty is not None:
            matrices.append(_matrix(empty.matrix_world))
        else:
            centre = obj.matrix_world @ Vector(core.group_centre(obj, name).tolist())
            matrices.append(_matrix(Matrix.Translation(centre)))
    rig = core.build_rig(obj, groups, matrices, weights=weights)  # raises before anything is made
    for k, name in enumerate(groups):
        if empties[k] is None:
            empty = bpy.data.objects.new(core.empty_name(obj.name, name), None)
            empty.empty_display_type = "SPHERE"
            empty.empty_display_size = 0.25 * max(obj.dimensions) / len(groups)
            for collection in obj.users_collection:
                collection.objects.link(empty)
            empty.matrix_world = Matrix(matrices[k].tolist())
            empties[k] = empty
    bpy.context.view_layer.update()
    obj.lieshape_handles.clear()
    for name, empty, m in zip(groups, empties, matrices, strict=True):
        h = obj.lieshape_handles.add()
        h.group, h.empty, h.rest = name, empty, m.ravel().tolist()
    RIGS[obj.name] = rig
    pose(obj, rig, force=True)
    return rig


def free(obj) -> None:
    """Remove ``obj``'s binding (the Empties and the deformed shape key stay)."""
    obj.lieshape_handles.clear()
    RIGS.pop(obj.name, None)


def rig_of(obj, weights: str = DEFAULT_HANDLE_WEIGHTS) -> core.HandleRig | None:
    """The rig of a bound object; rebuilt from the stored rest matrices when missing (after a file load)."""
    if not obj.lieshape_handles or any(h.empty is None for h in obj.lieshape_handles):
        return None
    rig = RIGS.get(obj.name)
    if rig is None:
        rest = [np.array(h.rest, dtype=np.float64).reshape(4, 4) for h in obj.lieshape_handles]
        rig = core.build_rig(obj, [h.group for h in obj.lieshape_handles], rest, weights=weights)
        RIGS[obj.name] = rig
    return rig


def pose(obj, rig: core.HandleRig, force: bool = False) -> bool:
    """Re-pose ``obj`` for its Empties' present matrices when they moved (or ``force``); True when it did."""
    global _busy
    matrices = [_matrix(h.empty.matrix_world) for h in obj.lieshape_handles]
    if not force and all(np.array_equal(a, b) for a, b in zip(matrices, rig.last, strict=True)):
        return False
    rig.last = matrices
    rig.last_pose = rig.pose(_matrix(obj.matrix_world), matrices)
    _busy = True
    try:
        block = core.set_shape_key(obj, core.DEFORM_KEY, rig.last_pose)
        block.value = 1.0
    finally:
        _busy = False
    return True


@persistent
def on_depsgraph_update(scene, depsgraph) -> None:
    if _busy:
        return
    for obj in scene.objects:
        if obj.type != "MESH" or not obj.lieshape_handles or not obj.lieshape_live:
            continue
        try:
            rig = rig_of(obj, scene.lieshape.weights)
            if rig is not None:
                pose(obj, rig)
        except LieshapeError as exc:  # a handler must not raise; say it once and stop following this object
            print(f"lieshape: {obj.name}: {exc}")
            obj.lieshape_live = False


class LIESHAPE_OT_handles_bind(bpy.types.Operator):
    """Bind (or re-bind) the active mesh's handle vertex groups to Empties: the Deformer is built once, and the
    mesh follows whenever an Empty moves"""

    bl_idname = "lieshape.handles_bind"
    bl_label = "Bind Handles"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return context.active_object is not None and context.active_object.type == "MESH"

    def execute(self, context):
        s = context.scene.lieshape
        obj = context.active_object
        try:
            rig = bind(obj, s.handle_prefix, s.weights)
        except LieshapeError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        self.report({"INFO"}, f"{obj.name}: {len(rig.groups)} handles bound ({s.weights} weights)")
        return {"FINISHED"}


class LIESHAPE_OT_handles_free(bpy.types.Operator):
    """Unbind the active mesh's handles (the Empties and the posed shape key stay)"""

    bl_idname = "lieshape.handles_free"
    bl_label = "Free Handles"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return context.active_object is not None and bool(getattr(context.active_object, "lieshape_handles", None))

    def execute(self, context):
        free(context.active_object)
        return {"FINISHED"}


CLASSES = (LIESHAPE_OT_handles_bind, LIESHAPE_OT_handles_free)


def register() -> None:
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.app.handlers.depsgraph_update_post.append(on_depsgraph_update)


def unregister() -> None:
    if on_depsgraph_update in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.remove(on_depsgraph_update)
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
    RIGS.clear()
