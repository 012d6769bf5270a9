"""The command line's global behaviour: progress on stderr (stage names, counts, ETA) only when asked for or on a
terminal, ``--quiet``, and the hint that ``--repair`` fixes a refused mesh."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lieshape import shapes
from lieshape.cli.main import main
from lieshape.io.meshes import write_mesh


def _bar_with_handles(d):
    V, F = shapes.bar(segments=(16, 2, 2))
    write_mesh(d / "bar.obj", V, F)
    z = V[F].mean(axis=1)[:, 2]
    turn = {"axis": [0, 0, 1], "angle_deg": 90}
    handles = [{"faces": np.flatnonzero(z < 0.2).tolist(), "fixed": True},
               {"faces": np.flatnonzero(z > 3.8).tolist(), "rotate": turn}]  # fmt: skip
    (d / "h.json").write_text(json.dumps({"handles": handles}))
    return ["deform", str(d / "bar.obj"), "--handles", str(d / "h.json"), "--weights", "biharmonic"]


DEFORM_STAGES = ("reading the mesh", "handle weights (biharmonic, 2 handles", "factorising", "deforming (lie)")


@pytest.mark.parametrize("where", ["before", "after"])
def test_progress_always_shows_the_stage_names_on_stderr(tmp_path, capsys, monkeypatch, where):
    monkeypatch.delenv("LIESHAPE_PROGRESS", raising=False)
    args = _bar_with_handles(tmp_path) + ["-o", str(tmp_path / "out.obj")]
    argv = ["--progress", "always", *args] if where == "before" else [*args, "--progress", "always"]
    assert main(argv) == 0
    captured = capsys.readouterr()
    for name in DEFORM_STAGES:
        assert name in captured.err
    assert "reading the mesh" not in captured.out  # progress never goes to stdout


def test_no_progress_when_stderr_is_no_terminal_or_quiet(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("LIESHAPE_PROGRESS", raising=False)
    args = _bar_with_handles(tmp_path) + ["-o", str(tmp_path / "out.obj")]
    assert main(args) == 0  # pytest's stderr is no terminal
    assert capsys.readouterr().err == ""
    monkeypatch.setenv("LIESHAPE_PROGRESS", "always")
    assert main(args + ["--quiet"]) == 0
    assert capsys.readouterr().err == ""
    assert main(["-q", *args]) == 0
    assert capsys.readouterr().err == ""
    assert main(args) == 0  # the environment asks for it
    assert "factorising" in capsys.readouterr().err


def test_frames_are_counted_with_an_eta(twisted_bar, capsys):
    d, _, _ = twisted_bar
    argv = ["interpolate", str(d / "a.obj"), str(d / "b.obj"), "--frames", "4", "-o", str(d / "o"), "--progress",
            "always"]  # fmt: skip
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert "setting up lie-adaptive interpolation" in err
    assert "interpolate: 100%" in err and "4/4" in err and "<00:00" in err


def test_an_error_stays_one_line_after_the_progress_lines(tmp_path, capsys):
    args = _bar_with_handles(tmp_path) + ["-o", str(tmp_path / "out.obj")]
    (tmp_path / "h.json").write_text('{"handles": [{"faces": [100000], "fixed": true}]}')
    assert main([*args, "--progress", "always"]) == 2
    err = capsys.readouterr().err
    assert err.endswith("\n") and err.splitlines()[-1].startswith("lieshape: error: ")


def _mesh_with_duplicate_faces(path):
    V, F = shapes.bar(segments=(6, 2, 2))
    write_mesh(path, V, np.vstack([F, F[:3]]))
    return V, F


def test_a_refused_mesh_says_that_repair_fixes_it(tmp_path, capsys):
    """The README's horse -> camel example was refused for the camel's 14 duplicate faces without a word about
    --repair."""
    _mesh_with_duplicate_faces(tmp_path / "dup.obj")
    V, F = shapes.bar(segments=(6, 2, 2))
    write_mesh(tmp_path / "ok.obj", V, F)
    for command in (
        ["interpolate", str(tmp_path / "ok.obj"), str(tmp_path / "dup.obj"), "--t", "0.5", "-o", str(tmp_path / "o")],
        ["render", str(tmp_path / "dup.obj"), "-o", str(tmp_path / "x.png")],
        ["transfer", "--source-ref", str(tmp_path / "ok.obj"), "--source", str(tmp_path / "ok.obj"), "--target-ref",
         str(tmp_path / "dup.obj"), "-o", str(tmp_path / "t")],
    ):  # fmt: skip
        assert main(command) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1, err
        assert "3 of" in err and "duplicates" in err and "(--repair drops or flips them" in err
    argv = ["interpolate", str(tmp_path / "ok.obj"), str(tmp_path / "dup.obj"), "--t", "0.5", "--repair"]
    assert main(argv + ["-o", str(tmp_path / "o")]) == 0


def test_no_repair_hint_when_repair_cannot_fix_it(tmp_path, capsys):
    V, F = shapes.bar(segments=(6, 2, 2))
    write_mesh(tmp_path / "ok.obj", V, F)
    (tmp_path / "bad.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n")
    assert main(["interpolate", str(tmp_path / "ok.obj"), str(tmp_path / "bad.obj"), "--t", "0.5", "-o",
                 str(tmp_path / "o")]) == 2  # fmt: skip
    assert "--repair" not in capsys.readouterr().err
