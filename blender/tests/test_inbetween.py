"""The in-between operator on a twisted bar: baked shape keys (and a USD cache) against the analytic twist."""

from __future__ import annotations

import bpy
import numpy as np
import pytest
from _scene import add_mesh, diagonal, f32

from lieshape import shapes
from lieshape.io.usd import read_usd

ANGLE = 3 * np.pi  # 540 degrees: one and a half turns, beyond the principal logarithm
TOLERANCE = 0.005  # of the bar's diagonal


@pytest.fixture(scope="module")
def bar():
    V, F = shapes.bar()
    return f32(V), F


def twisted(V, t):
    return shapes.twist(V, t * ANGLE, axis_start=0.0, axis_end=4.0)


def test_two_shape_keys_baked_with_extrapolation(bar):
    V, F = bar
    obj = add_mesh("bar", V, F, {"twisted": twisted(V, 1.0)})
    s = bpy.context.scene.lieshape
    s.key_to, s.count, s.start, s.end = "twisted", 7, -0.25, 1.25
    assert s.method == "lie-winding"  # the default
    assert bpy.ops.lieshape.inbetween() == {"FINISHED"}
    blocks = obj.data.shape_keys.key_blocks
    times = np.linspace(-0.25, 1.25, 7)
    names = [f"lie {t:.3f}" for t in times]
    assert [b.name for b in blocks] == ["Basis", "twisted", *names]
    for t, name in zip(times, names, strict=True):
        key = np.array([d.co for d in blocks[name].data])
        err = np.abs(key - twisted(V, t)).max() / diagonal(V)
        assert err < TOLERANCE, (t, err)
        assert blocks[name].relative_key.name == "Basis" and blocks[name].value == 0.0
    # the ends are the keys themselves (to float32 rounding)
    np.testing.assert_allclose(np.array([d.co for d in blocks["lie 0.000"].data]), V, atol=1e-5)


def test_two_objects_of_one_topology(bar):
    V, F = bar
    add_mesh("twisted", twisted(V, 1.0), F, location=(3.0, 0.0, 0.0))  # placed apart: local coordinates count
    target = bpy.context.active_object
    obj = add_mesh("bar", V, F)
    s = bpy.context.scene.lieshape
    s.target, s.count, s.prefix = target, 3, "mid"
    assert bpy.ops.lieshape.inbetween() == {"FINISHED"}
    key = np.array([d.co for d in obj.data.shape_keys.key_blocks["mid 0.500"].data])
    assert np.abs(key - twisted(V, 0.5)).max() / diagonal(V) < TOLERANCE


def test_a_usd_point_cache(bar, tmp_path):
    V, F = bar
    add_mesh("bar", V, F, {"twisted": twisted(V, 1.0)})
    s = bpy.context.scene.lieshape
    s.key_to, s.count, s.output, s.usd_path = "twisted", 5, "USD", str(tmp_path / "bar.usdc")
    assert bpy.ops.lieshape.inbetween() == {"FINISHED"}
    back = read_usd(tmp_path / "bar.usdc")
    assert back.up_axis == "Z" and len(back.frames) == 5 and back.codes_per_second == 24.0
    for t, X in zip(np.linspace(0, 1, 5), back.frames, strict=True):
        assert np.abs(X - twisted(V, t)).max() / diagonal(V) < TOLERANCE


def test_a_missing_key_is_one_line_in_the_report(bar):
    V, F = bar
    obj = add_mesh("bar", V, F, {"twisted": twisted(V, 1.0)})
    bpy.context.scene.lieshape.key_to = "nope"
    with pytest.raises(RuntimeError, match="no shape key 'nope'"):
        bpy.ops.lieshape.inbetween()
    assert len(obj.data.shape_keys.key_blocks) == 2  # nothing written
