"""The extension's settings: ``scene.lieshape`` (what the panel shows and the operators read) and, per object, the
bound handles (``object.lieshape_handles``: vertex group, Empty, the Empty's world matrix at bind time)."""

from __future__ import annotations

import bpy
from bpy.props import (
    BoolProperty,
    CollectionProperty,
    EnumProperty,
    FloatProperty,
    FloatVectorProperty,
    IntProperty,
    PointerProperty,
    StringProperty,
)

from lieshape.registry import DEFAULT_HANDLE_WEIGHTS, HANDLE_WEIGHTS, MESH_INTERPOLATION, TRANSFER


def _items(registry, first: str) -> list[tuple[str, str, str]]:
    names = [first, *(n for n in registry.names if n != first)]
    return [(n, n, registry[n]) for n in names]


def _is_mesh(_self, obj) -> bool:
    return obj.type == "MESH"


class LieshapeSettings(bpy.types.PropertyGroup):
    # (a) in-betweens
    key_from: StringProperty(name="From", description="Shape key the path starts at (empty: the Basis)")
    key_to: StringProperty(name="To", description="Shape key the path ends at (t = 1)")
    target: PointerProperty(
        name="Target object",
        type=bpy.types.Object,
        poll=_is_mesh,
        description="Instead of a second shape key: an object of the same topology (its rest shape is t = 1)",
    )
    method: EnumProperty(name="Method", items=_items(MESH_INTERPOLATION, "lie-winding"), default="lie-winding")
    count: IntProperty(name="Count", default=9, min=1, soft_max=200, description="Number of in-betweens")
    start: FloatProperty(name="From t", default=0.0, description="First t (below 0: extrapolated)")
    end: FloatProperty(name="To t", default=1.0, description="Last t (above 1: extrapolated)")
    output: EnumProperty(
        name="Output",
        items=[
            ("KEYS", "Shape keys", "Bake one shape key per in-between (Blender blends keys linearly)"),
            ("USD", "USD cache", "Write a USD point cache, one time sample a frame"),
        ],
        default="KEYS",
    )
    usd_path: StringProperty(name="USD file", subtype="FILE_PATH", default="//lieshape.usdc")
    prefix: StringProperty(name="Key prefix", default="lie")
    # (b) transfer
    source: PointerProperty(
        name="Source", type=bpy.types.Object, poll=_is_mesh, description="Object whose shape keys are carried over"
    )
    transfer_method: EnumProperty(name="Method", items=_items(TRANSFER, "lie"), default="lie")
    markers: EnumProperty(
        name="Correspondence",
        items=[
            ("registered", "Registered", "Same topology: face i of the source is face i of the target"),
            ("groups", "Vertex groups", "Pairs of vertex groups of one name (marker*) on both objects"),
            ("file", "Marker file", "A .cons or .json file of vertex pairs"),
        ],
        default="registered",
    )
    marker_prefix: StringProperty(name="Group prefix", default="marker")
    marker_file: StringProperty(name="Marker file", subtype="FILE_PATH")
    pose_transfer: BoolProperty(
        name="Pose transfer", default=False, description="Move the rest shapes' difference onto each pose"
    )
    # (c) handles
    handle_prefix: StringProperty(name="Group prefix", default="handle")
    weights: EnumProperty(
        name="Weights", items=_items(HANDLE_WEIGHTS, DEFAULT_HANDLE_WEIGHTS), default=DEFAULT_HANDLE_WEIGHTS
    )


class LieshapeHandle(bpy.types.PropertyGroup):
    group: StringProperty(name="Vertex group")
    empty: PointerProperty(name="Empty", type=bpy.types.Object)
    rest: FloatVectorProperty(name="Rest matrix", size=16, default=[float(i % 5 == 0) for i in range(16)])


CLASSES = (LieshapeSettings, LieshapeHandle)


def register() -> None:
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Scene.lieshape = PointerProperty(type=LieshapeSettings)
    bpy.types.Object.lieshape_handles = CollectionProperty(type=LieshapeHandle)
    bpy.types.Object.lieshape_live = BoolProperty(
        name="Live", default=True, description="Re-pose the mesh whenever its handle Empties move"
    )


def unregister() -> None:
    del bpy.types.Object.lieshape_live
    del bpy.types.Object.lieshape_handles
    del bpy.types.Scene.lieshape
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
