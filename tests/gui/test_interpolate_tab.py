"""The Interpolate tab without a browser: a keyframe list (K = 3, uneven times) is the library's lie-spline, the
slider spans all keys, frames are saved as ``lieshape interpolate`` writes them (asking before a folder is
replaced) and downloaded."""

from __future__ import annotations

import io
import json
import zipfile

import numpy as np
import pytest

from _gui_client import Event, FakeClient
from lieshape.errors import LieshapeError
from lieshape.gui.extras import KeyframePath, parse_times
from lieshape.io.meshes import read_mesh, write_mesh
from lieshape.meshes.spline import MeshSpline
from lieshape.shapes import bar, twist


@pytest.fixture
def app():
    from lieshape.gui.app import GuiApp

    V, F = bar(length=2.0, segments=(6, 2, 2))
    app = GuiApp(V, F, name="bar.obj", port=0, transfer=None, weights="biharmonic")
    yield app
    app.stop()


def test_parse_times():
    np.testing.assert_array_equal(parse_times("", 3), [0, 1, 2])
    np.testing.assert_array_equal(parse_times("0, 1 3", 3), [0, 1, 3])
    for text, words in [("0 1", "2 times for 3"), ("0 2 1", "increasing"), ("a b c", "numbers")]:
        with pytest.raises(LieshapeError, match=words):
            parse_times(text, 3)


def test_keyframe_path_is_the_spline_and_two_keys_the_method():
    V, F = bar(length=2.0, segments=(6, 2, 2))
    keys = [V, twist(V, 1.0), twist(V, 2.5)]
    path = KeyframePath(keys, F, [0.0, 1.0, 3.0], "linear")
    assert path.method == "lie-spline"
    want = MeshSpline(keys, F, [0.0, 1.0, 3.0])
    for t in (0.0, 0.4, 1.0, 2.2, 3.0):
        np.testing.assert_allclose(path(t), want(t), atol=1e-12)
    lo, hi, step = path.slider_range()
    assert lo < 0 and hi > 3 and np.isclose(hi - 3, 0.75) and step == 0.01
    two = KeyframePath(keys[:2], F, [2.0, 4.0], "linear")
    np.testing.assert_allclose(two(3.0), 0.5 * (keys[0] + keys[1]), atol=1e-12)
    with pytest.raises(LieshapeError, match="at least two"):
        KeyframePath(keys[:1], F)


def test_keyframes_prepare_save_and_download(app, tmp_path):
    from lieshape.io.gltf import read_glb

    interp, client = app.interpolate_tab, FakeClient(app)
    V, F = app.V, app.F
    write_mesh(tmp_path / "k1.obj", twist(V, 1.0), F)
    write_mesh(tmp_path / "k2.obj", twist(V, 2.5), F)
    interp._on_add_rest(Event(client))
    for name in ("k1.obj", "k2.obj"):
        interp.key_path.value = str(tmp_path / name)
        interp._on_add_file(Event(client))
    interp.times_in.value = "0, 1, 3"
    interp._on_prepare(Event(client))
    assert app.wait_idle(60) and app.view.value == "interpolation"
    assert "k2.obj (t = 3)" in interp.keys_md.content
    assert interp.t_slider.min < 0 and interp.t_slider.max > 3
    spline = MeshSpline([V, twist(V, 1.0), twist(V, 2.5)], F, [0.0, 1.0, 3.0])
    interp.t_slider.value = 2.0
    assert app.wait_idle(60)
    np.testing.assert_allclose(interp.result_mesh.node.vertices, spline(2.0), atol=1e-5)
    # save 7 frames from t = 0 to 3 into the server's folder
    interp.n_frames.value = 7
    out = tmp_path / "frames"
    interp.frames_dir.value = str(out)
    interp._on_save_frames(Event(client))
    assert app.wait_idle(60)
    listing = json.loads((out / "frames.json").read_text())
    assert [e["t"] for e in listing["frames"]] == pytest.approx(np.linspace(0, 3, 7))
    assert listing["method"] == "lie-spline" and listing["times"] == [0, 1, 3]
    for e in listing["frames"]:
        np.testing.assert_allclose(read_mesh(out / e["file"])[0], spline(e["t"]), atol=1e-12)
    # again: asks; Cancel leaves the folder, Overwrite replaces it
    stamp = (out / "frames.json").stat().st_mtime_ns
    interp.n_frames.value = 3
    interp._on_save_frames(Event(client))
    app.questions[-1].answer("Cancel")
    assert app.wait_idle(60) and (out / "frames.json").stat().st_mtime_ns == stamp and len(list(out.iterdir())) == 8
    interp._on_save_frames(Event(client))
    app.questions[-1].answer("Overwrite")
    assert app.wait_idle(60) and len(list(out.iterdir())) == 4
    # a folder of other files is never replaced
    (tmp_path / "work").mkdir()
    (tmp_path / "work" / "notes.txt").write_text("x")
    interp.frames_dir.value = str(tmp_path / "work")
    with pytest.raises(LieshapeError, match="other than frames"):
        interp._on_save_frames(Event(client))
    # downloads: one .glb, the zipped folder
    for fmt in (".glb", ".zip"):
        interp.download_format.value = fmt
        interp._on_download_frames(Event(client))
    assert app.wait_idle(60)
    (glb_name, glb), (zip_name, zipped) = client.downloads
    assert (glb_name, zip_name) == ("bar-frames.glb", "bar-frames.zip")
    (tmp_path / glb_name).write_bytes(glb)
    back = read_glb(tmp_path / glb_name)
    assert len(back.frames) == 3
    np.testing.assert_allclose(back.frames[1], spline(1.5), atol=1e-5)
    z = zipfile.ZipFile(io.BytesIO(zipped))
    assert sorted(z.namelist()) == ["frame_0000.obj", "frame_0001.obj", "frame_0002.obj", "frames.json"]
    # another mesh: the keys belonged to the old one
    interp.reset()
    assert interp.keys == [] and "none added" in interp.keys_md.content
