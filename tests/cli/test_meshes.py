"""``lieshape interpolate`` and ``lieshape morph``: the folder layout, formats, errors, atomicity."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lieshape import shapes
from lieshape.cli.main import main
from lieshape.io.meshes import read_mesh, write_mesh


def test_interpolate_writes_frames_in_t_order_with_frames_json(twisted_bar):
    d, V, F = twisted_bar
    out = d / "out"
    assert main(["interpolate", str(d / "a.obj"), str(d / "b.obj"), "--t", "1", "0", "0.5", "-o", str(out)]) == 0
    listing = json.loads((out / "frames.json").read_text())
    assert [f["t"] for f in listing["frames"]] == [1.0, 0.0, 0.5]
    assert [f["file"] for f in listing["frames"]] == ["frame_0000.obj", "frame_0001.obj", "frame_0002.obj"]
    V1, F1 = read_mesh(out / "frame_0000.obj")
    np.testing.assert_array_equal(F1, F)
    diag = np.linalg.norm(V.max(0) - V.min(0))
    assert np.abs(V1 - shapes.twist(V, np.pi)).max() <= 1e-9 * diag
    assert np.abs(read_mesh(out / "frame_0001.obj")[0] - V).max() <= 1e-9 * diag
    mid = read_mesh(out / "frame_0002.obj")[0]
    assert np.linalg.norm(mid - shapes.twist(V, np.pi / 2), axis=1).max() <= 0.01 * diag


@pytest.mark.parametrize("method", ["lie-winding", "lie", "lie-unwrap", "linear"])
def test_frames_and_range_and_format(twisted_bar, method):
    d, V, F = twisted_bar
    out = d / method
    args = ["interpolate", str(d / "a.obj"), str(d / "b.obj"), "--frames", "4", "--range", "-0.5", "1.5"]
    assert main(args + ["--method", method, "--format", "ply", "-o", str(out)]) == 0
    listing = json.loads((out / "frames.json").read_text())["frames"]
    np.testing.assert_allclose([f["t"] for f in listing], np.linspace(-0.5, 1.5, 4))
    assert all((out / f["file"]).suffix == ".ply" for f in listing)


def test_lie_winding_refuses_least_squares_in_one_line(twisted_bar, capsys):
    d, _, _ = twisted_bar
    args = ["interpolate", str(d / "a.obj"), str(d / "b.obj"), "--t", "0.5", "--reconstruct", "ls", "-o", str(d / "o")]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "poisson only" in err
    assert not (d / "o").exists()


def test_tet_meshes_in_tet_meshes_out(tmp_path):
    V, T = shapes.tet_bar(segments=(8, 2, 2))
    write_mesh(tmp_path / "a.vtu", V, T)
    write_mesh(tmp_path / "b.vtu", shapes.bend(V, np.pi / 2), T)
    out = tmp_path / "out"
    assert main(["interpolate", str(tmp_path / "a.vtu"), str(tmp_path / "b.vtu"), "--t", "0.5", "-o", str(out)]) == 0
    V1, T1 = read_mesh(out / "frame_0000.vtu")
    np.testing.assert_array_equal(T1, T)
    assert main(["interpolate", str(tmp_path / "a.vtu"), str(tmp_path / "b.vtu"), "--t", "0.5", "--format", "obj",
                 "-o", str(out)]) == 2  # fmt: skip


def test_morph_two_targets(tmp_path, capsys):
    V, F = shapes.cylinder(rings=10, sectors=12)
    write_mesh(tmp_path / "base.obj", V, F)
    write_mesh(tmp_path / "a.obj", shapes.twist(V, np.pi / 3), F)
    write_mesh(tmp_path / "b.obj", V * [1.0, 1.0, 1.5], F)
    out = tmp_path / "out"
    args = ["morph", str(tmp_path / "base.obj"), str(tmp_path / "a.obj"), str(tmp_path / "b.obj")]
    assert main(args + ["--mix", "0", "1", "--t", "1", "-o", str(out)]) == 0
    np.testing.assert_allclose(read_mesh(out / "frame_0000.obj")[0], V * [1.0, 1.0, 1.5], atol=1e-9)
    assert json.loads((out / "frames.json").read_text())["mix"] == [0.0, 1.0]
    assert capsys.readouterr().err == ""
    assert main(args + ["--mix", "1", "-o", str(out)]) == 2
    assert "2 targets" in capsys.readouterr().err


def test_morph_weights_is_the_old_spelling_of_mix(tmp_path, capsys):
    """``morph --weights`` still works, with one deprecation line; the result equals ``--mix``'s."""
    V, F = shapes.cylinder(rings=10, sectors=12)
    write_mesh(tmp_path / "base.obj", V, F)
    write_mesh(tmp_path / "a.obj", shapes.twist(V, np.pi / 3), F)
    args = ["morph", str(tmp_path / "base.obj"), str(tmp_path / "a.obj"), "--t", "0.5"]
    assert main(args + ["--mix", "0.5", "-o", str(tmp_path / "new")]) == 0
    capsys.readouterr()
    assert main(args + ["--weights", "0.5", "-o", str(tmp_path / "old")]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--weights is deprecated" in err[0] and "--mix 0.5" in err[0]
    np.testing.assert_array_equal(read_mesh(tmp_path / "old" / "frame_0000.obj")[0],
                                  read_mesh(tmp_path / "new" / "frame_0000.obj")[0])  # fmt: skip
    for extra, needle in (([], "--mix: give one number per target"), (["--mix", "1", "--weights", "1"], "only")):
        assert main(args + extra + ["-o", str(tmp_path / "bad")]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and needle in err
    assert not (tmp_path / "bad").exists()


def test_bad_inputs_one_line_exit_2_and_nothing_written(twisted_bar, capsys):
    d, V, F = twisted_bar
    write_mesh(d / "other.obj", *shapes.cylinder(rings=4, sectors=6))
    out = d / "out"
    for args, needle in [
        ([str(d / "a.obj"), str(d / "missing.obj")], "missing.obj"),
        ([str(d / "a.obj"), str(d / "other.obj")], "other.obj"),
    ]:
        assert main(["interpolate", *args, "--t", "0.5", "-o", str(out)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and needle in err[0] and "Traceback" not in err[0]
        assert not out.exists()
    assert not [p for p in d.iterdir() if p.name.startswith(".out")]  # no temporary folder left behind


def test_up_option_spellings_and_deprecated_ones(twisted_bar, capsys):
    """--up +z / --up=-y are quiet; a bare axis (render's old spelling) and --preview-up work with a one-line note;
    a bad axis is one error line, exit 2, nothing written."""
    d, _, _ = twisted_bar
    args = ["interpolate", str(d / "a.obj"), str(d / "b.obj"), "--t", "0", "1", "--glb", str(d / "a.glb"), "-o"]
    assert main(args + [str(d / "o1"), "--up", "+z"]) == 0
    assert capsys.readouterr().err == ""
    assert main(args + [str(d / "o2"), "--up=-y"]) == 0
    assert capsys.readouterr().err == ""
    assert main(args + [str(d / "o3"), "--up", "z"]) == 0
    assert capsys.readouterr().err == "lieshape: note: --up z is deprecated: write --up +z\n"
    assert main(args + [str(d / "o4"), "--preview-up", "y"]) == 0
    assert capsys.readouterr().err == "lieshape: note: --preview-up is deprecated: write --up +y\n"
    assert main(args + [str(d / "o5"), "--up", "up"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("lieshape: error: --up: expected an up axis") and err.count("\n") == 1
    assert not (d / "o5").exists()


def test_interpolate_through_keyframes_is_the_spline(tmp_path):
    from lieshape.meshes.spline import MeshSpline

    V, F = shapes.bar(segments=(8, 2, 2))
    times, angles = [0.0, 0.5, 2.0], [0.0, 0.8, 2.5]
    names = []
    for i, a in enumerate(angles):
        names.append(str(tmp_path / f"k{i}.obj"))
        write_mesh(names[-1], shapes.twist(V, a), F)
    keys = [read_mesh(n)[0] for n in names]  # as the files hold them
    out = tmp_path / "out"
    args = ["interpolate", *names, "--times", *map(str, times), "--frames", "5", "-o", str(out)]
    assert main(args) == 0
    listing = json.loads((out / "frames.json").read_text())
    np.testing.assert_allclose([f["t"] for f in listing["frames"]], np.linspace(0.0, 2.0, 5))
    spline = MeshSpline(keys, F, times)
    diag = np.linalg.norm(np.ptp(V, axis=0))
    for f in listing["frames"]:
        np.testing.assert_allclose(read_mesh(out / f["file"])[0], spline(f["t"]), atol=1e-6 * diag)
    assert main(args[:-2] + ["--method", "linear", "-o", str(tmp_path / "bad")]) == 2
    assert main(args[:4] + ["--times", "0", "1", "--t", "0.5", "-o", str(tmp_path / "bad2")]) == 2  # 2 times, 3 keys


def test_two_keyframes_with_times_rescale_the_pair(twisted_bar):
    d, V, F = twisted_bar
    base = ["interpolate", str(d / "a.obj"), str(d / "b.obj")]
    assert main(base + ["--t", "0.25", "-o", str(d / "plain")]) == 0
    assert main(base + ["--times", "2", "6", "--t", "3", "-o", str(d / "timed")]) == 0
    plain = read_mesh(d / "plain" / "frame_0000.obj")[0]
    np.testing.assert_allclose(read_mesh(d / "timed" / "frame_0000.obj")[0], plain, atol=1e-9)


def _exit_code(argv) -> int:
    """main's exit code, also where argparse refuses an option (it exits with 2 after its one line)."""
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code or 0)


@pytest.mark.parametrize("method", ["lie", "lie-unwrap", "lie-bodies", "lie-segmented", "lie-winding"])
def test_extreme_t_finite_frames_or_one_line_exit_3(twisted_bar, method, capsys):
    """issue 15: t = 1000 gave every vertex NaN (lie) or a LinAlgError (lie-segmented), t = 1e6 a numba
    ZeroDivisionError. Now: finite frames where the path is representable (the library raises
    UnrepresentableError, exit 3, where it is not: tests/meshes); t beyond the option's range |t| <= 1e4 or NaN:
    one line, exit 2, nothing written."""
    d, V, F = twisted_bar
    out = d / f"out-{method}"
    args = ["interpolate", str(d / "a.obj"), str(d / "b.obj"), "--method", method, "-o", str(out)]
    assert main(args + ["--t", "1000"]) == 0
    X = read_mesh(out / "frame_0000.obj")[0]
    assert np.isfinite(X).all() and np.ptp(X, axis=0).max() > 0.1
    capsys.readouterr()
    for t, code in (("1e308", 2), ("nan", 2), ("inf", 2)):
        rc = _exit_code(args[:-1] + [str(d / f"bad-{method}"), "--t", t])
        err = capsys.readouterr().err.strip().splitlines()
        assert rc == code, t
        assert len(err) == 1 and err[0].startswith("lieshape: error:"), err
        assert not (d / f"bad-{method}").exists()


def test_morph_extreme_weights_one_line(tmp_path, capsys):
    V, F = shapes.bar(segments=(8, 2, 2))
    write_mesh(tmp_path / "base.obj", V, F)
    write_mesh(tmp_path / "a.obj", shapes.twist(V * [1.0, 1.3, 0.7], 1.2), F)
    args = ["morph", str(tmp_path / "base.obj"), str(tmp_path / "a.obj"), "-o", str(tmp_path / "out")]
    for w, code in (("nan", 2), ("inf", 2), ("1e308", 2)):
        assert _exit_code(args + ["--mix", w]) == code, w
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("lieshape: error:"), err
        assert not (tmp_path / "out").exists()
    assert main(args + ["--mix", "1", "--t", "1000"]) == 0
    assert np.isfinite(read_mesh(tmp_path / "out" / "frame_0000.obj")[0]).all()
