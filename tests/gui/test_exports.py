"""The app's exports without a browser: default names per mesh, downloads as bytes read back by independent
readers (trimesh, pxr, the project's readers), the deformation animation against the deformer, folder checks."""

from __future__ import annotations

import io
import json
import zipfile

import numpy as np
import pytest

from lieshape.deform.deformer import Deformer
from lieshape.errors import LieshapeError
from lieshape.gui.exports import (
    check_frames_folder,
    default_name,
    deformation_frames,
    frame_times,
    handles_fingerprint,
    mesh_stem,
    write_animation,
    write_posed_mesh,
    written_bytes,
    zip_folder,
)
from lieshape.gui.session import DeformEngine, HandleSession
from lieshape.shapes import bar, tet_bar


@pytest.mark.parametrize(
    "name, stem",
    [("horse.obj", "horse"), ("test bar", "test-bar"), ("../a/b/camel_ref.obj", "camel_ref"), ("", "mesh"),
     ("  ", "mesh"), ("x y?z.ply", "x-y-z"), (".obj", "obj")],
)  # fmt: skip
def test_mesh_stem(name, stem):
    assert mesh_stem(name) == stem


def test_default_names_differ_per_mesh_and_kind():
    kinds = ("mesh", "handles", "animation", "frames", "transfer")
    horse = {default_name("horse.obj", k) for k in kinds}
    bar_ = {default_name("bar.obj", k) for k in kinds}
    assert len(horse) == len(kinds) and not horse & bar_
    assert default_name("horse.obj", "mesh") == "horse-posed.obj"
    assert default_name("horse.obj", "handles") == "horse-handles.json"


def _posed():
    V, F = bar(length=2.0, segments=(6, 2, 2))
    s = HandleSession(V, F)
    z = V[F].mean(axis=1)[:, 2]
    s.add_handle(np.flatnonzero(z < 0.1), fixed=True)
    s.add_handle(np.flatnonzero(z > 1.9), fixed=False)
    s.set_motion(axis=(0, 0, 1), angle_deg=270.0, translate=(0.1, 0.0, 0.2))
    return V, F, s


def test_posed_mesh_bytes_read_back_by_trimesh_and_the_gltf_reader():
    import trimesh

    V, F, s = _posed()
    X = DeformEngine(V, F, "biharmonic").vertices(s.snapshot())
    for suffix in (".obj", ".ply"):
        data = written_bytes("a" + suffix, lambda p: write_posed_mesh(p, X, F))
        m = trimesh.load(io.BytesIO(data), file_type=suffix[1:], process=False)
        np.testing.assert_allclose(m.vertices, X, atol=1e-6 if suffix == ".ply" else 1e-12)
        np.testing.assert_array_equal(m.faces, F)
    data = written_bytes("a.glb", lambda p: write_posed_mesh(p, X, F, "+z"))
    scene = trimesh.load(io.BytesIO(data), file_type="glb", process=False)
    (g,) = scene.geometry.values()
    np.testing.assert_allclose(g.vertices, X[:, [0, 2, 1]] * [1, 1, -1], atol=1e-6)  # glTF is +Y up
    with pytest.raises(LieshapeError, match="tetrahedra"):
        write_posed_mesh("/tmp/never.obj", *tet_bar())


def test_deformation_animation_is_the_deformer_at_fractions(tmp_path):
    from pxr import Usd, UsdGeom

    from lieshape.io.gltf import read_glb

    V, F, s = _posed()
    handles = s.snapshot()
    frames, times = deformation_frames(DeformEngine(V, F, "biharmonic"), handles, 5)
    d = Deformer(V, F, [h.elements for h in handles], "biharmonic")
    for x, Xk in zip(np.linspace(0, 1, 5), frames, strict=True):
        np.testing.assert_allclose(Xk, d.update([h.motion() for h in handles], x), atol=1e-12)
    np.testing.assert_allclose(frames[0], V, atol=1e-12)
    np.testing.assert_allclose(times, np.arange(5) / 24)
    write_animation(tmp_path / "a.glb", frames, F, times)
    back = read_glb(tmp_path / "a.glb")
    assert len(back.frames) == 5 and np.allclose(back.frames[3], frames[3], atol=1e-5)
    write_animation(tmp_path / "a.usdc", frames, F, times)
    stage = Usd.Stage.Open(str(tmp_path / "a.usdc"))
    pts = UsdGeom.Mesh.Get(stage, "/lieshape/mesh").GetPointsAttr()
    assert stage.GetTimeCodesPerSecond() == 24.0 and pts.GetTimeSamples() == [0.0, 1.0, 2.0, 3.0, 4.0]
    np.testing.assert_allclose(np.array(pts.Get(4.0)), frames[4], atol=1e-5)
    with pytest.raises(LieshapeError, match="glb or .usdc"):
        write_animation(tmp_path / "a.obj", frames, F, times)
    fixed = HandleSession(V, F)
    fixed.add_handle([0])
    with pytest.raises(LieshapeError, match="no moving handle"):
        deformation_frames(DeformEngine(V, F), fixed.snapshot(), 5)


def test_frame_times_and_folder_checks(tmp_path):
    np.testing.assert_allclose(frame_times(3, 1.0, 3.0), [1, 2, 3])
    assert len(frame_times(24.0)) == 24
    for bad in (1, 2.5, "x"):
        with pytest.raises(LieshapeError, match="frames"):
            frame_times(bad)
    assert check_frames_folder(tmp_path / "new") is False
    (tmp_path / "empty").mkdir()
    assert check_frames_folder(tmp_path / "empty") is True
    (tmp_path / "frames").mkdir()
    (tmp_path / "frames" / "frames.json").write_text("{}")
    assert check_frames_folder(tmp_path / "frames") is True
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "thesis.tex").write_text("x")
    with pytest.raises(LieshapeError, match="other than frames"):
        check_frames_folder(tmp_path / "other")
    (tmp_path / "f.txt").write_text("x")
    with pytest.raises(LieshapeError, match="this is a file"):
        check_frames_folder(tmp_path / "f.txt")
    (tmp_path / "frames" / "frame_0000.obj").write_text("v 0 0 0\n")
    z = zipfile.ZipFile(io.BytesIO(zip_folder(tmp_path / "frames")))
    assert sorted(z.namelist()) == ["frame_0000.obj", "frames.json"]


def test_handles_fingerprint_follows_the_handles():
    V, F, s = _posed()
    fp = handles_fingerprint(s)
    assert json.loads(fp) == s.to_json()
    s.set_motion(angle_deg=271.0)
    assert handles_fingerprint(s) != fp
    s.undo()
    assert handles_fingerprint(s) == fp
    assert handles_fingerprint(HandleSession(V, F)) is None
