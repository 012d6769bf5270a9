"""``io.gltf``: mesh sequences as one animated .glb (morph targets + weights animation), and the CLI's ``--glb``.

Every .glb a test writes under its ``tmp_path`` is checked by the Khronos glTF validator (``tests/gltf_validate.mjs``,
node package ``gltf-validator`` installed by ``npm ci`` / ``make test``): zero errors, and zero warnings where the
test asks. Without node or the package these tests fail, never skip.
"""

from __future__ import annotations

import json
import shutil
import struct
from pathlib import Path

import numpy as np
import pytest

from _gltf import _run_validator, validate
from lieshape import shapes
from lieshape.cli.main import main
from lieshape.errors import LieshapeError
from lieshape.io.frames import glb_times, write_frames
from lieshape.io.gltf import read_glb, read_glb_frames, write_glb
from lieshape.io.meshes import read_mesh, write_mesh
from lieshape.io.up_axis import rotate, rotation

EPS = np.finfo(np.float32).eps


def clean(report):
    return report["numErrors"] == 0 and report["numWarnings"] == 0


@pytest.fixture
def twist_frames():
    V, F = shapes.bar(segments=(12, 2, 2))
    return [shapes.twist(V, a) for a in np.linspace(0.0, np.pi, 6)], F


def test_round_trip_triangles_to_float32_precision(tmp_path, twist_frames):
    frames, F = twist_frames
    times = [0.0, 0.1, 0.25, 0.5, 0.75, 2.0]
    path = write_glb(tmp_path / "twist.glb", frames, F, times, name="twist")
    back = read_glb(path)
    assert len(back.frames) == len(frames)
    np.testing.assert_array_equal(back.faces, F)
    np.testing.assert_array_equal(back.times, np.float32(times))
    np.testing.assert_array_equal(back.frames[0], frames[0].astype(np.float32))
    scale = np.abs(np.array(frames)).max()
    for got, want in zip(back.frames, frames, strict=True):
        assert np.abs(got - want).max() <= 2 * EPS * scale
    assert all(np.array_equal(a, b) for a, b in zip(read_glb_frames(path), back.frames, strict=True))
    [report] = validate(path)
    assert clean(report), report


def test_document_layout_morph_targets_and_one_hot_weights(tmp_path, twist_frames):
    frames, F = twist_frames
    path = write_glb(tmp_path / "a.glb", frames, F, fps=12)
    doc = _glb_json(path)
    prim = doc["meshes"][0]["primitives"][0]
    assert len(prim["targets"]) == len(frames) - 1 and all(set(t) == {"POSITION", "NORMAL"} for t in prim["targets"])
    assert doc["meshes"][0]["extras"]["targetNames"][0] == "frame_0001"
    for t in prim["targets"]:
        acc = doc["accessors"][t["POSITION"]]
        assert acc["componentType"] == 5126 and "min" in acc and "max" in acc
    [anim] = doc["animations"]
    assert anim["samplers"][0]["interpolation"] == "LINEAR" and anim["channels"][0]["target"]["path"] == "weights"
    assert len(doc["buffers"]) == 1
    np.testing.assert_allclose(read_glb(path).times, np.arange(6) / 12, rtol=1e-6)


def test_step_without_normals_single_frame_and_default_24_fps(tmp_path, twist_frames):
    frames, F = twist_frames
    step = write_glb(tmp_path / "step.glb", frames, F, interpolation="STEP", normals=False)
    doc = _glb_json(step)
    assert doc["animations"][0]["samplers"][0]["interpolation"] == "STEP"
    assert "NORMAL" not in doc["meshes"][0]["primitives"][0]["attributes"]
    np.testing.assert_allclose(read_glb(step).times, np.arange(6) / 24, rtol=1e-6)
    still = write_glb(tmp_path / "still.glb", frames[:1], F)
    assert "animations" not in _glb_json(still) and read_glb(still).times is None
    assert len(read_glb_frames(still)) == 1
    assert all(clean(r) for r in validate(step, still))


def test_tets_are_written_as_their_boundary(tmp_path):
    V, T = shapes.tet_bar(segments=(6, 2, 2))
    frames = [V, shapes.bend(V, np.pi / 3), shapes.bend(V, np.pi / 2)]
    back = read_glb(write_glb(tmp_path / "tets.glb", frames, T))
    B = shapes.boundary_faces(T)
    used = np.unique(B)
    assert len(used) < len(V)  # the interior vertices are left out
    np.testing.assert_array_equal(used[back.faces], B)
    for got, want in zip(back.frames, frames, strict=True):
        assert np.abs(got - want[used]).max() <= 2 * EPS * np.abs(want).max()


