"""Acceptance: Blender (bpy 5.0.1) imports lieshape's ``.glb`` and ``.usd`` of the twisted bar upright and equal to
the source to 1e-6 of the diagonal at every frame (glTF: morph targets, one a frame; USD: a point cache)."""

from __future__ import annotations

import bpy
import numpy as np
import pytest
from _scene import diagonal

from lieshape import shapes
from lieshape.io.gltf import write_glb
from lieshape.io.up_axis import rotate
from lieshape.io.usd import write_usd

FRAMES = 9


@pytest.fixture(scope="module")
def twisted_bar():
    V, F = shapes.bar(segments=(16, 3, 3))  # z up, 4 long
    return [shapes.twist(V, a) for a in np.linspace(0.0, 3 * np.pi, FRAMES)], F


def imported_frames(count: int) -> list[np.ndarray]:
    """The one imported mesh's world vertices at Blender frames 0 .. count - 1 (modifiers and shape keys on)."""
    scene = bpy.context.scene
    (obj,) = [o for o in scene.objects if o.type == "MESH"]
    out = []
    for frame in range(count):
        scene.frame_set(frame)
        ev = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
        mesh = ev.to_mesh()
        co = np.empty(3 * len(mesh.vertices), dtype=np.float32)
        mesh.vertices.foreach_get("co", co)
        M = np.array(ev.matrix_world)
        out.append(co.reshape(-1, 3).astype(np.float64) @ M[:3, :3].T + M[:3, 3])
        ev.to_mesh_clear()
    return out


def errors(got, want) -> list[float]:
    return [float(np.abs(g - w).max()) / diagonal(w) for g, w in zip(got, want, strict=True)]


@pytest.mark.parametrize("up", ["+z", "+y", "-x"])
def test_glb_imports_upright_and_equal(twisted_bar, tmp_path, up):
    frames, F = twisted_bar
    source = [rotate(X, "+z", up) for X in frames]  # the same bar, standing on the axis ``up`` of its data
    write_glb(tmp_path / "bar.glb", source, F, fps=24, up=up)
    bpy.ops.import_scene.gltf(filepath=str(tmp_path / "bar.glb"))
    got = imported_frames(FRAMES)
    assert max(errors(got, frames)) < 1e-6  # Blender's +Z up: the bar stands, every frame
    assert np.ptp(got[0], axis=0)[2] == pytest.approx(4.0, abs=1e-6)


@pytest.mark.parametrize(("up", "suffix"), [("+z", ".usdc"), ("+y", ".usda"), ("+z", ".usd")])
def test_usd_imports_upright_and_equal(twisted_bar, tmp_path, up, suffix):
    frames, F = twisted_bar
    source = [rotate(X, "+z", up) for X in frames]
    path = tmp_path / f"bar{suffix}"
    write_usd(path, source, F, times=np.arange(FRAMES) / 24, up=up)
    bpy.ops.wm.usd_import(filepath=str(path))
    scene = bpy.context.scene
    assert (scene.frame_start, scene.frame_end) == (0, FRAMES - 1)
    got = imported_frames(FRAMES)
    assert max(errors(got, frames)) < 1e-6
    assert np.ptp(got[0], axis=0)[2] == pytest.approx(4.0, abs=1e-6)
