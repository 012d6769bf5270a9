"""``io.usd`` and ``--usd``: every stage a test writes is read back with ``pxr`` and its points, time codes, frame
rate, up axis, metres per unit and face topology checked against what was written; bad paths are refused before
any work (one line, exit code 2, nothing written)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lieshape import shapes
from lieshape.cli.main import main
from lieshape.errors import LieshapeError
from lieshape.io.meshes import read_mesh, write_mesh
from lieshape.io.up_axis import rotate
from lieshape.io.usd import ANIMATION, MESH, check_usd_path, read_usd, usd_time_codes, write_usd

pxr = pytest.importorskip("pxr")
from pxr import Usd, UsdGeom, UsdSkel  # noqa: E402

EPS32 = np.finfo(np.float32).eps


@pytest.fixture
def twist():
    V, F = shapes.bar(segments=(8, 2, 2))
    return [shapes.twist(V, a) for a in np.linspace(0.0, np.pi, 5)], F


def close32(a, b):
    return np.abs(np.asarray(a) - np.asarray(b)).max() <= 4 * EPS32 * max(1.0, np.abs(b).max())


@pytest.mark.parametrize("suffix", [".usda", ".usdc", ".usd"])
def test_point_cache_round_trip(tmp_path, twist, suffix):
    frames, F = twist
    path = write_usd(tmp_path / f"twist{suffix}", frames, F, times=np.arange(5) / 8, meters_per_unit=0.01)
    stage = Usd.Stage.Open(str(path))
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z and UsdGeom.GetStageMetersPerUnit(stage) == 0.01
    assert stage.GetTimeCodesPerSecond() == 8 and stage.GetFramesPerSecond() == 8
    assert (stage.GetStartTimeCode(), stage.GetEndTimeCode()) == (0, 4)
    assert stage.GetDefaultPrim().GetPath() == "/lieshape"
    mesh = UsdGeom.Mesh.Get(stage, MESH)
    assert list(mesh.GetPointsAttr().GetTimeSamples()) == [0, 1, 2, 3, 4]
    np.testing.assert_array_equal(np.asarray(mesh.GetFaceVertexCountsAttr().Get()), np.full(len(F), 3))
    np.testing.assert_array_equal(np.asarray(mesh.GetFaceVertexIndicesAttr().Get()).reshape(-1, 3), F)
    for k, X in enumerate(frames):
        assert close32(np.asarray(mesh.GetPointsAttr().Get(k)), X)
        lo, hi = np.asarray(mesh.GetExtentAttr().Get(k))
        assert close32(lo, X.min(axis=0)) and close32(hi, X.max(axis=0))
    back = read_usd(path)
    assert back.up_axis == "Z" and back.shape_names == [] and back.meters_per_unit == 0.01
    assert all(close32(a, b) for a, b in zip(back.frames, frames, strict=True))
    assert [p.name for p in tmp_path.iterdir()] == [f"twist{suffix}"]  # no temporary file left


def test_time_codes_from_the_times():
    np.testing.assert_array_equal(usd_time_codes(np.linspace(0, 1, 25))[0], np.arange(25))
    assert usd_time_codes(np.linspace(0, 1, 25))[1] == pytest.approx(24)
    codes, fps = usd_time_codes([-0.25, 0.25, 0.75])  # extrapolated frames: negative codes are fine in USD
    assert fps == 2 and codes.tolist() == [-0.5, 0.5, 1.5]
    codes, fps = usd_time_codes([0, 0.1, 1.0])  # uneven: 24 codes per second
    assert fps == 24 and codes == pytest.approx([0, 2.4, 24])
    with pytest.raises(LieshapeError, match="strictly increasing"):
        usd_time_codes([0, 1, 1])


@pytest.mark.parametrize(("up", "axis"), [("+z", "Z"), ("+y", "Y"), ("-y", "Y"), ("+x", "Z"), ("-z", "Z")])
def test_up_axis_is_the_stage_metadata(tmp_path, twist, up, axis):
    """+y and +z data are written as they are; any other up axis is turned onto the stage's (Y or Z)."""
    frames, F = twist
    src = [rotate(X, "+z", up) for X in frames]
    back = read_usd(write_usd(tmp_path / "a.usda", src, F, up=up))
    assert back.up_axis == axis
    target = "+y" if axis == "Y" else "+z"
    assert all(close32(a, rotate(b, up, target)) for a, b in zip(back.frames, src, strict=True))
    assert all(close32(a, b) for a, b in zip(read_usd(tmp_path / "a.usda", up=up).frames, src, strict=True))


