"""The Files tab without a browser: saves named after the open mesh, the overwrite question (the file untouched on
Cancel, replaced on Overwrite), the unsaved-handles question on open (keep / drop / cancel), downloads read back."""

from __future__ import annotations

import json

import numpy as np
import pytest

from _gui_client import Event, FakeClient
from lieshape.deform.handles import read_handles
from lieshape.errors import LieshapeError
from lieshape.io.meshes import read_mesh, write_mesh
from lieshape.shapes import bar, cylinder


@pytest.fixture
def app():
    from lieshape.gui.app import GuiApp

    V, F = bar(length=2.0, segments=(6, 2, 2))
    app = GuiApp(V, F, name="bar.obj", port=0, transfer=None, weights="biharmonic")
    yield app
    app.stop()


def _pose(app):
    z = app.V[app.F].mean(axis=1)[:, 2]
    app.session.add_handle(np.flatnonzero(z < 0.1), fixed=True)
    app.session.add_handle(np.flatnonzero(z > 1.9), fixed=False)
    app.session.set_motion(axis=(0, 0, 1), angle_deg=200.0, translate=(0.0, 0.0, 0.3))
    app.handles_changed(gizmos=True)
    assert app.wait_idle(60)


def test_save_names_follow_the_open_mesh(app, tmp_path):
    files = app.files_tab
    assert files.save_mesh_path.value == "bar-posed.obj" and files.handles_path.value == "bar-handles.json"
    assert app.interpolate_tab.frames_dir.value == "bar-frames"
    files.save_mesh_path.value = str(tmp_path / "mine.obj")
    write_mesh(tmp_path / "horse.obj", *cylinder())
    files.mesh_path.value = str(tmp_path / "horse.obj")
    files._on_open(Event())  # no handles: no question
    assert app.wait_idle(60) and app.name == "horse.obj"
    assert files.save_mesh_path.value == "horse-posed.obj" and files.handles_path.value == "horse-handles.json"
    assert app.interpolate_tab.frames_dir.value == "horse-frames"


def test_overwrite_asks_and_cancel_leaves_the_file(app, tmp_path):
    _pose(app)
    files, client = app.files_tab, FakeClient(app)
    target = tmp_path / "out.obj"
    target.write_text("precious\n")
    files.save_mesh_path.value = str(target)
    files._on_save_mesh(Event(client))
    q = app.questions[-1]
    assert q.answers == ("Overwrite", "Cancel") and q.modal is not None
    q.answer("Cancel")
    assert app.wait_idle(60) and target.read_text() == "precious\n"
    files._on_save_mesh(Event(client))
    app.questions[-1].answer("Overwrite")
    assert app.wait_idle(60)
    np.testing.assert_allclose(read_mesh(target)[0], app.vertices, atol=1e-12)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")], "a temporary file was left"
    # no page to ask: refused, the file stays
    target.write_text("precious\n")
    app.guard("save")(files._on_save_mesh)(Event())
    assert "needs an answer" in app.message and target.read_text() == "precious\n"
    # a new file is written at once, no question
    n = len(app.questions)
    files.handles_path.value = str(tmp_path / "h.json")
    files._on_save_handles(Event(client))
    assert len(app.questions) == n and json.loads((tmp_path / "h.json").read_text()) == app.session.to_json()


