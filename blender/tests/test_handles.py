"""Handles driven by Empties: the mesh re-posed by the depsgraph handler against ``Deformer`` itself."""

from __future__ import annotations

import bpy
import numpy as np
import pytest
from _scene import add_mesh, f32
from lieshape_blender import core, handles
from mathutils import Euler, Vector

from lieshape import shapes
from lieshape.deform import Deformer, Motion


@pytest.fixture
def posed_bar():
    V, F = shapes.bar(segments=(16, 3, 3))
    V = f32(V)
    obj = add_mesh("bar", V, F)
    bottom, top = np.flatnonzero(V[:, 2] < 1e-9), np.flatnonzero(V[:, 2] > 4 - 1e-9)
    obj.vertex_groups.new(name="handle.bottom").add(bottom.tolist(), 1.0, "REPLACE")
    obj.vertex_groups.new(name="handle.top").add(top.tolist(), 1.0, "REPLACE")
    obj.vertex_groups.new(name="other").add([0], 1.0, "REPLACE")  # not a handle: its name says so
    faces = [core.group_faces(F, idx, len(V)) for idx in (bottom, top)]
    return obj, V, F, faces


def deformed(obj):
    return np.array([d.co for d in obj.data.shape_keys.key_blocks[core.DEFORM_KEY].data], dtype=np.float64)


def test_empties_drive_the_deformer(posed_bar):
    obj, V, F, faces = posed_bar
    bpy.context.scene.lieshape.weights = "biharmonic"
    assert bpy.ops.lieshape.handles_bind() == {"FINISHED"}
    assert [h.group for h in obj.lieshape_handles] == ["handle.bottom", "handle.top"]
    top = obj.lieshape_handles[1].empty
    np.testing.assert_allclose(top.matrix_world.translation, [0, 0, 4], atol=1e-6)  # at the group's centre
    np.testing.assert_allclose(deformed(obj), V, atol=1e-6)  # bound: the rest pose
    rig = handles.RIGS[obj.name]

    top.rotation_euler = Euler((0.0, 0.0, np.pi / 2))
    top.location = Vector((0.3, 0.0, 4.5))
    bpy.context.view_layer.update()  # the depsgraph handler re-poses the mesh

    R = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])
    A = np.eye(4)
    A[:3, :3], A[:3, 3] = R, [0.3, 0.0, 4.5] - R @ [0.0, 0.0, 4.0]  # about the Empty's rest place, then moved
    # Blender holds the Empty's matrix in float32: the reference takes the motion of those numbers
    now, rest = np.array(top.matrix_world), np.array(obj.lieshape_handles[1].rest).reshape(4, 4)
    np.testing.assert_allclose(now @ np.linalg.inv(rest), A, atol=1e-6)
    motion = Motion(affine=now @ np.linalg.inv(rest))
    reference = Deformer(V, F, faces, weights="biharmonic").update([Motion(fixed=True), motion])
    np.testing.assert_allclose(rig.last_pose, reference, rtol=0, atol=1e-9)
    assert np.array_equal(deformed(obj), f32(rig.last_pose))
    assert obj.data.shape_keys.key_blocks[core.DEFORM_KEY].value == 1.0
    top_vertices = np.flatnonzero(V[:, 2] > 4 - 1e-9)
    np.testing.assert_allclose(deformed(obj)[top_vertices], V[top_vertices] @ R.T + A[:3, 3], atol=1e-5)

    assert rig.deformer is handles.RIGS[obj.name].deformer  # built once: moving an Empty does not rebuild it
    assert not handles.pose(obj, rig)  # nothing moved since: no work

    # re-bind: the Empties where they are now become the rest
    assert bpy.ops.lieshape.handles_bind() == {"FINISHED"}
    np.testing.assert_allclose(deformed(obj), V, atol=1e-6)


def test_the_default_bbw_weights(posed_bar):
    obj, V, F, faces = posed_bar
    assert bpy.context.scene.lieshape.weights == "bbw"
    assert bpy.ops.lieshape.handles_bind() == {"FINISHED"}
    obj.lieshape_handles[1].empty.location = Vector((0.0, 1.0, 4.0))
    bpy.context.view_layer.update()
    A = np.eye(4)
    A[1, 3] = 1.0
    reference = Deformer(V, F, faces).update([Motion(fixed=True), Motion(affine=A)])
    np.testing.assert_allclose(handles.RIGS[obj.name].last_pose, reference, rtol=0, atol=1e-9)


def test_a_handle_group_without_a_whole_face_is_refused(posed_bar):
    obj, V, F, faces = posed_bar
    obj.vertex_groups.new(name="handle.dot").add([5], 1.0, "REPLACE")
    with pytest.raises(RuntimeError, match="holds no whole face"):
        bpy.ops.lieshape.handles_bind()
    assert not obj.lieshape_handles
    assert [o.name for o in bpy.context.scene.objects] == ["bar"]  # no Empty made


def test_handles_sharing_vertices_are_refused(posed_bar):
    obj, V, F, faces = posed_bar
    obj.vertex_groups["handle.top"].add(np.flatnonzero(V[:, 2] < 1e-9).tolist(), 1.0, "ADD")  # overlaps bottom
    with pytest.raises(RuntimeError, match="handles overlap"):
        bpy.ops.lieshape.handles_bind()
    assert [o.name for o in bpy.context.scene.objects] == ["bar"]