def test_blend_shapes_with_a_weight_animation(tmp_path, twist):
    frames, F = twist
    names = ["pose a", "pose-b", "3c", "pose a"]
    path = write_usd(tmp_path / "shapes.usda", frames, F, np.arange(5) / 24, blendshapes=True, shape_names=names)
    stage = Usd.Stage.Open(str(path))
    mesh = UsdGeom.Mesh.Get(stage, MESH)
    binding = UsdSkel.BindingAPI(mesh.GetPrim())
    assert list(binding.GetBlendShapesAttr().Get()) == ["pose_a", "pose_b", "_3c", "pose_a_1"]
    anim = UsdSkel.Animation.Get(stage, ANIMATION)
    assert list(anim.GetBlendShapesAttr().Get()) == list(binding.GetBlendShapesAttr().Get())
    weights = anim.GetBlendShapeWeightsAttr()
    assert list(weights.GetTimeSamples()) == [0, 1, 2, 3, 4]
    np.testing.assert_array_equal(np.asarray(weights.Get(0)), np.zeros(4))
    np.testing.assert_array_equal(np.asarray(weights.Get(3)), np.eye(4)[2])
    cache = UsdSkel.Cache()
    root = UsdSkel.Root(stage.GetPrimAtPath("/lieshape"))
    cache.Populate(root, Usd.PrimDefaultPredicate)
    query = cache.GetSkinningQuery(mesh.GetPrim())
    assert query and query.HasBlendShapes()  # UsdSkel resolves the binding: DCCs see the shapes
    back = read_usd(path)
    assert back.codes.tolist() == [0, 1, 2, 3, 4] and len(back.shape_names) == 4
    assert all(close32(a, b) for a, b in zip(back.frames, frames, strict=True))


def test_tets_give_their_boundary(tmp_path):
    V, T = shapes.tet_bar(segments=(6, 2, 2))
    frames = [V, shapes.bend(V, np.pi / 3)]
    back = read_usd(write_usd(tmp_path / "tets.usdc", frames, T))
    B = shapes.boundary_faces(T)
    used = np.unique(B)
    np.testing.assert_array_equal(used[back.faces], B)
    assert all(close32(a, b[used]) for a, b in zip(back.frames, frames, strict=True))


@pytest.mark.parametrize(
    ("name", "message"),
    [("a.abc", "must end in .usd"), ("dir", "this is a folder"), ("file/a.usda", "is not a folder")],
)
def test_bad_paths(tmp_path, twist, name, message):
    (tmp_path / "dir").mkdir()
    (tmp_path / "file").write_text("x")
    with pytest.raises(LieshapeError, match=message):
        check_usd_path(tmp_path / name)
    with pytest.raises(LieshapeError, match=message):
        write_usd(tmp_path / name, *twist)


def test_a_failed_write_leaves_the_old_file(tmp_path, twist):
    frames, F = twist
    path = write_usd(tmp_path / "a.usda", frames, F)
    before = path.read_bytes()
    with pytest.raises(LieshapeError, match="not finite"):
        write_usd(path, [frames[0], frames[1] * np.nan], F)
    assert path.read_bytes() == before and [p.name for p in tmp_path.iterdir()] == ["a.usda"]


# ---------------------------------------------------------------------------------------------- the commands


def test_interpolate_usd_point_cache(twisted_bar, capsys):
    d, V, F = twisted_bar
    out, usd = d / "out", d / "twist.usdc"
    args = ["interpolate", str(d / "a.obj"), str(d / "b.obj"), "--frames", "5", "--range", "0", "1"]
    assert main(args + ["-o", str(out), "--usd", str(usd)]) == 0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("lieshape: up axis +z (guessed:"), err
    back = read_usd(usd)
    assert back.up_axis == "Z" and back.codes.tolist() == [0, 1, 2, 3, 4] and back.codes_per_second == 4
    np.testing.assert_array_equal(back.faces, F)
    for k, X in enumerate(back.frames):
        assert close32(X, read_mesh(out / f"frame_{k:04d}.obj")[0])


