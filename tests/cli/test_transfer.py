"""``lieshape transfer --source DIR``: the folder's rest / reference mesh is no pose (the gallop used to end on it)."""

from __future__ import annotations

import json

import numpy as np

from lieshape import shapes
from lieshape.cli.main import main
from lieshape.io.meshes import read_mesh, write_mesh


def _animation_folder(d, rest_name="bar-rest.obj"):
    """A folder of 3 twisted bars and, beside them, the rest bar (sorted last, as the gallop's rest mesh is)."""
    V, F = shapes.bar(segments=(8, 2, 2))
    folder = d / "anim"
    folder.mkdir()
    for k in range(3):
        write_mesh(folder / f"{k + 1:04d}.obj", shapes.twist(V, 0.4 * (k + 1)), F)
    write_mesh(folder / rest_name, V, F)
    write_mesh(d / "target.obj", 2.0 * V + 1.0, F)
    return V, F, folder


def test_the_source_reference_in_the_folder_is_no_pose(tmp_path, capsys):
    V, F, folder = _animation_folder(tmp_path)
    out = tmp_path / "out"
    argv = ["transfer", "--source-ref", str(folder / "bar-rest.obj"), "--source", str(folder), "--target-ref",
            str(tmp_path / "target.obj"), "-o", str(out)]  # fmt: skip
    assert main(argv) == 0
    frames = json.loads((out / "frames.json").read_text())["frames"]
    assert [f["source"] for f in frames] == [str(folder / f"{k:04d}.obj") for k in (1, 2, 3)]
    last, _ = read_mesh(out / frames[-1]["file"])
    assert np.abs(last - (2.0 * shapes.twist(V, 1.2) + 1.0)).max() < 1e-5  # the last pose, not back at rest
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "left out" in err[0] and "bar-rest.obj (the source reference)" in err[0]


def test_a_rest_mesh_beside_the_poses_is_left_out_but_kept_when_named(tmp_path, capsys):
    V, F, folder = _animation_folder(tmp_path, rest_name="bar_ref.obj")
    write_mesh(tmp_path / "elsewhere.obj", V, F)
    base = ["transfer", "--source-ref", str(tmp_path / "elsewhere.obj"), "--target-ref", str(tmp_path / "target.obj")]
    assert main(base + ["--source", str(folder / "*.obj"), "-o", str(tmp_path / "glob")]) == 0
    assert len(json.loads((tmp_path / "glob" / "frames.json").read_text())["frames"]) == 3
    assert "bar_ref.obj (named as a rest mesh)" in capsys.readouterr().err
    argv = base + ["--source", str(folder / "0001.obj"), str(folder / "bar_ref.obj"), "-o", str(tmp_path / "named")]
    assert main(argv) == 0  # files named one by one are all poses
    frames = json.loads((tmp_path / "named" / "frames.json").read_text())["frames"]
    assert [f["source"] for f in frames] == [str(folder / "0001.obj"), str(folder / "bar_ref.obj")]
    assert "left out" not in capsys.readouterr().err


def test_transfer_reports_its_stages_and_counts_the_poses(tmp_path, capsys):
    _, _, folder = _animation_folder(tmp_path)
    argv = ["transfer", "--source-ref", str(folder / "bar-rest.obj"), "--source", str(folder), "--target-ref",
            str(tmp_path / "target.obj"), "-o", str(tmp_path / "out"), "--progress", "always"]  # fmt: skip
    assert main(argv) == 0
    err = capsys.readouterr().err
    for name in ("reading the references", "reading meshes", "setting up the lie transfer", "transfer: 100%"):
        assert name in err
    assert "3/3" in err