def test_large_mesh_uses_uint32_indices(tmp_path):
    k = 260  # 261 x 261 grid: 68121 vertices > 65535
    x, y = np.meshgrid(np.linspace(0, 1, k + 1), np.linspace(0, 1, k + 1), indexing="ij")
    V = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1)
    i = (np.arange(k)[:, None] * (k + 1) + np.arange(k)[None, :]).ravel()
    F = np.concatenate([np.stack([i, i + k + 1, i + 1], 1), np.stack([i + 1, i + k + 1, i + k + 2], 1)])
    frames = [V, V + [0, 0, 0.1] * np.sin(3 * V[:, :1])]
    path = write_glb(tmp_path / "grid.glb", frames, F)
    doc = _glb_json(path)
    assert doc["accessors"][doc["meshes"][0]["primitives"][0]["indices"]]["componentType"] == 5125
    np.testing.assert_array_equal(read_glb(path).faces, F)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"frames": []}, "no frames"),
        ({"frames": "two"}, "frame 0"),
        ({"frames": "short"}, "differs from frame 0"),
        ({"frames": "nan"}, "not finite"),
        ({"F": np.zeros((0, 3), int)}, "F must be"),
        ({"F": "float"}, "F must be"),
        ({"F": "out"}, "out of range"),
        ({"times": [0, 1, 1, 2, 3, 4]}, "strictly increasing"),
        ({"times": [-1, 1, 2, 3, 4, 5]}, ">= 0"),
        ({"times": [0, 1]}, "2 times for 6 frames"),
        ({"times": [0, 1, 2, 3, 4, np.nan]}, "finite"),
        ({"times": [0, 1, 2, 3, 4, 4 + 1e-9]}, "float32"),
        ({"fps": 0}, "fps"),
        ({"fps": 10, "times": [0, 1, 2, 3, 4, 5]}, "not both"),
        ({"interpolation": "CUBICSPLINE"}, "interpolation"),
        ({"path": "out.gltf"}, "must end in .glb"),
    ],
)
def test_bad_input_is_a_clear_error_and_leaves_no_file(tmp_path, twist_frames, kwargs, message):
    frames, F = twist_frames
    (tmp_path / "keep.glb").write_bytes(b"old")
    args = {"path": tmp_path / "keep.glb", "frames": frames, "F": F, **kwargs}
    if isinstance(args["path"], str):
        args["path"] = tmp_path / args["path"]
    nan = frames[3].copy()
    nan[7] = np.nan
    special = {"two": [np.zeros((4, 2))], "short": frames[:2] + [frames[2][:-1]], "nan": frames[:3] + [nan]}
    if isinstance(args["frames"], str):
        args["frames"] = special[args["frames"]]
    if isinstance(args["F"], str):
        args["F"] = {"float": F.astype(float), "out": np.vstack([F, [[0, 1, len(frames[0])]]])}[args["F"]]
    path, fr, faces = args.pop("path"), args.pop("frames"), args.pop("F")
    with pytest.raises(LieshapeError, match=message.replace("(", r"\(")):
        write_glb(path, fr, faces, **args)
    assert (tmp_path / "keep.glb").read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.glb"]
    (tmp_path / "keep.glb").unlink()  # not a glb: not for the validator


def test_read_glb_errors(tmp_path):
    with pytest.raises(LieshapeError, match="no such file"):
        read_glb(tmp_path / "missing.glb")
    (tmp_path / "junk.bin").write_bytes(b"not a glb at all")
    with pytest.raises(LieshapeError, match="not a readable .glb"):
        read_glb(tmp_path / "junk.bin")


def test_the_validator_reports_errors(tmp_path, twist_frames):
    """The check can fail: a wrong POSITION max and a non-glb file are errors, exit status 1."""
    frames, F = twist_frames
    good = write_glb(tmp_path / "good.glb", frames, F)
    doc = _glb_json(good)
    doc["accessors"][0]["max"][0] += 1.0
    broken = tmp_path / "broken.bin"  # not *.glb: the autouse check must not see it
    _replace_json(good, broken, doc)
    (tmp_path / "junk.bin").write_bytes(b"glTF but not really")
    validate(good)  # needs node + gltf-validator (fails with `npm ci` advice when missing)
    proc = _run_validator(shutil.which("node"), [broken, tmp_path / "junk.bin"])
    assert proc.returncode == 1, proc.stdout + proc.stderr
    bad, junk = (json.loads(line) for line in proc.stdout.splitlines())
    assert bad["numErrors"] >= 1 and any("ACCESSOR_MAX_MISMATCH" in m for m in bad["messages"]), bad
    assert junk["numErrors"] >= 1, junk


