"""Sequence folders: replaced as a whole, frames.json listing exactly the frames there, one name width per run."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lieshape import shapes
from lieshape.errors import LieshapeError
from lieshape.io.frames import frame_names, stem_names, write_frames
from lieshape.io.meshes import read_mesh


@pytest.fixture
def bar():
    return shapes.bar(segments=(4, 1, 1))


def _write(out, V, F, n, **kw):
    return write_frames(out, [{"t": float(t)} for t in np.linspace(0, 1, n)], lambda e: V + e["t"], F, "obj", **kw)


def test_rewriting_8_frames_with_3_leaves_exactly_3(tmp_path, bar):
    V, F = bar
    out = tmp_path / "seq"
    _write(out, V, F, 8)
    (out / "notes.txt").write_text("left by the user")  # the folder is the command's: replaced as a whole
    _write(out, V, F, 3)
    names = sorted(p.name for p in out.iterdir())
    assert names == ["frame_0000.obj", "frame_0001.obj", "frame_0002.obj", "frames.json"]
    listing = json.loads((out / "frames.json").read_text())["frames"]
    assert [e["file"] for e in listing] == names[:3]
    np.testing.assert_allclose(read_mesh(out / "frame_0002.obj")[0], V + 1.0)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["seq"]  # no staging or old folder left beside it


def test_frame_names_have_one_width_fixed_up_front():
    assert frame_names(3) == ["frame_0000", "frame_0001", "frame_0002"]
    assert {len(n) for n in frame_names(10000)} == {10}  # frame_9999 is the last 4-digit name
    names = frame_names(10001)
    assert {len(n) for n in names} == {11} and names[0] == "frame_00000" and names[-1] == "frame_10000"
    assert names == sorted(names)  # so a glob sorts them in order


def test_stem_names_keep_the_inputs_and_number_repeats():
    assert stem_names(["a/pose-01.obj", "a/pose-02.obj"]) == ["pose-01", "pose-02"]
    assert stem_names(["a/p.obj", "b/p.obj", "c/P.ply"]) == ["p", "p-2", "P-3"]
    assert stem_names(["a/p.obj", "b/p.obj", "c/p-2.obj"]) == frame_names(3)  # no unique names: numbers


def test_a_failing_export_leaves_the_folder_as_it_was(tmp_path, bar, monkeypatch):
    V, F = bar
    out = tmp_path / "seq"
    _write(out, V, F, 4)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    from lieshape.io import gltf

    def broken(*a, **k):
        raise LieshapeError("x.glb: too big")

    monkeypatch.setattr(gltf, "write_glb", broken)
    with pytest.raises(LieshapeError):
        _write(out, V, F, 2, glb=tmp_path / "x.glb")
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["seq"]


def test_an_output_folder_that_is_a_file_is_refused_before_any_frame(tmp_path, bar):
    V, F = bar
    (tmp_path / "seq").write_text("a file")
    calls = []
    with pytest.raises(LieshapeError, match="this is a file"):
        write_frames(tmp_path / "seq", [{"t": 0.0}], lambda e: calls.append(e) or V, F, "obj")
    assert not calls and (tmp_path / "seq").read_text() == "a file"


def test_a_link_to_a_folder_replaces_the_folder_it_links_to(tmp_path, bar):
    V, F = bar
    (tmp_path / "real").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "real")
    _write(tmp_path / "link", V, F, 2)
    assert (tmp_path / "link").is_symlink()
    assert sorted(p.name for p in (tmp_path / "real").iterdir()) == ["frame_0000.obj", "frame_0001.obj", "frames.json"]
