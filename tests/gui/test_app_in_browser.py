"""``lieshape gui`` end to end in real headless Chromium (Playwright, software WebGL).

The server runs in-process on a free port with a small bar. The test sees the mesh rendered (against the empty
scene of another view), clicks two known faces at their projected screen positions (camera as the page reports
it), grows both handles by a ring, types a 540 degree twist into the numeric panel, drags the gizmo (the angle
stays 540), and checks that the picture changes and that the server's vertices are ``Deformer(...).update(...)``
for the handle set it saved as ``--handles`` JSON (read back with ``read_handles``). It also checks that a click
breaking the handle rules and a missing file give messages in the page while the server lives on, and undo.

Needs Debian's chromium at /usr/bin/chromium (``apt-get install chromium``); without it the test fails, unless
LIESHAPE_SKIP_BROWSER=1. LIESHAPE_BROWSER_SHOTS=DIR keeps the screenshots.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

from _browser import need_browser
from lieshape.gui.headless import CHROMIUM, CHROMIUM_ARGS, free_port, launch, open_app, wait_for  # noqa: F401 (shared)
from lieshape.gui.headless import choose as _choose
from lieshape.gui.headless import row_inputs as _row_inputs

pytestmark = pytest.mark.slow  # the app driven in headless Chromium

W, H = 1280, 800
TIMEOUT = 90.0  # seconds for any one state to be reached (software WebGL is slow)


def _wait(cond, what: str, timeout: float = TIMEOUT):
    return wait_for(cond, what, timeout)


def _project(camera, points: np.ndarray) -> np.ndarray:
    """Pixel positions (k, 2) of world points for the page's camera (OpenCV convention: P_world = R p_cam + t)."""
    from lieshape.gui.session import quaternion_matrix

    R = quaternion_matrix(camera.wxyz)
    p = (np.atleast_2d(points) - camera.position) @ R  # R^T (x - t)
    assert (p[:, 2] > 0).all(), "points behind the camera"
    f = 0.5 * H / np.tan(0.5 * camera.fov)  # fov is vertical
    return np.column_stack([0.5 * W + f * p[:, 0] / p[:, 2], 0.5 * H + f * p[:, 1] / p[:, 2]])


def _shot(page, name: str) -> np.ndarray:
    """A screenshot as an (H, W, 3) array; also written to $LIESHAPE_BROWSER_SHOTS/name.png when that is set."""
    import io

    from PIL import Image

    png = page.screenshot()
    folder = os.environ.get("LIESHAPE_BROWSER_SHOTS")
    if folder:
        os.makedirs(folder, exist_ok=True)
        with open(os.path.join(folder, f"{name}.png"), "wb") as f:
            f.write(png)
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


# the 3D view left free by the panel (right) and the notifications (top left)
VIEW = (slice(120, H - 60), slice(360, W - 440))


def _changed(a: np.ndarray, b: np.ndarray) -> float:
    """Fraction of pixels of the free 3D view that differ clearly between two screenshots."""
    return float((np.abs(a[VIEW] - b[VIEW]).max(axis=2) > 40).mean())


def _settle(page, app, frames: int = 2):
    """Wait for the server's workers, then for the page to render a few frames."""
    assert app.wait_idle(TIMEOUT), "the server's workers did not finish"
    page.evaluate(
        "n => new Promise(r => { const f = () => (--n > 0 ? requestAnimationFrame(f) : r()); "
        "requestAnimationFrame(f); })",
        frames,
    )
    page.wait_for_timeout(700)


def _visible_faces(V, F, camera):
    """Faces turned towards the camera, with their centroid pixels and their pixel areas."""
    c = V[F].mean(axis=1)
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    front = np.einsum("ij,ij->i", n, camera.position - c) > 0
    px = _project(camera, V[F].reshape(-1, 3)).reshape(-1, 3, 2)
    e1, e2 = px[:, 1] - px[:, 0], px[:, 2] - px[:, 0]
    area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    return front, _project(camera, c), area


