"""The Deform tab's selections without a browser (a stand-in client with a camera): a brush on the posed mesh
lands on the rest mesh, a pivot click puts the gizmo where clicked, the lasso field, plane and mirror, the history
list."""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest

from lieshape.errors import LieshapeError
from lieshape.gui.screen import Camera
from lieshape.shapes import bar

pytestmark = pytest.mark.xdist_group("gui-server")

W, H = 640, 480


@pytest.fixture
def app():
    from lieshape.gui.app import GuiApp

    V, F = bar(length=2.0, width=0.6, depth=0.6, segments=(20, 6, 6))
    a = GuiApp(V, F, name="bar", port=0, transfer=None, weights="biharmonic")
    yield a
    a.stop()


def _client():
    """Looking at the bar's x = +0.3 side from x = 4 (camera z along -x, y down along -z)."""
    R = np.column_stack([[0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]])  # columns: camera x, y, z in world
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_matrix(R).as_quat()
    cam = SimpleNamespace(position=(4.0, 0.0, 1.0), wxyz=(w, x, y, z), fov=0.8, image_width=W, image_height=H)
    return SimpleNamespace(camera=cam, add_notification=lambda *a, **k: None)


def _ray(client, point):
    cam = Camera.of(client.camera)
    return cam.position, np.asarray(point) - cam.position


def test_brush_on_the_posed_mesh_lands_on_the_rest_mesh(app):
    V, F, deform, s = app.V, app.F, app.deform_tab, app.session
    C = V[F].mean(axis=1)
    client = _client()
    top = np.flatnonzero(C[:, 2] > 1.95)
    s.add_handle(top, fixed=False)
    s.set_motion(translate=[0.0, 0.2, 0.0])
    app.handles_changed()
    assert app.wait_idle(60)
    side = np.flatnonzero(np.isclose(C[:, 0], 0.3) & (np.abs(C[:, 2] - 1.5) < 0.05))
    f = int(side[np.argmin(np.abs(C[side, 1]))])
    shown = app.vertices[F[f]].mean(axis=0)
    deform.click_mode.value = "new fixed handle"
    deform.brush.value = 20.0
    assert deform.click(*_ray(client, shown), client) == f
    el, rest, radius = deform.last_brush
    np.testing.assert_allclose(rest, C[f], atol=1e-9)  # the posed hit, back on the rest mesh
    cam = Camera.of(client.camera)
    np.testing.assert_allclose(radius, 20.0 * (4.0 - shown[0]) / cam.focal)
    np.testing.assert_array_equal(s.handles[1].elements, s.geodesics.within_point(f, C[f], radius))
    # a pivot click puts the moving handle's gizmo where the click is on the shown mesh
    deform.click_mode.value = "set pivot"
    s.select(0)
    g = np.flatnonzero(np.isclose(C[:, 0], 0.3) & (C[:, 2] > 1.9))[0]
    q = app.vertices[F[g]].mean(axis=0)
    deform.click(*_ray(client, q), client)
    np.testing.assert_allclose(s.handles[0].gizmo_pose()[1], q, atol=1e-9)


def test_lasso_field_plane_mirror_and_history(app):
    V, F, deform, s = app.V, app.F, app.deform_tab, app.session
    C = V[F].mean(axis=1)
    client = _client()
    cam = Camera.of(client.camera)
    px, _ = cam.project(C)
    target = np.isclose(C[:, 0], 0.3) & (np.abs(C[:, 2] - 1.0) < 0.2) & (C[:, 1] > 0.15)
    (x0, y0), (x1, y1) = px[target].min(axis=0) - 1, px[target].max(axis=0) + 1
    quad = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]]) / [W, H]
    deform.lasso.value = json.dumps(quad.tolist())
    deform._on_lasso(SimpleNamespace(client=client))
    np.testing.assert_array_equal(s.handles[0].elements, np.flatnonzero(target))
    deform.lasso.value = "[[1, 2], oops"
    with pytest.raises(LieshapeError):
        deform._on_lasso(SimpleNamespace(client=client))
    deform.plane_point.value, deform.plane_normal.value = (0.0, 0.0, 1.8), (0.0, 0.0, 1.0)
    deform._on_plane(SimpleNamespace(client=client))
    np.testing.assert_array_equal(s.handles[1].elements, np.flatnonzero(C[:, 2] > 1.8))
    s.select(0)
    deform.mirror_axis.value = "y"
    deform._on_mirror(SimpleNamespace(client=client))
    got = C[s.handles[2].elements] * [1, -1, 1]  # back across y = 0: on the target's quads (their diagonals differ)
    assert len(got) == target.sum()
    assert np.linalg.norm(got[:, None] - C[target][None], axis=2).min(axis=1).max() < 0.05
    assert deform.history.value == "3: mirror handle 1 across y"
    assert deform.history.options[0] == "0: start" and len(deform.history.options) == 4
    assert app.wait_idle(60)  # (a refresh rewrites the list)
    deform.history.value = "1: add handle 1"  # as the page sets it, then its callback with the page's client
    assert len(s.handles) == 3, "a value set by the server must not move in the history"
    deform._on_history(SimpleNamespace(client=client))
    assert len(s.handles) == 1 and deform.history.options[-1] == "3: mirror handle 1 across y (undone)"
    deform._on_redo(None)
    assert len(s.handles) == 2


def test_a_brush_click_on_a_handle_in_a_new_mode_selects_it(app):
    V, F, deform, s = app.V, app.F, app.deform_tab, app.session
    C = V[F].mean(axis=1)
    client = _client()
    side = np.isclose(C[:, 0], 0.3)
    deform.brush.value = 20.0
    faces = [int(np.flatnonzero(side)[np.argmin(np.abs(C[side, 2] - z) + np.abs(C[side, 1]))]) for z in (0.5, 1.5)]
    for f in faces:
        deform.click(*_ray(client, C[f]), client)
    assert len(s.handles) == 2 and s.selected == 1 and len(s.handles[0].elements) > 5
    deform.click(*_ray(client, C[faces[0]] + [0, 0, 0.03]), client)  # inside handle 1's patch
    assert len(s.handles) == 2 and s.selected == 0
