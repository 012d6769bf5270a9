"""``--preview FILE.png`` on the commands that write meshes (interpolate, morph, deform, deform --frames, transfer):
a non-blank picture with one panel per shown mesh, handles coloured for deform, and a bad path refused (one line,
exit 2) before anything is made."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from lieshape import shapes
from lieshape.cli.main import main
from lieshape.cli.meshes import PREVIEW_PANEL, FrameTap, preview_indices
from lieshape.errors import LieshapeError
from lieshape.io.meshes import write_mesh
from lieshape.render.scene import HANDLE_COLORS


def _img(path) -> np.ndarray:
    return np.asarray(Image.open(path).convert("RGB")).astype(float)


def _ink(img: np.ndarray) -> np.ndarray:
    return (255 - img).max(axis=2) > 30


def _panels_inked(img: np.ndarray, n: int) -> list[float]:
    """Fraction of non-white pixels in each of n equal columns."""
    w = img.shape[1] // n
    ink = _ink(img)
    return [float(ink[:, k * w : (k + 1) * w].mean()) for k in range(n)]


def _has_colour(img: np.ndarray, hex_colour: str) -> bool:
    """Some pixels of about the hue of ``hex_colour`` (shading darkens them: compare directions in RGB)."""
    rgb = np.array([int(hex_colour[i : i + 2], 16) for i in (1, 3, 5)], dtype=float)
    norm = np.linalg.norm(img, axis=2)
    cos = (img @ rgb) / np.maximum(norm * np.linalg.norm(rgb), 1e-9)
    return bool(((cos > 0.99) & (norm > 60)).sum() > 20)


def _check_png(path, panels: int, rows: int = 1) -> np.ndarray:
    assert path.is_file()
    img = _img(path)
    assert img.shape[0] == rows * PREVIEW_PANEL[1]
    assert img.shape[1] == panels * PREVIEW_PANEL[0]
    assert img.std() > 20, "blank picture"
    for frac in _panels_inked(img, panels):
        assert 0.01 < frac < 0.8, frac  # every panel shows a mesh
    return img


@pytest.fixture
def bars(tmp_path):
    V, F = shapes.bar(segments=(12, 2, 2))
    write_mesh(tmp_path / "a.obj", V, F)
    write_mesh(tmp_path / "b.obj", shapes.twist(V, np.pi), F)
    z = V[F].mean(axis=1)[:, 2]
    handles = {
        "handles": [
            {"faces": np.flatnonzero(z < 0.4).tolist(), "fixed": True},
            {"faces": np.flatnonzero(z > 3.95).tolist(), "rotate": {"axis": [0, 0, 1], "angle_deg": 540}},
        ]
    }
    (tmp_path / "h.json").write_text(json.dumps(handles))
    return tmp_path


def test_preview_indices_are_even_and_keep_ends():
    assert preview_indices(3) == [0, 1, 2]
    assert preview_indices(9) == [0, 2, 4, 6, 8]
    assert preview_indices(100, 4) == [0, 33, 66, 99]
    tap = FrameTap(lambda e: np.full((2, 3), e), 9)
    for k in range(9):
        tap(k)
    assert [i for i, _ in tap.kept] == [0, 2, 4, 6, 8]
    assert [V[0, 0] for _, V in tap.kept] == [0, 2, 4, 6, 8]


def test_interpolate_preview_is_a_row_of_five_frames(bars):
    d = bars
    png = d / "pics" / "interp.png"  # a missing folder is made
    args = ["interpolate", str(d / "a.obj"), str(d / "b.obj"), "--frames", "9", "--range", "-0.25", "1.25"]
    assert main(args + ["-o", str(d / "out"), "--preview", str(png)]) == 0
    assert len(list((d / "out").glob("frame_*.obj"))) == 9
    _check_png(png, 5)


def test_morph_preview_with_fewer_frames_than_panels(bars):
    d = bars
    png = d / "morph.png"
    args = ["morph", str(d / "a.obj"), str(d / "b.obj"), "--mix", "1", "--frames", "3", "-o", str(d / "m")]
    assert main(args + ["--preview", str(png)]) == 0
    _check_png(png, 3)


def test_deform_preview_rest_and_result_with_handles(bars):
    d = bars
    png = d / "deform.png"
    args = ["deform", str(d / "a.obj"), "--handles", str(d / "h.json"), "-o", str(d / "posed.obj")]
    assert main(args + ["--weights", "biharmonic", "--preview", str(png)]) == 0
    assert (d / "posed.obj").is_file()
    img = _check_png(png, 2)
    half = img.shape[1] // 2
    for side in (img[:, :half], img[:, half:]):  # both handles coloured in both panels
        assert _has_colour(side, HANDLE_COLORS[0]) and _has_colour(side, HANDLE_COLORS[1])


def test_deform_frames_preview_rest_and_four_frames(bars):
    d = bars
    png = d / "frames.png"
    args = ["deform", str(d / "a.obj"), "--handles", str(d / "h.json"), "--frames", "12", "-o", str(d / "fr")]
    assert main(args + ["--method", "arap", "--iterations", "3", "--preview", str(png)]) == 0
    assert len(list((d / "fr").glob("frame_*.obj"))) == 12
    img = _check_png(png, 5)
    assert _has_colour(img, HANDLE_COLORS[1])
    # the first panel is the rest pose, the last the end pose: they differ
    w = img.shape[1] // 5
    assert np.abs(img[:, :w] - img[:, 4 * w : 5 * w]).max(axis=2).mean() > 1.0


def test_transfer_preview_source_poses_over_results(bars):
    d = bars
    V, F = shapes.bar(segments=(12, 2, 2))
    write_mesh(d / "target.obj", V * [2.0, 1.0, 1.0], F)
    png = d / "transfer.png"
    args = ["transfer", "--source-ref", str(d / "a.obj"), "--source", str(d / "a.obj"), str(d / "b.obj")]
    assert main(args + ["--target-ref", str(d / "target.obj"), "-o", str(d / "tr"), "--preview", str(png)]) == 0
    assert sorted(p.name for p in (d / "tr").glob("*.obj")) == ["a.obj", "b.obj"]  # named after the poses
    _check_png(png, 2, rows=2)


def _commands(d):
    a, b, h = str(d / "a.obj"), str(d / "b.obj"), str(d / "h.json")
    return {
        "interpolate": ["interpolate", a, b, "--t", "0", "1", "-o", str(d / "out"), "--glb", str(d / "x.glb")],
        "morph": ["morph", a, b, "--mix", "1", "-o", str(d / "out")],
        "deform": ["deform", a, "--handles", h, "-o", str(d / "out.obj"), "--glb", str(d / "x.glb")],
        "deform-frames": ["deform", a, "--handles", h, "--frames", "3", "-o", str(d / "out")],
        "transfer": ["transfer", "--source-ref", a, "--source", b, "--target-ref", a, "-o", str(d / "out")],
    }


@pytest.mark.parametrize("command", ["interpolate", "morph", "deform", "deform-frames", "transfer"])
@pytest.mark.parametrize("bad", ["suffix", "folder", "under-a-file"])
def test_bad_preview_path_exit_2_and_nothing_written(bars, capsys, command, bad):
    d = bars
    (d / "afolder").mkdir()
    (d / "afile").write_text("x")
    path = {"suffix": d / "p.jpg", "folder": d / "afolder", "under-a-file": d / "afile" / "p.png"}[bad]
    before = sorted(p.relative_to(d) for p in d.rglob("*"))
    assert main([*_commands(d)[command], "--preview", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("lieshape: error: ") and err.count("\n") == 1 and str(path) in err
    assert sorted(p.relative_to(d) for p in d.rglob("*")) == before  # no meshes, no .glb, no picture


def test_no_offscreen_opengl_is_refused_before_the_work(bars, capsys, monkeypatch):
    import lieshape.render

    def no_gl():
        raise LieshapeError("cannot render off-screen: VTK found no working OpenGL (test)")

    monkeypatch.setattr(lieshape.render, "ensure_offscreen", no_gl)
    d = bars
    assert main([*_commands(d)["deform"], "--preview", str(d / "p.png")]) == 2
    assert "cannot render off-screen" in capsys.readouterr().err
    assert not (d / "out.obj").exists() and not (d / "x.glb").exists() and not (d / "p.png").exists()


def test_preview_up_axis(bars):
    """--preview-up y turns a y-up mesh upright: the bar (along y) fills a tall, narrow region of its panel."""
    d = bars
    V, F = shapes.bar(segments=(12, 2, 2))
    write_mesh(d / "y.obj", V[:, [0, 2, 1]] * np.array([1.0, 1.0, -1.0]), F)  # the bar along +y
    heights = {}
    for up in ("z", "y"):
        png = d / f"up_{up}.png"
        args = ["interpolate", str(d / "y.obj"), str(d / "y.obj"), "--t", "0", "-o", str(d / f"o{up}")]
        assert main(args + ["--preview", str(png), "--preview-up", up]) == 0
        rows, cols = np.nonzero(_ink(_img(png)))
        heights[up] = (rows.max() - rows.min()) / max(cols.max() - cols.min(), 1)
    assert heights["y"] > 3.0 > heights["z"], heights


def test_preview_guesses_the_up_axis(bars, capsys):
    """No --up: a bar along -x is guessed x up (its sign cannot be told) and drawn standing; said in one line."""
    d = bars
    V, F = shapes.bar(segments=(12, 2, 2))
    write_mesh(d / "x.obj", V[:, [2, 1, 0]] * np.array([-1.0, 1.0, 1.0]), F)  # the bar along -x
    png = d / "guess.png"
    args = ["interpolate", str(d / "x.obj"), str(d / "x.obj"), "--t", "0", "-o", str(d / "og")]
    assert main(args + ["--preview", str(png)]) == 0
    assert capsys.readouterr().err.startswith("lieshape: up axis +x (guessed: two bounding-box extents agree")
    rows, cols = np.nonzero(_ink(_img(png)))
    assert (rows.max() - rows.min()) / max(cols.max() - cols.min(), 1) > 3.0
