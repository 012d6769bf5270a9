"""``lieshape render`` and ``lieshape.render``: off-screen pictures (no display), what they show, GIF frame
counts, MP4, and one-line errors with exit code 2 for bad input."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest
from PIL import Image

from lieshape import shapes
from lieshape.cli.main import main
from lieshape.errors import LieshapeError
from lieshape.io.meshes import write_mesh
from lieshape.render import preview, render_meshes
from lieshape.render.surface import surface

SIZE = ["--size", "320", "240"]


def _img(path) -> np.ndarray:
    return np.asarray(Image.open(path).convert("RGB")).astype(float)


def _ink(img: np.ndarray) -> np.ndarray:
    """Pixels that are not the white background."""
    return (255 - img).max(axis=2) > 30


@pytest.fixture
def bars(tmp_path):
    V, F = shapes.bar(segments=(10, 2, 2))
    write_mesh(tmp_path / "a.obj", V, F)
    write_mesh(tmp_path / "b.obj", shapes.twist(V, np.pi), F)
    stretched = V * [1.0, 1.0, 1.5]
    write_mesh(tmp_path / "c.obj", stretched, F)
    return tmp_path, V, F


def test_png_is_not_blank_and_the_mesh_fills_a_sensible_part(bars):
    d, V, F = bars
    out = d / "one.png"
    assert main(["render", str(d / "a.obj"), "-o", str(out), *SIZE]) == 0
    img = _img(out)
    assert img.shape == (240, 320, 3)
    assert img.std() > 20
    covered = _ink(img).mean()
    assert 0.03 < covered < 0.8, covered
    rows, cols = np.nonzero(_ink(img))
    assert rows.max() - rows.min() > 0.6 * 240  # framed to fit: the long bar spans most of the height


def test_two_meshes_side_by_side_fill_both_halves(bars):
    d, V, F = bars
    out = d / "pair.png"
    assert main(["render", str(d / "a.obj"), str(d / "b.obj"), "-o", str(out), "--titles", *SIZE]) == 0
    ink = _ink(_img(out))
    assert ink.shape == (240, 320)
    left, right = ink[:, :160].mean(), ink[:, 160:].mean()
    assert left > 0.02 and right > 0.02
    assert abs(left - right) < 0.5 * max(left, right)  # same camera framing: about the same size


def test_grid_layout_and_tet_meshes(tmp_path):
    V, T = shapes.tet_bar(segments=(6, 2, 2))
    meshes = [(V, T), (shapes.bend(V, np.pi / 2), T), (V + [0, 0, 0.5], T)]
    out = render_meshes(meshes, tmp_path / "grid.png", layout="grid", size=(300, 300))
    ink = _ink(_img(out))
    assert ink[:150, :150].any() and ink[:150, 150:].any() and ink[150:, :150].any()
    assert not ink[160:, 160:].any()  # 3 meshes in a 2 x 2 grid: the last cell is empty


def test_surface_of_tets_is_boundary_faces_with_owners():
    V, T = shapes.tet_bar(segments=(4, 2, 2))
    S, owner = surface(T)
    np.testing.assert_array_equal(S, shapes.boundary_faces(T))
    for s, t in zip(S, owner, strict=True):
        assert set(s) <= set(T[t])


def test_scalar_colouring_changes_colours_and_adds_a_colour_bar(bars):
    d, V, F = bars
    plain = d / "plain.png"
    coloured = d / "coloured.png"
    x = V[F].mean(axis=1)[:, 2]
    np.save(d / "s.npy", x)
    assert main(["render", str(d / "a.obj"), "-o", str(plain), *SIZE]) == 0
    assert main(["render", str(d / "a.obj"), "-o", str(coloured), "--scalars", str(d / "s.npy"), *SIZE]) == 0
    a, b = _img(plain), _img(coloured)
    ink = _ink(b)
    # a colour ramp along the bar: many more distinct colours, and a colour bar at the right edge
    colours = lambda img, m: len(np.unique((img[m] // 16).astype(int), axis=0))  # noqa: E731
    assert colours(b, ink) > 2 * colours(a, _ink(a))
    assert ink[:, -40:].any() and not _ink(a)[:, -40:].any()


def test_area_distortion_and_handles(bars):
    d, V, F = bars
    h = d / "h.json"
    h.write_text(json.dumps({"handles": [{"faces": list(range(len(F))), "fixed": True}]}))
    out = d / "dist.png"
    args = ["render", str(d / "a.obj"), str(d / "c.obj"), "--area-distortion", str(d / "a.obj"), *SIZE]
    assert main([*args, "-o", str(out)]) == 0
    img = _img(out)
    left, right = img[:, :130][_ink(img[:, :130])], img[:, 130:260][_ink(img[:, 130:260])]
    assert np.abs(left.mean(0) - right.mean(0)).max() > 15  # stretched faces are coloured differently
    # every face in the (one) handle: drawn red
    out = d / "handles.png"
    assert main(["render", str(d / "a.obj"), "--handles", str(h), "-o", str(out), *SIZE]) == 0
    px = _img(out)[_ink(_img(out))]
    red = (px[:, 0] > px[:, 1] + 60) & (px[:, 0] > px[:, 2] + 60)
    assert red.mean() > 0.5


def test_gif_frame_counts_sequence_and_turntable(bars):
    d, V, F = bars
    out = d / "seq.gif"
    meshes = [str(d / n) for n in ("a.obj", "b.obj", "c.obj")]
    assert main(["render", *meshes, "-o", str(out), *SIZE]) == 0
    with Image.open(out) as im:
        assert im.n_frames == 3 and im.size == (320, 240)
    # a turntable (of a mesh with no 90-degree symmetry: GIF merges a frame identical to the one before)
    write_mesh(d / "bent.obj", shapes.bend(V, np.pi / 2), F)
    out = d / "spin.gif"
    assert main(["render", str(d / "bent.obj"), "--turntable", "4", "-o", str(out), *SIZE]) == 0
    with Image.open(out) as im:
        assert im.n_frames == 4


def test_mp4(bars):
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    d, V, F = bars
    out = d / "spin.mp4"
    assert main(["render", str(d / "b.obj"), "--turntable", "3", "-o", str(out), "--size", "321", "240"]) == 0
    reader = imageio_ffmpeg.read_frames(str(out))
    meta = next(reader)
    assert meta["size"] == (320, 240)  # yuv420p: even sizes
    assert sum(1 for _ in reader) == 3


def test_mp4_without_imageio_ffmpeg_is_a_clear_error(bars, monkeypatch, capsys):
    d, V, F = bars
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    assert main(["render", str(d / "a.obj"), "-o", str(d / "x.mp4")]) == 2
    err = capsys.readouterr().err
    assert "imageio-ffmpeg" in err and "pip install 'lieshape[render]'" in err and err.count("\n") == 1
    assert not (d / "x.mp4").exists()


def test_preview_writes_one_picture(tmp_path):
    V, F = shapes.bar(segments=(6, 2, 2))
    out = preview(tmp_path / "p.png", V, F, scalars=np.arange(len(F)), handles=[[0, 1]], title="bar", size=(200, 150))
    assert out.exists() and _img(out).shape == (150, 200, 3) and _img(out).std() > 10


@pytest.mark.parametrize(
    "extra, name",
    [
        (["-o", "{d}/x.jpg"], "x.jpg"),
        (["-o", "{d}/x.png", "--turntable", "3"], "x.png"),
        (["-o", "{d}/x.png", "--scalars", "{d}/short.npy"], "short.npy"),
        (["-o", "{d}/x.png", "--scalars", "{d}/nothere.npy"], "nothere.npy"),
        (["-o", "{d}/x.png", "--handles", "{d}/bad.json"], "bad.json"),
        (["-o", "{d}/x.png", "--handles", "{d}/range.json"], "range.json"),
        (["-o", "{d}/x.png", "--area-distortion", "{d}/other.obj"], "a.obj"),
        (["-o", "{d}/x.png", "--titles", "one", "two"], "--titles"),
        (["-o", "{d}/x.png", "--size", "4", "4"], "size"),
    ],
)
def test_bad_input_is_one_line_exit_2_nothing_written(bars, capsys, extra, name):
    d, V, F = bars
    np.save(d / "short.npy", np.zeros(3))
    (d / "bad.json").write_text("{not json")
    (d / "range.json").write_text(json.dumps({"handles": [{"faces": [len(F)], "fixed": True}]}))
    Vo, Fo = shapes.bar(segments=(3, 2, 2))
    write_mesh(d / "other.obj", Vo, Fo)
    before = set(d.iterdir())
    assert main(["render", str(d / "a.obj"), *[a.format(d=d) for a in extra]]) == 2
    err = capsys.readouterr().err
    assert err.startswith("lieshape: error:") and err.count("\n") == 1 and name in err, err
    assert set(d.iterdir()) == before


def test_missing_or_broken_mesh_exit_2(tmp_path, capsys):
    (tmp_path / "broken.obj").write_text("v 0 0 0\nf 1 2 3\n")
    for name in ("missing.obj", "broken.obj"):
        assert main(["render", str(tmp_path / name), "-o", str(tmp_path / "x.png")]) == 2
        assert name in capsys.readouterr().err
    assert not (tmp_path / "x.png").exists()


def test_api_rejects_bad_arguments(tmp_path):
    V, F = shapes.bar(segments=(3, 2, 2))
    with pytest.raises(LieshapeError, match="layout"):
        render_meshes([(V, F)], tmp_path / "x.png", layout="diagonal")
    with pytest.raises(LieshapeError, match="scalars"):
        render_meshes([(V, F)], tmp_path / "x.png", scalars=[np.zeros(2)])
    with pytest.raises(LieshapeError, match="out of range"):
        render_meshes([(V, F + len(V))], tmp_path / "x.png")
    assert not list(tmp_path.iterdir())


def test_up_axis_turns_y_up_meshes_upright(tmp_path):
    """A tall y-up bar drawn with up="y" stands: its picture is taller than wide (and wider than tall without)."""
    from lieshape import shapes
    from lieshape.render import render_meshes

    V, F = shapes.bar(length=4.0, width=0.5, depth=0.5, segments=(8, 2, 2))
    V = V[:, [0, 2, 1]] * np.array([1.0, 1.0, -1.0])  # the bar along +y (a proper rotation of the z-up bar)

    def extent(path):
        from PIL import Image

        im = np.asarray(Image.open(path).convert("L"), dtype=float)
        rows, cols = np.nonzero(im < 200)
        return rows.max() - rows.min(), cols.max() - cols.min()

    render_meshes([(V, F)], tmp_path / "up.png", up="y", view=(10.0, 0.0))
    render_meshes([(V, F)], tmp_path / "z.png", view=(10.0, 0.0))
    h, w = extent(tmp_path / "up.png")
    assert h > 2 * w
    h, w = extent(tmp_path / "z.png")
    assert w > h
    with pytest.raises(LieshapeError, match="up"):
        render_meshes([(V, F)], tmp_path / "bad.png", up="w")