def test_write_frames_glb_times_and_all_or_nothing(tmp_path, twist_frames, monkeypatch):
    frames, F = twist_frames
    assert glb_times([{"t": 0.0}, {"t": 0.5}, {"t": 2.0}]).tolist() == [0.0, 0.5, 2.0]
    for entries in ([{"t": 1.0}, {"t": 0.0}, {"t": 0.5}], [{"t": -0.5}, {"t": 0.0}, {"t": 1.0}], [{}, {}, {}],
                    [{"t": 1.0}, {"t": 1.0 + 1e-9}, {"t": 2.0}]):  # fmt: skip
        np.testing.assert_allclose(glb_times(entries), [0.0, 1 / 24, 2 / 24])
    entries = [{"t": float(t)} for t in np.linspace(0, 1, len(frames))]
    out = tmp_path / "out"
    paths = write_frames(out, entries, lambda e: frames[entries.index(e)], F, ".obj", glb=tmp_path / "seq.glb")
    back = read_glb(tmp_path / "seq.glb")
    np.testing.assert_allclose(back.times, np.linspace(0, 1, len(frames)), rtol=1e-6)
    for p, got in zip(paths, back.frames, strict=True):
        assert np.abs(read_mesh(p)[0] - got).max() <= 1e-5
    before = sorted(x.name for x in out.iterdir())
    with pytest.raises(LieshapeError, match=".glb"):
        write_frames(tmp_path / "other", entries, lambda e: frames[0], F, ".obj", glb=tmp_path / "seq.gltf")
    assert not (tmp_path / "other").exists()

    def refuse(*args, **kwargs):
        raise LieshapeError("glb refused")

    monkeypatch.setattr("lieshape.io.gltf.write_glb", refuse)
    with pytest.raises(LieshapeError, match="glb refused"):
        write_frames(out, entries, lambda e: frames[-1], F, ".ply", glb=tmp_path / "seq2.glb")
    assert sorted(x.name for x in out.iterdir()) == before  # the frames are not replaced
    assert sorted(x.name for x in tmp_path.iterdir()) == ["out", "seq.glb"]  # no temporary folder left


def test_cli_interpolate_and_morph_glb(twisted_bar):
    d, V, F = twisted_bar
    glb = d / "interp.glb"
    args = ["interpolate", str(d / "a.obj"), str(d / "b.obj"), "--t", "0", "0.5", "1", "-o", str(d / "i")]
    assert main(args + ["--glb", str(glb)]) == 0
    back = read_glb(glb)
    np.testing.assert_allclose(back.times, [0, 0.5, 1])
    for k, got in enumerate(back.frames):
        assert np.abs(read_mesh(d / "i" / f"frame_{k:04d}.obj")[0] - got).max() <= 1e-5
    # t not increasing: uniform 24 fps
    args = ["interpolate", str(d / "a.obj"), str(d / "b.obj"), "--t", "1", "0", "-o", str(d / "j"), "--glb"]
    assert main(args + [str(d / "rev.glb")]) == 0
    np.testing.assert_allclose(read_glb(d / "rev.glb").times, [0, 1 / 24], rtol=1e-6)
    args = ["morph", str(d / "a.obj"), str(d / "b.obj"), "--mix", "1", "--frames", "3", "-o", str(d / "m")]
    assert main(args + ["--glb", str(d / "morph.glb")]) == 0
    assert len(read_glb_frames(d / "morph.glb")) == 3
    assert main(args + ["--glb", str(d / "morph.gltf")]) == 2  # one-line error, nothing written
    assert not (d / "morph.gltf").exists()
    assert all(clean(r) for r in validate(glb, d / "rev.glb", d / "morph.glb"))


def test_cli_interpolate_tets_glb(tmp_path):
    V, T = shapes.tet_bar(segments=(6, 2, 2))
    write_mesh(tmp_path / "a.vtu", V, T)
    write_mesh(tmp_path / "b.vtu", shapes.bend(V, np.pi / 2), T)
    args = ["interpolate", str(tmp_path / "a.vtu"), str(tmp_path / "b.vtu"), "--frames", "3", "-o", str(tmp_path / "o")]
    assert main(args + ["--glb", str(tmp_path / "tets.glb")]) == 0
    back = read_glb(tmp_path / "tets.glb")
    assert len(back.frames) == 3 and len(back.faces) == len(shapes.boundary_faces(T))