def test_gui_in_chromium(tmp_path):
    sync_playwright = need_browser()
    from lieshape.deform.deformer import Deformer
    from lieshape.deform.handles import read_handles
    from lieshape.gui.app import GuiApp
    from lieshape.gui.picking import grow_rings, touching
    from lieshape.io.meshes import read_mesh
    from lieshape.meshes.dual_graph import dual_graph
    from lieshape.shapes import bar

    V, F = bar(length=2.0, width=0.6, depth=0.6, segments=(8, 2, 2))  # 144 faces
    A = dual_graph(F)
    app = GuiApp(V, F, name="test bar", port=free_port(), transfer=None, weights="biharmonic")
    app.server.initial_camera.position = (2.3, -1.9, 2.9)
    app.server.initial_camera.look_at = (0.0, 0.0, 0.9)
    deform, files = app.deform_tab, app.files_tab
    deform.brush.value = 0  # one face per click (the brush has a test of its own: test_selection_in_browser)
    profile = tmp_path / "chromium-profile"
    try:
        with sync_playwright() as p:
            ctx = launch(p, profile, W, H)
            try:
                page, client = open_app(ctx, app, W, H, TIMEOUT)
                camera = client.camera

                # --- the mesh is rendered: compare with the empty scene of the interpolation view
                _wait(lambda: page.get_by_text("ready").count() > 0, "the status line")
                _settle(page, app)
                with_mesh = _shot(page, "with_mesh")
                _choose(page, "View", "interpolation")
                _wait(lambda: not deform._parts[0][0].visible, "the mesh to be hidden")
                _settle(page, app)
                empty = _shot(page, "empty")
                _choose(page, "View", "deformation")
                _wait(lambda: deform._parts[0][0].visible, "the mesh to be shown")
                _settle(page, app)
                assert _changed(with_mesh, empty) > 0.05, "the mesh does not show against the empty scene"
                assert float(with_mesh[VIEW].std()) > 10.0, "the 3D view is blank"

                # --- known faces at their screen positions: the biggest front face low on the bar, and on top
                front, px, area = _visible_faces(V, F, camera)
                inside = (px[:, 0] > 380) & (px[:, 0] < W - 460) & (px[:, 1] > 140) & (px[:, 1] < H - 80)
                centroid_z = V[F].mean(axis=1)[:, 2]
                low = front & inside & (centroid_z < 0.5)
                top = front & inside & np.isclose(centroid_z, 2.0)
                assert low.any() and top.any(), "the camera does not show the expected faces"
                fa = int(np.flatnonzero(low)[np.argmax(area[low])])
                fb = int(np.flatnonzero(top)[np.argmax(area[top])])

                page.mouse.click(*px[fa])  # "Click adds": new fixed handle (the default)
                _wait(lambda: len(app.session.handles) == 1, "a handle from the click")
                assert deform.last_pick == fa, f"picked element {deform.last_pick}, clicked at face {fa}"
                np.testing.assert_array_equal(app.session.handles[0].elements, [fa])
                assert app.session.handles[0].fixed, "the first handle is not fixed"
                page.get_by_role("button", name="Grow by rings").click()
                ring_a = grow_rings(A, [fa], 1)
                _wait(lambda: np.array_equal(app.session.handles[0].elements, ring_a), "handle 1 to grow")

                _choose(page, "Click adds", "new moving handle")
                _wait(lambda: deform.click_mode.value == "new moving handle", "the click mode")
                page.mouse.click(*px[fb])
                _wait(lambda: len(app.session.handles) == 2, "a second handle")
                assert deform.last_pick == fb, f"picked element {deform.last_pick}, clicked at face {fb}"
                assert not app.session.handles[1].fixed, "the second handle is not moving"
                page.get_by_role("button", name="Grow by rings").click()
                ring_b = grow_rings(A, [fb], 1, blocked=app.session.blocked(1))
                _wait(lambda: np.array_equal(app.session.handles[1].elements, ring_b), "handle 2 to grow")
                _settle(page, app)
                before = _shot(page, "before")

                # --- a click that would make handles share vertices: a message, nothing changes
                near = touching(F, np.isin(np.arange(len(V)), F[ring_a])) & ~np.isin(np.arange(len(F)), ring_a)
                near &= front & inside
                if near.any():
                    fc = int(np.flatnonzero(near)[np.argmax(area[near])])
                    page.mouse.click(*px[fc])
                    page.get_by_text("must not share vertices").first.wait_for()
                    assert len(app.session.handles) == 2, "a refused click changed the handles"

                # --- a 540 degree twist and a lift through the numeric panel
                _row_inputs(page, "Angle (deg)").first.fill("540")
                _row_inputs(page, "Translate").nth(2).fill("0.25")
                _row_inputs(page, "Angle (deg)").first.press("Tab")
                _wait(lambda: deform.angle_in.value == 540 and deform.translate_in.value[2] == 0.25, "the typed motion")
                page.get_by_role("button", name="Apply motion").click()
                _wait(lambda: app.session.handles[1].angle_deg == 540, "the motion to apply")
                _settle(page, app)
                after = _shot(page, "after")
                assert _changed(before, after) > 0.01, "the picture did not change with the motion"

                # --- drag the moving handle's gizmo up by its z arrow: the 540 degrees stay 540 (turns are kept)
                h = app.session.handles[1]
                # (near the arrow's head: lower down, the rotation arcs cross the shaft)
                start = _project(camera, h.center + h.translate + [0, 0, 0.85 * deform.gizmo_scale])[0]
                page.mouse.move(*start)
                page.mouse.down()
                for i in range(1, 11):
                    page.mouse.move(start[0], start[1] - 6 * i)
                    page.wait_for_timeout(100)
                page.mouse.up()
                _wait(lambda: app.session.handles[1].translate[2] > 0.3, "the gizmo drag to lift the handle")
                assert app.wait_idle(TIMEOUT), "the server's workers did not finish"
                angle = app.session.handles[1].angle_deg
                assert np.isclose(angle, 540.0, atol=1e-3), f"the drag changed the angle to {angle}"
                assert len(app.session.handles) == 2, "the drag changed the handles"

                # --- save the handle set and the mesh through the Files tab
                page.get_by_role("tab", name="Files").click()
                hpath, mpath = tmp_path / "handles.json", tmp_path / "deformed.obj"
                _row_inputs(page, "Handles file").first.fill(str(hpath))
                _wait(lambda: files.handles_path.value == str(hpath), "the handles path")
                page.get_by_role("button", name="Save handles").click()
                _wait(hpath.exists, "the handles file")
                _row_inputs(page, "Save mesh as").first.fill(str(mpath))
                _wait(lambda: files.save_mesh_path.value == str(mpath), "the mesh path")
                page.get_by_role("button", name="Save mesh").click()
                _wait(mpath.exists, "the mesh file")

                # --- the server's vertices are the deformer's for the saved handle set
                assert app.wait_idle(TIMEOUT), "the server's workers did not finish"
                handles = read_handles(hpath, len(F), 9, lambda el: V[np.unique(F[el])].mean(axis=0))
                assert [h.motion.fixed for h in handles] == [True, False], "saved handles: wrong kinds"
                np.testing.assert_array_equal(handles[0].elements, ring_a)
                np.testing.assert_array_equal(handles[1].elements, ring_b)
                np.testing.assert_allclose(np.linalg.norm(handles[1].motion.rotation), 3 * np.pi)
                want = Deformer(V, F, [h.elements for h in handles], "biharmonic").update([h.motion for h in handles])
                np.testing.assert_allclose(app.vertices, want, rtol=0, atol=1e-10)
                np.testing.assert_allclose(read_mesh(mpath)[0], want, rtol=0, atol=1e-10)
                top_v = np.unique(F[ring_b])
                assert np.abs(want[top_v] - V[top_v]).max() > 0.1, "the moving handle did not move"

                # --- a missing file: a message in the page, the server goes on
                _row_inputs(page, "Mesh file").first.fill(str(tmp_path / "missing.obj"))
                _wait(lambda: files.mesh_path.value.endswith("missing.obj"), "the mesh path")
                page.get_by_role("button", name="Open mesh").click()
                page.get_by_text("no such file").first.wait_for()
                assert len(app.session.handles) == 2, "a failed open changed the handles"

                # --- undo the drag (one step for the whole drag), then the typed motion
                page.get_by_role("tab", name="Deform").click()
                page.get_by_role("button", name="Undo").click()
                _wait(lambda: app.session.handles[1].translate[2] == 0.25, "undo of the drag")
                assert app.session.handles[1].angle_deg == 540, "undo of the drag did not restore the angle"
                page.get_by_role("button", name="Undo").click()
                _wait(lambda: app.session.handles[1].angle_deg == 0, "undo of the motion")
                assert app.wait_idle(TIMEOUT), "the server's workers did not finish"
                assert np.abs(app.vertices - V).max() < 1e-6, "undone to the rest pose, the mesh is not at rest"
            finally:
                ctx.close()
    finally:
        app.stop()