def test_morph_and_deform_frames_usd(tmp_path):
    V, F = shapes.bar(segments=(10, 2, 2))
    write_mesh(tmp_path / "base.obj", V, F)
    write_mesh(tmp_path / "t.obj", shapes.twist(V, np.pi / 2), F)
    args = ["morph", str(tmp_path / "base.obj"), str(tmp_path / "t.obj"), "--mix", "1", "--frames", "3"]
    assert main(args + ["-o", str(tmp_path / "m"), "--usd", str(tmp_path / "m.usda"), "--up", "+z"]) == 0
    assert len(read_usd(tmp_path / "m.usda").frames) == 3
    top = np.flatnonzero(V[F].mean(axis=1)[:, 2] > V[:, 2].max() - 0.3).tolist()
    bottom = np.flatnonzero(V[F].mean(axis=1)[:, 2] < 0.3).tolist()
    handles = {
        "handles": [{"faces": bottom, "fixed": True}, {"faces": top, "rotate": {"axis": [0, 0, 1], "angle_deg": 90}}]
    }
    (tmp_path / "h.json").write_text(json.dumps(handles))
    args = ["deform", str(tmp_path / "base.obj"), "--handles", str(tmp_path / "h.json"), "--weights", "biharmonic"]
    usd = tmp_path / "d.usd"
    assert main(args + ["--frames", "4", "-o", str(tmp_path / "d"), "--usd", str(usd), "--up=+z"]) == 0
    back = read_usd(usd)
    assert back.codes.tolist() == [0, 1, 2, 3] and back.codes_per_second == pytest.approx(3)
    assert close32(back.frames[-1], read_mesh(tmp_path / "d" / "frame_0003.obj")[0])
    assert main(args + ["-o", str(tmp_path / "one.obj"), "--usd", str(usd), "--usd-blendshapes", "--up=+z"]) == 0
    back = read_usd(usd)
    assert back.shape_names == ["lie"] and close32(back.frames[1], read_mesh(tmp_path / "one.obj")[0])


def test_transfer_usd_blend_shapes_named_by_pose(tmp_path):
    V, F = shapes.bar(segments=(8, 2, 2))
    write_mesh(tmp_path / "p0.obj", V, F)
    write_mesh(tmp_path / "q0.obj", 1.5 * V, F)
    for k, a in enumerate((0.5, 1.0)):
        write_mesh(tmp_path / f"pose{k}.obj", shapes.twist(V, a), F)
    args = ["transfer", "--source-ref", str(tmp_path / "p0.obj"), "--target-ref", str(tmp_path / "q0.obj")]
    args += ["--source", str(tmp_path / "pose0.obj"), str(tmp_path / "pose1.obj"), "-o", str(tmp_path / "out")]
    assert main(args + ["--usd", str(tmp_path / "tr.usda"), "--usd-blendshapes", "--up", "+z"]) == 0
    back = read_usd(tmp_path / "tr.usda")
    assert back.shape_names == ["pose0", "pose1"]  # the rest is the target reference, one shape per pose
    assert close32(back.frames[0], 1.5 * V)
    assert close32(back.frames[2], read_mesh(tmp_path / "out" / "pose1.obj")[0])


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--usd", "{d}/x.abc"], "must end in .usd"),
        (["--usd", "{d}"], "this is a folder"),
        (["--usd", "{d}/a.obj/x.usda"], "is not a folder"),
        (["--usd-blendshapes"], "--usd-blendshapes: give"),
        (["--usd", "{d}/x.usda", "--up", "w"], "--up: expected an up axis"),
    ],
)
def test_bad_usd_options_one_line_exit_2_nothing_written(twisted_bar, capsys, extra, message):
    d, _, _ = twisted_bar
    before = set(d.iterdir())
    args = ["interpolate", str(d / "a.obj"), str(d / "b.obj"), "--t", "0.5", "-o", str(d / "out")]
    assert main(args + [a.format(d=d) for a in extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith("lieshape: error:") and err.count("\n") == 1 and message in err, err
    assert set(d.iterdir()) == before
