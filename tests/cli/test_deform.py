"""``lieshape deform``: handles made for another mesh are refused saying so, and the default weights are the GUI's."""

from __future__ import annotations

import json

import numpy as np

from lieshape import shapes
from lieshape.cli.main import build_parser, main
from lieshape.io.meshes import write_mesh
from lieshape.registry import DEFAULT_HANDLE_WEIGHTS, HANDLE_WEIGHTS


def _bar_handles(d):
    """Handles for the 2448-face bundled bar: the bottom end fixed, the top end turned."""
    V, F = shapes.bar(segments=(48, 6, 6))
    z = V[F].mean(axis=1)[:, 2]
    turn = {"axis": [0, 0, 1], "angle_deg": 90}
    handles = [{"faces": np.flatnonzero(z < 0.1).tolist(), "fixed": True},
               {"faces": np.flatnonzero(z > z.max() - 0.1).tolist(), "rotate": turn}]  # fmt: skip
    (d / "bar_handles.json").write_text(json.dumps({"handles": handles}))
    return len(F)


def test_handles_of_a_larger_mesh_say_their_faces_are_out_of_range(tmp_path, capsys):
    _bar_handles(tmp_path)
    V, F = shapes.cylinder(rings=10, sectors=12)
    write_mesh(tmp_path / "small.obj", V, F)
    argv = ["deform", str(tmp_path / "small.obj"), "--handles", str(tmp_path / "bar_handles.json"), "-o",
            str(tmp_path / "out.obj")]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert f"bar_handles.json: handles[0].faces: face indices are out of range for this mesh ({len(F)} faces" in err
    assert "shares vertices" not in err and not (tmp_path / "out.obj").exists()


def test_handles_of_another_mesh_that_happen_to_fit_name_the_file_and_the_likely_cause(tmp_path, capsys):
    n = _bar_handles(tmp_path)
    V, F = shapes.cylinder(rings=60, sectors=40)  # more faces than the bar: the indices fit, the faces are scattered
    assert len(F) > n
    write_mesh(tmp_path / "big.obj", V, F)
    argv = ["deform", str(tmp_path / "big.obj"), "--handles", str(tmp_path / "bar_handles.json"), "-o",
            str(tmp_path / "out.obj")]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"lieshape: error: {tmp_path / 'bar_handles.json'}: handles[1] shares vertices with")
    assert "made for another mesh" in err and f"{len(F)} faces" in err


def test_deform_and_the_gui_default_to_the_same_weights():
    from lieshape.deform.deformer import Deformer
    from lieshape.gui.session import WEIGHTS, DeformEngine

    assert DEFAULT_HANDLE_WEIGHTS in HANDLE_WEIGHTS
    parser = build_parser()
    deform = parser.parse_args(["deform", "m.obj", "--handles", "h.json", "-o", "o.obj"])
    assert deform.weights == DEFAULT_HANDLE_WEIGHTS
    assert parser.parse_args(["gui"]).weights == DEFAULT_HANDLE_WEIGHTS
    assert WEIGHTS[0] == DEFAULT_HANDLE_WEIGHTS
    import inspect

    for f in (Deformer.__init__, DeformEngine.__init__):
        assert inspect.signature(f).parameters["weights"].default == DEFAULT_HANDLE_WEIGHTS
    from lieshape.gui.app import GuiApp

    assert inspect.signature(GuiApp.__init__).parameters["weights"].default == DEFAULT_HANDLE_WEIGHTS