def test_unsaved_handles_question_on_open(app, tmp_path):
    _pose(app)
    files, client = app.files_tab, FakeClient(app)
    before = app.session.to_json()
    write_mesh(tmp_path / "pose.obj", app.V + [0.5, 0, 0], app.F)  # same connectivity
    write_mesh(tmp_path / "cyl.obj", *cylinder())  # another mesh
    assert files.unsaved_handles()
    # cancel: nothing changes
    files.mesh_path.value = str(tmp_path / "cyl.obj")
    files._on_open(Event(client))
    q = app.questions[-1]
    assert q.answers == ("Download handles, then open", "Drop handles", "Cancel")
    q.answer("Cancel")
    assert app.wait_idle(60) and app.name == "bar.obj" and app.session.to_json() == before
    # keep on a mesh of the same connectivity: the handles stay
    files.mesh_path.value = str(tmp_path / "pose.obj")
    files._on_open(Event(client))
    assert app.questions[-1].answers[0] == "Keep handles"
    app.questions[-1].answer("Keep handles")
    assert app.wait_idle(60) and app.name == "pose.obj"
    np.testing.assert_allclose(app.V, read_mesh(tmp_path / "pose.obj")[0])
    kept = app.session.to_json()["handles"]
    for h, old in zip(kept, before["handles"], strict=True):  # same elements and motions, pivots on the new mesh
        assert h["faces"] == old["faces"] and h.get("translate") == old.get("translate")
        if "rotate" in h:
            assert h["rotate"]["angle_deg"] == old["rotate"]["angle_deg"]
            np.testing.assert_allclose(h["rotate"]["center"], np.add(old["rotate"]["center"], [0.5, 0, 0]))
    before = app.session.to_json()
    # another mesh, keep: the handles are downloaded first, then dropped with the old mesh
    files.mesh_path.value = str(tmp_path / "cyl.obj")
    files._on_open(Event(client))
    app.questions[-1].answer("Download handles, then open")
    assert app.wait_idle(60) and app.name == "cyl.obj" and app.session.handles == []
    ((name, data),) = client.downloads
    assert name == "pose-handles.json" and json.loads(data) == before
    # saved handles: no question
    _pose(app)
    files.handles_path.value = str(tmp_path / "h.json")
    files._on_save_handles(Event(client))
    n = len(app.questions)
    files.mesh_path.value = str(tmp_path / "pose.obj")
    files._on_open(Event(client))
    assert app.wait_idle(60) and len(app.questions) == n and app.name == "pose.obj"
    # drop
    _pose(app)
    files.mesh_path.value = str(tmp_path / "cyl.obj")
    files._on_open(Event(client))
    app.questions[-1].answer("Drop handles")
    assert app.wait_idle(60) and app.name == "cyl.obj" and app.session.handles == []


def test_downloads_read_back(app, tmp_path):
    from lieshape.io.gltf import read_glb
    from lieshape.io.usd import read_usd

    _pose(app)
    files, client = app.files_tab, FakeClient(app)
    for fmt in (".obj", ".ply", ".glb"):
        files.mesh_format.value = fmt
        files._on_download_mesh(Event(client))
    files._on_download_handles(Event(client))
    assert not files.unsaved_handles()
    files.anim_frames.value = 4
    for fmt in (".glb", ".usdc"):
        files.anim_format.value = fmt
        files._on_download_animation(Event(client))
    names = [n for n, _ in client.downloads]
    assert names == ["bar-posed.obj", "bar-posed.ply", "bar-posed.glb", "bar-handles.json", "bar-animation.glb",
                     "bar-animation.usdc"]  # fmt: skip
    for name, data in client.downloads:
        (tmp_path / name).write_bytes(data)
    X = app.vertices
    np.testing.assert_allclose(read_mesh(tmp_path / "bar-posed.obj")[0], X, atol=1e-12)
    np.testing.assert_allclose(read_mesh(tmp_path / "bar-posed.ply")[0], X, atol=1e-6)
    np.testing.assert_allclose(read_glb(tmp_path / "bar-posed.glb").frames[0], X, atol=1e-5)
    V, F = app.V, app.F
    hs = read_handles(tmp_path / "bar-handles.json", len(F), 9, lambda el: V[np.unique(F[el])].mean(axis=0))
    assert [h.motion.fixed for h in hs] == [True, False]
    anim = read_glb(tmp_path / "bar-animation.glb")
    usd = read_usd(tmp_path / "bar-animation.usdc")
    assert len(anim.frames) == len(usd.frames) == 4
    for frames in (anim.frames, usd.frames):
        np.testing.assert_allclose(frames[0], V, atol=1e-5)
        np.testing.assert_allclose(frames[-1], X, atol=1e-5)
    with pytest.raises(LieshapeError, match="needs a page"):
        files._on_download_mesh(Event())


def test_the_message_line_is_timestamped_and_cleared_by_the_next_action(app):
    import re

    client = FakeClient(app)
    app.say("saved mesh", "somewhere", "green")
    assert re.match(r"\d\d:\d\d:\d\d ", app.message_md.content) and app.message == "saved mesh: somewhere"
    app.guard("t")(lambda event: None)(Event())  # the server's own update (no page): the message stays
    assert app.message == "saved mesh: somewhere"
    app.guard("t")(lambda event: None)(Event(client))  # an action in the page: the old message goes
    assert app.message == "" and app.message_md.content.strip() == ""
    app.guard("open")(app.files_tab._on_open)(Event(client))  # an action with its own message shows it
    assert "type a mesh file path first" in app.message
