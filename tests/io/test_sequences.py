"""Listing mesh sequences: pose folders and globs leave out the rest / reference mesh."""

from __future__ import annotations

import pytest

from lieshape.io.sequences import is_reference_name, pose_paths


@pytest.mark.parametrize(
    "name,ref",
    [("horse-gallop-rest.obj", True), ("horse_ref.obj", True), ("camel_ref.obj", True), ("Reference.OBJ", True),
     ("neutral.ply", True), ("0001.obj", False), ("horse-01.obj", False), ("restless.obj", False),
     ("prefab.obj", False)],
)  # fmt: skip
def test_reference_names(name, ref):
    assert is_reference_name(name) is ref


def test_pose_paths_leave_out_the_reference_from_listings_only(tmp_path):
    d = tmp_path / "anim"
    d.mkdir()
    for name in ("0001.obj", "0002.obj", "0010.obj", "anim-rest.obj", "base.obj"):
        (d / name).write_text("")
    ref = tmp_path / "pose_zero.obj"
    ref.write_text("")
    poses, skipped = pose_paths([d], ref)
    assert [p.name for p in poses] == ["0001.obj", "0002.obj", "0010.obj", "base.obj"]
    assert [p.name for p in skipped] == ["anim-rest.obj"]
    poses, skipped = pose_paths([d], d / "base.obj")  # the reference itself, whatever its name
    assert [p.name for p in poses] == ["0001.obj", "0002.obj", "0010.obj"] and len(skipped) == 2
    poses, skipped = pose_paths([d / "anim-rest.obj", d / "0002.obj"], d / "anim-rest.obj")  # named: kept
    assert [p.name for p in poses] == ["anim-rest.obj", "0002.obj"] and skipped == []
    poses, skipped = pose_paths([str(d / "anim-*.obj")])  # nothing else listed: kept
    assert [p.name for p in poses] == ["anim-rest.obj"] and skipped == []