def test_cli_deform_glb_with_and_without_frames(tmp_path):
    V, F = shapes.bar(segments=(8, 2, 2))
    write_mesh(tmp_path / "bar.obj", V, F)
    z = V[F].mean(axis=1)[:, 2]
    spec = {"handles": [{"faces": np.flatnonzero(z < 0.05).tolist(), "fixed": True},
                        {"faces": np.flatnonzero(z > 3.95).tolist(),
                         "rotate": {"axis": [0, 0, 1], "angle_deg": 90}}]}  # fmt: skip
    (tmp_path / "h.json").write_text(json.dumps(spec))
    base = ["deform", str(tmp_path / "bar.obj"), "--handles", str(tmp_path / "h.json"), "--weights", "biharmonic"]
    assert main(base + ["-o", str(tmp_path / "out.obj"), "--glb", str(tmp_path / "one.glb")]) == 0
    one = read_glb(tmp_path / "one.glb")
    np.testing.assert_allclose(one.times, [0, 1])
    assert np.abs(one.frames[0] - V).max() <= 1e-5
    assert np.abs(one.frames[1] - read_mesh(tmp_path / "out.obj")[0]).max() <= 1e-5
    assert main(base + ["--frames", "3", "-o", str(tmp_path / "f"), "--glb", str(tmp_path / "frames.glb")]) == 0
    back = read_glb(tmp_path / "frames.glb")
    np.testing.assert_allclose(back.times, [0, 0.5, 1])
    assert np.abs(back.frames[2] - read_mesh(tmp_path / "f" / "frame_0002.obj")[0]).max() <= 1e-5
    assert main(base + ["-o", str(tmp_path / "x.obj"), "--glb", str(tmp_path / "x.txt")]) == 2
    assert not (tmp_path / "x.obj").exists()
    assert all(clean(r) for r in validate(tmp_path / "one.glb", tmp_path / "frames.glb"))


def test_written_y_up_for_any_importer(tmp_path, twist_frames):
    """glTF is y up: z-up frames are written turned by (x, y, z) -> (x, z, -y). An importer that takes the file's
    coordinates as they are (trimesh) sees the bar standing along +y; read back with the y-up convention applied
    (Blender's import: (x, y, z) -> (x, -z, y)) every frame equals the source."""
    trimesh = pytest.importorskip("trimesh")
    frames, F = twist_frames
    path = write_glb(tmp_path / "bar.glb", frames, F)  # up="+z": lieshape's own meshes
    R = rotation("+z", "+y")
    raw = trimesh.load(path, force="mesh", process=False)
    assert np.abs(np.asarray(raw.vertices) - frames[0] @ R.T).max() <= 2 * EPS * 4
    extent = np.ptp(np.asarray(raw.vertices), axis=0)
    assert extent[1] == pytest.approx(4.0) and extent[1] > 5 * max(extent[0], extent[2])  # standing along +y
    file_coords = read_glb(path, up="+y").frames
    blender = np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])  # Blender's glTF import: y up -> z up
    for got, want in zip(file_coords, frames, strict=True):
        assert np.abs(got @ blender.T - want).max() <= 2 * EPS * 4
    for got, want in zip(read_glb(path).frames, frames, strict=True):
        assert np.abs(got - want).max() <= 2 * EPS * 4
    ypath = write_glb(tmp_path / "ybar.glb", [X @ R.T for X in frames], F, up="+y")  # y-up data: as it is
    assert all(np.array_equal(a, b) for a, b in zip(read_glb(ypath, up="+y").frames, file_coords, strict=True))
    assert all(clean(r) for r in validate(path, ypath))


@pytest.mark.parametrize("up", ["+z", "+y", "-y"])
def test_cli_glb_follows_the_guessed_up_axis(tmp_path, capsys, up):
    """The bar written with up axis ``up`` and exported with no --up: guessed, said in one line, and the .glb
    stands along glTF's +y (the -y bar: its own turn, the bar being symmetric)."""
    V, F = shapes.bar(segments=(10, 2, 2))
    Vu = rotate(V, "+z", up)
    write_mesh(tmp_path / "a.obj", Vu, F)
    write_mesh(tmp_path / "b.obj", rotate(shapes.twist(V, np.pi / 2), "+z", up), F)
    args = ["interpolate", str(tmp_path / "a.obj"), str(tmp_path / "b.obj"), "--t", "0", "1", "-o"]
    assert main(args + [str(tmp_path / "o"), "--glb", str(tmp_path / "a.glb")]) == 0
    guessed = "+y" if up == "-y" else up
    err = capsys.readouterr().err
    assert err.startswith(f"lieshape: up axis {guessed} (guessed") and err.count("\n") == 1, err
    raw = read_glb(tmp_path / "a.glb", up="+y").frames[0]
    np.testing.assert_allclose(raw, rotate(Vu, guessed, "+y"), atol=1e-5)
    assert np.ptp(raw, axis=0)[1] == pytest.approx(4.0, abs=1e-5)


def _glb_json(path) -> dict:
    data = Path(path).read_bytes()
    (n,) = struct.unpack("<I", data[12:16])
    return json.loads(data[20 : 20 + n])


def _replace_json(src, dst, doc) -> None:
    data = Path(src).read_bytes()
    (n,) = struct.unpack("<I", data[12:16])
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    rest = data[20 + n :]
    Path(dst).write_bytes(
        struct.pack("<III", 0x46546C67, 2, 20 + len(text) + len(rest))
        + struct.pack("<II", len(text), 0x4E4F534A)
        + text
        + rest
    )
