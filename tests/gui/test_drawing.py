"""What the app sends to the page (viser's queued messages, no browser): a pose change moves the mesh's parts
with new float32 positions only (no faces, no new nodes); the colour modes make the parts anew with the levels of
gui.colours; the status line says "ready" only after the geometry was queued."""

from __future__ import annotations

import numpy as np
import pytest

from lieshape.gui import colours
from lieshape.gui.drawing import surface_side
from lieshape.shapes import bar


class _Recorder:
    """Every message the app's viser server queues for its clients, in order."""

    def __init__(self, app):
        self.messages: list = []
        handler = app.server._websock_server
        original = handler.queue_message

        def record(message):
            self.messages.append(message)
            return original(message)

        handler.queue_message = record

    def clear(self) -> None:
        self.messages.clear()

    def mesh(self) -> list:
        return [m for m in self.messages if str(getattr(m, "name", "")).startswith("/deform/mesh")]


@pytest.fixture()
def posed_app():
    from lieshape.gui.app import GuiApp

    V, F = bar(length=2.0, segments=(8, 2, 2))
    app = GuiApp(V, F, name="bar", port=0, transfer=None, weights="biharmonic")
    try:
        z = V[F].mean(axis=1)[:, 2]
        app.session.add_handle(np.flatnonzero(z < 0.1), fixed=True)
        k = app.session.add_handle(np.flatnonzero(z > 1.9), fixed=False)
        app.handles_changed()
        assert app.wait_idle(60)
        yield app, k
    finally:
        app.stop()


def test_a_pose_change_sends_only_new_positions(posed_app):
    app, k = posed_app
    deform = app.deform_tab
    parts, shows = [p for p, _ in deform._parts], deform.mesh.shows
    sent = _Recorder(app)
    app.session.set_motion(angle_deg=90.0, translate=(0.0, 0.0, 0.2), index=k)
    app.handles_changed(gizmos=True)
    assert app.wait_idle(60)
    mesh = sent.mesh()
    assert mesh, "the pose change sent nothing for the mesh"
    assert {type(m).__name__ for m in mesh} == {"SceneNodeUpdateMessage"}, "the mesh was made anew"
    assert all(set(m.updates) == {"vertices"} for m in mesh), [set(m.updates) for m in mesh]
    assert [p for p, _ in deform._parts] == parts and deform.mesh.shows == shows
    # each moved part's positions once, as float32 (12 bytes a vertex); the fixed handle's part did not move
    size = {p.name: 12 * len(vid) for p, vid in deform._parts}
    assert sorted((m.name, m.updates["vertices"].nbytes) for m in mesh) == sorted(
        (name, n) for name, n in size.items() if name in {m.name for m in mesh}
    )
    assert len(mesh) == len(set(m.name for m in mesh)) == len(deform._parts) - 1
    for part, vid in deform._parts:
        assert part.vertices.dtype == np.float32
        np.testing.assert_allclose(part.vertices, app.vertices[vid], atol=1e-5)
    assert np.abs(app.vertices - app.V).max() > 0.1, "the handle did not move the mesh"


def test_colour_modes_make_the_parts_of_their_levels(posed_app):
    app, k = posed_app
    deform = app.deform_tab

    def shown_levels():
        """Each drawn triangle's colour, from the parts' faces and colours."""
        out = np.full((len(app.tris), 3), -1)
        key = {tuple(sorted(t)): i for i, t in enumerate(app.tris)}
        for part, vid in deform._parts:
            for face in vid[part.faces]:
                out[key[tuple(sorted(face))]] = part.color
        return out

    assert (shown_levels() >= 0).all(), "some triangle is not drawn"
    handles = app.session.snapshot()
    level, cols = colours.handle_levels(app.owner, len(app.F), [h.elements for h in handles], k)
    np.testing.assert_array_equal(shown_levels(), np.array(cols)[level])
    assert "2: moving" in deform.legend.content and "1: fixed" in deform.legend.content

    shows = deform.mesh.shows
    deform.colour_pick.value = "weights of the selected handle"
    assert app.wait_idle(60)
    assert deform.mesh.shows == shows + 1
    W = app.engine.deformer(handles).W
    level, cols = colours.weight_levels(W[:, k], app.owner)
    np.testing.assert_array_equal(shown_levels(), np.array(cols)[level])
    assert (level[np.isin(app.owner, handles[k].elements)] == colours.WEIGHT_LEVELS - 1).all()
    assert "weight of handle 2" in deform.legend.content

    app.session.set_motion(angle_deg=120.0, index=k)
    deform.colour_pick.value = "area distortion"
    assert app.wait_idle(60)
    level, cols = colours.distortion_levels(app.V, app.vertices, app.tris)
    np.testing.assert_array_equal(shown_levels(), np.array(cols)[level])
    assert len(set(level.tolist())) > 1, "a 120 degree twist left every area as it was"
    # while a drag is in flight the levels stay (positions only); once it ends they follow the pose
    shows = deform.mesh.shows
    deform._dragging = 1
    app.session.set_motion(angle_deg=300.0, index=k)
    deform.request_refresh()
    assert app.wait_idle(60) and deform.mesh.shows == shows
    deform._dragging = 0
    deform.request_refresh()
    assert app.wait_idle(60)
    level, cols = colours.distortion_levels(app.V, app.vertices, app.tris)
    np.testing.assert_array_equal(shown_levels(), np.array(cols)[level])


def test_ready_only_after_the_geometry(posed_app):
    app, _ = posed_app
    sent = _Recorder(app)
    V, F = bar(length=1.0, segments=(4, 1, 1))
    app.open_mesh(V, F, "small")
    assert app.wait_idle(60)
    kinds = [(type(m).__name__, str(getattr(m, "updates", ""))) for m in sent.messages]
    made = [i for i, (kind, _) in enumerate(kinds) if kind == "MeshMessage"]
    ready = [i for i, (kind, text) in enumerate(kinds) if kind == "GuiUpdateMessage" and "· ready" in text]
    busy = [i for i, (_, text) in enumerate(kinds) if "sending the mesh" in text]
    assert made and ready and busy, (made, ready, busy)
    assert busy[0] < made[0] and max(made) < ready[0], "the status said ready before the mesh was sent"


def test_surface_side():
    V, F = bar(segments=(3, 1, 1))
    assert surface_side(V, F) == "front"  # closed, outward
    assert surface_side(V, F[:, ::-1]) == "double"  # inward: its back faces are what shows
    assert surface_side(V, F[1:]) == "double"  # a hole
