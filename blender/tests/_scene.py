"""Scene helpers of the extension's tests: meshes with shape keys, float32 rounding, the diagonal."""

from __future__ import annotations

import bpy
import numpy as np


def add_mesh(name: str, V, F, keys: dict | None = None, location=(0.0, 0.0, 0.0)):
    """A mesh object of vertices V (n, 3) and triangles F, linked to the scene, with the shape keys ``keys``
    (name -> (n, 3) positions; a Basis holding V first), made the active object."""
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(np.asarray(V, dtype=float).tolist(), [], np.asarray(F).tolist())
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    obj.location = location
    bpy.context.scene.collection.objects.link(obj)
    if keys:
        obj.shape_key_add(name="Basis", from_mix=False)
        for key, X in keys.items():
            block = obj.shape_key_add(name=key, from_mix=False)
            block.data.foreach_set("co", np.asarray(X, dtype=np.float32).ravel())
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    bpy.context.view_layer.update()
    return obj


def f32(X) -> np.ndarray:
    """X as Blender stores it (float32), back in float64."""
    return np.asarray(X, dtype=np.float32).astype(np.float64)


def diagonal(V) -> float:
    return float(np.linalg.norm(np.ptp(np.asarray(V), axis=0)))
