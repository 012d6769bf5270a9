"""The transfer operator: the source's shape keys carried onto the target's, against the library's own transfer."""

from __future__ import annotations

import json

import bpy
import numpy as np
import pytest
from _scene import add_mesh, f32

from lieshape import shapes
from lieshape.transfer import Markers, make_transfer, marker_correspondence


@pytest.fixture(scope="module")
def source_bar():
    V, F = shapes.bar(segments=(16, 3, 3))
    V = f32(V)
    return V, F, {"twist": f32(shapes.twist(V, np.pi / 2)), "bend": f32(shapes.bend(V, 1.0))}


def key(obj, name):
    return np.array([d.co for d in obj.data.shape_keys.key_blocks[name].data], dtype=np.float64)


def test_registered(source_bar):
    V, F, poses = source_bar
    Q0 = f32(V * [1.5, 0.8, 1.2] + [0.0, 0.0, 0.3])  # a stretched copy: same topology
    target = add_mesh("target", Q0, F)
    source = add_mesh("source", V, F, poses)
    bpy.context.view_layer.objects.active = target
    s = bpy.context.scene.lieshape
    s.source = source
    assert (s.transfer_method, s.markers) == ("lie", "registered")  # the defaults
    assert bpy.ops.lieshape.transfer() == {"FINISHED"}
    tr = make_transfer("lie", V, F, Q0, F)
    for name, P1 in poses.items():
        np.testing.assert_allclose(key(target, name), f32(tr(P1)), rtol=0, atol=1e-9)


def test_the_function_matches_the_library_to_1e9(source_bar):
    from lieshape_blender.core import transfer_poses

    V, F, poses = source_bar
    Q0 = f32(V * [1.5, 0.8, 1.2])
    target = add_mesh("target", Q0, F)
    source = add_mesh("source", V, F, poses)
    out = transfer_poses(source, target, method="lie", pose_transfer=True)
    tr = make_transfer("lie", V, F, Q0, F, pose=True)
    assert sorted(out) == sorted(poses)
    for name, P1 in poses.items():
        np.testing.assert_allclose(out[name], tr(P1), rtol=0, atol=1e-9)
        assert np.array_equal(key(target, name), f32(out[name]))  # the key holds it, rounded to float32


def _nearest(V, points):
    return [int(np.argmin(np.linalg.norm(V - p, axis=1))) for p in points]


MARKER_POINTS = np.array([[x, y, z] for z in (0.0, 2.0, 4.0) for x in (-0.25, 0.25) for y in (-0.25, 0.25)])


@pytest.mark.parametrize("markers", ["groups", "file"])
def test_markers_between_different_meshes(source_bar, tmp_path, markers):
    V, F, poses = source_bar
    VQ, FQ = shapes.bar(segments=(10, 2, 2))  # another triangulation of the bar
    VQ = f32(VQ * 1.3)
    pairs = np.array([_nearest(V, MARKER_POINTS), _nearest(VQ, MARKER_POINTS * 1.3)]).T
    target = add_mesh("target", VQ, FQ)
    source = add_mesh("source", V, F, poses)
    s = bpy.context.scene.lieshape
    s.source, s.markers = source, markers
    if markers == "groups":
        for k, (i, j) in enumerate(pairs):
            source.vertex_groups.new(name=f"marker.{k:02d}").add([int(i)], 1.0, "REPLACE")
            target.vertex_groups.new(name=f"marker.{k:02d}").add([int(j)], 1.0, "REPLACE")
    else:
        (tmp_path / "m.json").write_text(json.dumps({"pairs": pairs.tolist()}))
        s.marker_file = str(tmp_path / "m.json")
    bpy.context.view_layer.objects.active = target
    assert bpy.ops.lieshape.transfer() == {"FINISHED"}
    C = marker_correspondence(V, F, VQ, FQ, Markers(pairs))
    tr = make_transfer("lie", V, F, VQ, FQ, correspondence=C)
    for name, P1 in poses.items():
        np.testing.assert_allclose(key(target, name), f32(tr(P1)), rtol=0, atol=1e-9)
        assert np.abs(key(target, name) - VQ).max() > 0.1  # it moved


def test_unpaired_marker_groups_are_refused(source_bar):
    V, F, poses = source_bar
    target = add_mesh("target", V, F)
    source = add_mesh("source", V, F, poses)
    source.vertex_groups.new(name="marker.a").add([0], 1.0, "REPLACE")
    s = bpy.context.scene.lieshape
    s.source, s.markers = source, "groups"
    bpy.context.view_layer.objects.active = target
    with pytest.raises(RuntimeError, match="unpaired"):
        bpy.ops.lieshape.transfer()
    assert target.data.shape_keys is None
