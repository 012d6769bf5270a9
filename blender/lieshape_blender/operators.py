"""The in-between and transfer operators and the sidebar panel; their bodies are ``core``'s functions."""

from __future__ import annotations

import bpy

from lieshape.errors import LieshapeError

from . import core


def _active_mesh(context):
    obj = context.active_object
    if obj is None or obj.type != "MESH":
        raise LieshapeError("select a mesh object (the active object)")
    return obj


class _Operator(bpy.types.Operator):
    """Runs ``self.work`` and turns a LieshapeError into one line in Blender's report bar."""

    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return context.active_object is not None and context.active_object.type == "MESH"

    def execute(self, context):
        try:
            message = self.work(context)
        except LieshapeError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        self.report({"INFO"}, message)
        return {"FINISHED"}


class LIESHAPE_OT_inbetween(_Operator):
    """Lie in-betweens of two shape keys (or of this object and a target of the same topology), baked as shape
    keys or written as a USD point cache"""

    bl_idname = "lieshape.inbetween"
    bl_label = "Lie In-between"

    def work(self, context) -> str:
        s = context.scene.lieshape
        obj = _active_mesh(context)
        usd = None
        if s.output == "USD":
            usd = bpy.path.abspath(s.usd_path)
        result = core.bake_inbetweens(
            obj,
            s.key_from or None,
            s.key_to or None,
            target=s.target if s.target is not None and s.target != obj and not s.key_to else None,
            count=s.count,
            start=s.start,
            end=s.end,
            method=s.method,
            prefix=s.prefix,
            usd_path=usd,
            fps=context.scene.render.fps / context.scene.render.fps_base,
            meters_per_unit=context.scene.unit_settings.scale_length,
        )
        if usd is not None:
            return f"wrote {s.count} frames to {result}"
        return f"baked {len(result)} shape keys ({s.method}) on {obj.name}"


class LIESHAPE_OT_transfer(_Operator):
    """Carry the source object's shape keys (its deformations from its Basis) onto the active object's shape keys"""

    bl_idname = "lieshape.transfer"
    bl_label = "Transfer Shape Keys"

    def work(self, context) -> str:
        s = context.scene.lieshape
        target = _active_mesh(context)
        source = s.source
        if source is None or source == target:
            raise LieshapeError("choose a source object (other than the active one) whose shape keys to transfer")
        written = core.transfer_poses(
            source,
            target,
            method=s.transfer_method,
            markers=s.markers,
            marker_prefix=s.marker_prefix,
            marker_file=bpy.path.abspath(s.marker_file) if s.marker_file else None,
            pose_transfer=s.pose_transfer,
        )
        return f"transferred {len(written)} shape keys from {source.name} onto {target.name}"


class LIESHAPE_PT_panel(bpy.types.Panel):
    bl_label = "Lieshape"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Lieshape"

    def draw(self, context):
        s = context.scene.lieshape
        obj = context.active_object
        layout = self.layout
        keys = obj.data.shape_keys if obj is not None and obj.type == "MESH" else None

        box = layout.box()
        box.label(text="In-between", icon="SHAPEKEY_DATA")
        if keys is not None:
            box.prop_search(s, "key_from", keys, "key_blocks")
            box.prop_search(s, "key_to", keys, "key_blocks")
        box.prop(s, "target")
        box.prop(s, "method")
        row = box.row(align=True)
        row.prop(s, "count")
        row.prop(s, "start")
        row.prop(s, "end")
        box.prop(s, "output", expand=True)
        box.prop(s, "usd_path" if s.output == "USD" else "prefix")
        box.operator(LIESHAPE_OT_inbetween.bl_idname)

        box = layout.box()
        box.label(text="Transfer onto the active object", icon="MOD_DATA_TRANSFER")
        box.prop(s, "source")
        box.prop(s, "transfer_method")
        box.prop(s, "markers")
        if s.markers == "groups":
            box.prop(s, "marker_prefix")
        elif s.markers == "file":
            box.prop(s, "marker_file")
        box.prop(s, "pose_transfer")
        box.operator(LIESHAPE_OT_transfer.bl_idname)

        box = layout.box()
        box.label(text="Handles", icon="EMPTY_AXIS")
        box.prop(s, "handle_prefix")
        box.prop(s, "weights")
        row = box.row(align=True)
        row.operator("lieshape.handles_bind", text="Bind" if obj is None or not obj.lieshape_handles else "Re-bind")
        if obj is not None and obj.lieshape_handles:
            row.operator("lieshape.handles_free", text="Free")
            box.prop(obj, "lieshape_live")
            for h in obj.lieshape_handles:
                box.label(text=f"{h.group}: {h.empty.name if h.empty else '(no Empty)'}")


CLASSES = (LIESHAPE_OT_inbetween, LIESHAPE_OT_transfer, LIESHAPE_PT_panel)


def register() -> None:
    for cls in CLASSES:
        bpy.utils.register_class(cls)


def unregister() -> None:
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
