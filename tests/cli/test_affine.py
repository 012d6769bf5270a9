"""The CLI contract: shapes and files out, one-line errors with exit code 2, atomic outputs."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from lieshape.affine import interpolate_maps
from lieshape.affine.sampling import random_affine_maps
from lieshape.cli.main import main


def _rotz(deg):
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    return T


def _one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith("lieshape: error: ")
    assert "Traceback" not in err[0]
    return err[0]


@pytest.fixture
def maps(tmp_path):
    T = random_affine_maps(np.random.default_rng(3), 5)
    path = tmp_path / "maps.npy"
    np.save(path, T)
    return T, path


def test_interpolate_from_identity_npy(maps, tmp_path):
    T, path = maps
    out = tmp_path / "out.npy"
    assert main(["affine", "interpolate", str(path), "--t", "0", "0.5", "1", "-o", str(out)]) == 0
    got = np.load(out)
    assert got.shape == (3, 5, 4, 4)
    np.testing.assert_allclose(got[0], np.broadcast_to(np.eye(4), (5, 4, 4)), atol=1e-12)
    np.testing.assert_allclose(got[2], T, atol=1e-11)
    np.testing.assert_allclose(got, interpolate_maps(T, [0, 0.5, 1])[0], atol=1e-12)


def test_interpolate_single_map_json_pairwise(tmp_path):
    A, B = _rotz(10), _rotz(70)
    (tmp_path / "a.json").write_text(json.dumps(A.tolist()))
    (tmp_path / "b.json").write_text(json.dumps(B.tolist()))
    out = tmp_path / "out.json"
    rc = main(["affine", "interpolate", str(tmp_path / "a.json"), "--to", str(tmp_path / "b.json"),
               "--t", "0.5", "-o", str(out)])  # fmt: skip
    assert rc == 0
    got = np.array(json.loads(out.read_text()))
    assert got.shape == (1, 1, 4, 4)
    np.testing.assert_allclose(got[0, 0], _rotz(40), atol=1e-12)


def test_method_that_cannot_interpolate_gives_nan_and_one_warning(tmp_path, capsys):
    bad = _rotz(170)
    bad[:3, :3] = bad[:3, :3] @ np.array([[1, -3.0, 0], [0, 1, 0], [0, 0, 1]])  # negative real eigenvalues
    stack = np.stack([_rotz(30), bad])
    np.save(tmp_path / "m.npy", stack)
    out = tmp_path / "o.npy"
    assert (
        main(
            [
                "affine",
                "interpolate",
                str(tmp_path / "m.npy"),
                "--t",
                "0.5",
                "--method",
                "sam",
                "-o",
                str(out),
            ]
        )
        == 0
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "1 of 2" in err[0] and "warning" in err[0]
    got = np.load(out)
    assert np.isnan(got[:, 1]).all() and np.isfinite(got[:, 0]).all()
    # the lie method interpolates it
    assert main(["affine", "interpolate", str(tmp_path / "m.npy"), "--t", "0.5", "-o", str(out)]) == 0
    assert np.isfinite(np.load(out)).all()


@pytest.mark.parametrize(
    "content, needle",
    [
        (np.zeros((3, 3)), "shape"),
        (np.diag([-1.0, 1, 1, 1]), "orientation"),
        (np.full((4, 4), np.nan), "NaN"),
    ],
)
def test_bad_maps_one_line_exit_2_no_output(tmp_path, capsys, content, needle):
    path = tmp_path / "bad.npy"
    np.save(path, content)
    out = tmp_path / "out.npy"
    assert main(["affine", "interpolate", str(path), "--t", "0.5", "-o", str(out)]) == 2
    line = _one_error_line(capsys)
    assert str(path) in line and needle in line
    assert not out.exists()
    assert list(tmp_path.iterdir()) == [path]  # no temporary file left behind


def test_unreadable_and_missing_files(tmp_path, capsys):
    junk = tmp_path / "junk.npy"
    junk.write_bytes(b"not a numpy file")
    assert main(["affine", "interpolate", str(junk), "--t", "0.5", "-o", str(tmp_path / "o.npy")]) == 2
    assert str(junk) in _one_error_line(capsys)
    missing = tmp_path / "missing.json"
    assert main(["affine", "interpolate", str(missing), "--t", "0.5", "-o", str(tmp_path / "o.npy")]) == 2
    assert "no such file" in _one_error_line(capsys)
    bad_json = tmp_path / "b.json"
    bad_json.write_text("{oops")
    assert main(["affine", "interpolate", str(bad_json), "--t", "0.5", "-o", str(tmp_path / "o.npy")]) == 2
    assert str(bad_json) in _one_error_line(capsys)


def test_argparse_errors_are_one_line_exit_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["affine", "interpolate"])
    assert exc.value.code == 2
    _one_error_line(capsys)


def test_tets_and_triangles(tmp_path, capsys):
    P = np.array([[[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1.0]]] * 2)
    Q = P * 2 + 1
    np.save(tmp_path / "p.npy", P)
    np.save(tmp_path / "q.npy", Q)
    out = tmp_path / "o.npy"
    assert (
        main(
            [
                "affine",
                "tets",
                str(tmp_path / "p.npy"),
                str(tmp_path / "q.npy"),
                "--t",
                "0",
                "1",
                "-o",
                str(out),
            ]
        )
        == 0
    )
    got = np.load(out)
    assert got.shape == (2, 2, 4, 3)
    np.testing.assert_allclose(got[0], P, atol=1e-12)
    np.testing.assert_allclose(got[1], Q, atol=1e-12)
    np.save(tmp_path / "pt.npy", P[:, :3])
    np.save(tmp_path / "qt.npy", Q[:, :3])
    assert main(["affine", "tets", str(tmp_path / "pt.npy"), str(tmp_path / "qt.npy"), "--t", "1", "-o", str(out)]) == 0
    np.testing.assert_allclose(np.load(out)[0], Q[:, :3], atol=1e-12)
    flat = P.copy()
    flat[1, 3] = [0.5, 0.5, 0.0]  # zero volume
    np.save(tmp_path / "flat.npy", flat)
    assert (
        main(
            [
                "affine",
                "tets",
                str(tmp_path / "flat.npy"),
                str(tmp_path / "q.npy"),
                "--t",
                "1",
                "-o",
                str(out),
            ]
        )
        == 2
    )
    line = _one_error_line(capsys)
    assert "flat.npy" in line and "1 of 2" in line and "[1]" in line


def test_spline_hits_keyframes(tmp_path):
    K = np.stack([_rotz(a) for a in (0, 60, 150, 200)])
    K[:, :3, 3] = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 2, 1]]
    np.save(tmp_path / "k.npy", K)
    out = tmp_path / "o.npy"
    assert main(["affine", "spline", str(tmp_path / "k.npy"), "--samples", "7", "-o", str(out)]) == 0
    got = np.load(out)
    assert got.shape == (7, 4, 4)
    np.testing.assert_allclose(got[[0, 2, 4, 6]], K, atol=1e-12)


def test_bench_json(capsys):
    assert main(["bench", "affine", "--json", "--n", "20000"]) == 0
    figures = json.loads(capsys.readouterr().out)
    assert figures["maps"] == 20000
    assert figures["lie_maps_per_s"] > 0 and figures["scipy_loop_maps_per_s"] > 0


def test_console_script_exit_code(tmp_path):
    bad = tmp_path / "bad.npy"
    np.save(bad, np.zeros((2, 3)))
    proc = subprocess.run(
        [sys.executable, "-m", "lieshape.cli.main", "affine", "interpolate", str(bad), "--t", "1", "-o",
         str(tmp_path / "o.npy")],
        capture_output=True, text=True,
    )  # fmt: skip
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr


def test_outputs_get_the_usual_permissions(tmp_path):
    import os
    import stat

    np.save(tmp_path / "m.npy", np.eye(4))
    out = tmp_path / "o.npy"
    assert main(["affine", "interpolate", str(tmp_path / "m.npy"), "--t", "0.5", "-o", str(out)]) == 0
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(out.stat().st_mode) == 0o666 & ~mask


@pytest.mark.parametrize("command", ["interpolate", "tets"])
def test_lie_at_unrepresentable_t_is_one_line_exit_3_no_output(tmp_path, capsys, command):
    """issue 15: `affine tets --t 1e308` and `affine interpolate --t 1e308` wrote NaN with exit 0 (the warning
    blamed negative eigenvalues). Now the lie method's unrepresentable paths are an error; t = 1000 stays fine."""
    rng = np.random.default_rng(3)
    out = tmp_path / "o.npy"
    if command == "interpolate":
        T = np.tile(np.eye(4), (3, 1, 1))
        T[:, :3, :3] = np.diag([2.0, 1.0, 0.5])
        np.save(tmp_path / "T.npy", T)
        args = ["affine", "interpolate", str(tmp_path / "T.npy")]
    else:
        P = rng.normal(size=(4, 4, 3))
        e = P[:, 1:] - P[:, :1]
        neg = np.einsum("ni,ni->n", np.cross(e[:, 0], e[:, 1]), e[:, 2]) < 0
        P[neg] = P[neg][:, [0, 2, 1, 3]]
        np.save(tmp_path / "P.npy", P)
        np.save(tmp_path / "Q.npy", 1.5 * P)
        args = ["affine", "tets", str(tmp_path / "P.npy"), str(tmp_path / "Q.npy")]
    assert main(args + ["--t=1e4", "-o", str(out)]) == 3  # in the option's range |t| <= 1e4, not representable
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("lieshape: error:") and "not representable" in err[0]
    assert not out.exists()
    with pytest.raises(SystemExit) as exc:  # beyond the option's range: argparse's one line, exit 2
        main(args + ["--t=1e308", "-o", str(out)])
    assert exc.value.code == 2 and "--t" in capsys.readouterr().err
    assert not out.exists()
    assert main(args + ["--t", "100", "-o", str(out)]) == 0
    assert np.isfinite(np.load(out)).all()
