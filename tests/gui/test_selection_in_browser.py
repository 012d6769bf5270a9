"""The selection tools and editing comforts in real headless Chromium (one page for all the checks; software
WebGL is slow), each checked on the server's state: the session's element sets, pivot and history.

On a bar standing along z, seen from the side: a brush click (a round patch of the brush radius, converted from
pixels at the hit point by the page's camera), a Shift+drag box (the faces seen in it), a plane typed into the
panel and applied with Enter, a Ctrl+drag lasso, a handle mirrored across the symmetry plane, a pivot placed by a
click and by typed numbers (Enter), a typed angle applied with Enter, Ctrl+Z / Ctrl+Shift+Z, the Redo button and
the History list.

Needs Debian's chromium (see tests/_browser.py); LIESHAPE_BROWSER_SHOTS=DIR keeps the screenshots.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

from _browser import need_browser
from lieshape.gui.headless import free_port, launch, open_app, wait_for

pytestmark = pytest.mark.slow  # the app driven in headless Chromium

W, H = 1280, 800
TIMEOUT = 90.0


def _wait(cond, what: str):
    return wait_for(cond, what, TIMEOUT)


def _row_inputs(page, label: str):
    row = f"xpath=//label[normalize-space(text())='{label}']/ancestor::div[contains(@class, 'mantine-Flex-root')][1]"
    return page.locator(row).locator("input")


def _choose(page, label: str, option: str):
    _row_inputs(page, label).first.click()
    page.get_by_role("option", name=option, exact=True).click()


def _shot(page, name: str) -> None:
    folder = os.environ.get("LIESHAPE_BROWSER_SHOTS")
    if folder:
        os.makedirs(folder, exist_ok=True)
        page.screenshot(path=os.path.join(folder, f"{name}.png"))


def _settle(page, app):
    assert app.wait_idle(TIMEOUT), "the server's workers did not finish"
    page.wait_for_timeout(500)


def test_selection_tools_in_chromium(tmp_path):
    sync_playwright = need_browser()
    from lieshape.gui.app import GuiApp
    from lieshape.gui.regions import mirror_elements, plane_side
    from lieshape.gui.screen import Camera, elements_in_region
    from lieshape.shapes import bar

    V, F = bar(length=2.0, width=0.6, depth=0.6, segments=(20, 6, 6))
    C = V[F].mean(axis=1)
    N = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    app = GuiApp(V, F, name="bar", port=free_port(), transfer=None, weights="biharmonic")
    app.server.initial_camera.position = (2.3, -1.9, 2.9)
    app.server.initial_camera.look_at = (0.0, 0.0, 0.9)
    deform, s = app.deform_tab, app.session
    try:
        with sync_playwright() as p:
            ctx = launch(p, tmp_path / "chromium-profile", W, H)
            try:
                page, client = open_app(ctx, app, W, H, TIMEOUT)
                _wait(lambda: page.get_by_text("ready").count() > 0, "the status line")
                _settle(page, app)
                cam = Camera.of(client.camera)
                px, depth = cam.project(C)
                front = np.einsum("ij,ij->i", N, cam.position - C) > 0
                inside = (px[:, 0] > 400) & (px[:, 0] < W - 480) & (px[:, 1] > 140) & (px[:, 1] < H - 80)
                h = 2.0 / 20

                # --- brush: a round patch on the side facing the camera (x = +0.3), about z = 1
                _row_inputs(page, "Brush (px)").first.fill("30")
                _row_inputs(page, "Brush (px)").first.press("Tab")
                _wait(lambda: deform.brush.value == 30, "the brush radius")
                side = front & inside & np.isclose(C[:, 0], 0.3) & (np.abs(C[:, 2] - 1.0) < 0.1)
                fa = int(np.flatnonzero(side)[np.argmin(np.abs(C[side, 1]))])
                page.mouse.click(*px[fa])
                _wait(lambda: len(s.handles) == 1, "a handle from the brush")
                el, point, radius = deform.last_brush
                assert el == fa, f"the brush hit element {el}, clicked at face {fa}"
                z = float(cam.to_camera(point)[0, 2])
                np.testing.assert_allclose(radius, 30 * z / cam.focal, rtol=1e-9)  # pixels at the hit point
                patch = s.handles[0].elements
                np.testing.assert_array_equal(patch, s.geodesics.within_point(fa, point, radius))
                e = np.linalg.norm(C - point, axis=1)
                assert len(patch) > 10 and e[patch].max() < radius + h, "the patch is not the brush's disk"
                flat = np.isclose(C[:, 0], 0.3) & (np.abs(C[:, 1]) < 0.3 - h) & (e < radius - h)
                assert set(np.flatnonzero(flat)) <= set(patch), "the patch misses faces well inside the disk"
                _shot(page, "brush")

                # --- box: Shift+drag around the top end, a new moving handle of the faces seen in the box
                _choose(page, "Click adds", "new moving handle")
                _wait(lambda: deform.click_mode.value == "new moving handle", "the click mode")
                top = inside & (C[:, 2] > 1.7)
                x0, y0 = px[top].min(axis=0) - 15
                x1, y1 = px[top].max(axis=0) + 15
                page.keyboard.down("Shift")
                page.mouse.move(x0, y0)
                page.mouse.down()
                for i in range(1, 6):
                    page.mouse.move(x0 + (x1 - x0) * i / 5, y0 + (y1 - y0) * i / 5)
                page.mouse.up()
                page.keyboard.up("Shift")
                _wait(lambda: len(s.handles) == 2, "a handle from the box")
                boxed = s.handles[1].elements
                assert not s.handles[1].fixed
                want = elements_in_region(cam, V, app.tris, app.owner, box=((x0, y0), (x1, y1)))
                border = (np.abs(px[:, 0] - x0) < 2) | (np.abs(px[:, 0] - x1) < 2)
                border |= (np.abs(px[:, 1] - y0) < 2) | (np.abs(px[:, 1] - y1) < 2)
                assert set(np.setxor1d(boxed, want)) <= set(np.flatnonzero(border)), "the box took other faces"
                assert front[boxed].all(), "the box took faces hidden from the camera"
                in_box = (px[:, 0] > x0) & (px[:, 0] < x1) & (px[:, 1] > y0) & (px[:, 1] < y1)
                assert (in_box & ~front).any() and len(boxed) > 20, "no hidden face in the box: a weak check"
                _shot(page, "box")

                # --- plane: typed, applied with Enter in the normal's field: a fixed handle below z = 0.3
                _choose(page, "Click adds", "new fixed handle")
                _wait(lambda: deform.click_mode.value == "new fixed handle", "the click mode")
                for i, v in enumerate(("0", "0", "0.3")):
                    _row_inputs(page, "Plane point").nth(i).fill(v)
                for i, v in enumerate(("0", "0", "-1")):
                    _row_inputs(page, "Plane normal").nth(i).fill(v)
                _wait(lambda: tuple(deform.plane_normal.value) == (0, 0, -1), "the typed plane")
                _row_inputs(page, "Plane normal").nth(2).press("Enter")
                _wait(lambda: len(s.handles) == 3, "a handle from the plane (Enter)")
                below = plane_side(V, F, [0, 0, 0.3], [0, 0, -1])
                np.testing.assert_array_equal(s.handles[2].elements, below)
                np.testing.assert_array_equal(below, np.flatnonzero(C[:, 2] < 0.3))

                # --- lasso: Ctrl+drag a quadrilateral on the y = -0.3 side just above the plane's handle
                target = front & inside & np.isclose(C[:, 1], -0.3) & (C[:, 2] > 0.35) & (C[:, 2] < 0.6)
                (lx0, ly0), (lx1, ly1) = px[target].min(axis=0) - 8, px[target].max(axis=0) + 8
                quad = np.array([[lx0, ly0], [lx1, ly0], [lx1, ly1], [lx0, ly1], [lx0, ly0]])
                edges = zip(quad[:-1], quad[1:], strict=True)
                path = np.concatenate([np.linspace(a, b, 8, endpoint=False) for a, b in edges])
                lassoed = elements_in_region(cam, V, app.tris, app.owner, lasso=quad[:-1])
                want = s.free(lassoed, None)  # (before the lasso's handle blocks them)
                eye = np.array(client.camera.position)
                page.keyboard.down("Control")
                page.mouse.move(*path[0])
                page.mouse.down()
                for q in path[1:]:
                    page.mouse.move(*q)
                page.mouse.up()
                page.keyboard.up("Control")
                _wait(lambda: len(s.handles) == 4, "a handle from the lasso")
                np.testing.assert_allclose(client.camera.position, eye, err_msg="the lasso moved the camera")
                edge = (np.abs(px[:, 0] - lx0) < 2) | (np.abs(px[:, 0] - lx1) < 2)
                edge |= (np.abs(px[:, 1] - ly0) < 2) | (np.abs(px[:, 1] - ly1) < 2)
                odd = np.setxor1d(s.handles[3].elements, want)
                assert set(odd) <= set(np.flatnonzero(edge)), (
                    f"lasso: {len(s.handles[3].elements)} faces, want "
                    f"{len(want)}; {deform.lasso.value[:200]} vs {quad.tolist()}"
                )
                assert len(want) > 5 and len(want) < len(lassoed), "the lasso should meet the plane's handle"
                assert s.handles[3].fixed and front[s.handles[3].elements].all()
                _shot(page, "lasso")

                # --- mirror the brush patch across the x symmetry plane: a new fixed handle on the far side
                _choose(page, "Handle", f"1: {s.handles[0].describe()}")
                _wait(lambda: s.selected == 0, "handle 1 selected")
                page.get_by_role("button", name="Mirror handle").click()
                _wait(lambda: len(s.handles) == 5, "the mirrored handle")
                n, d = s.symmetry_plane("x")
                assert abs(abs(n[0]) - 1) < 1e-6 and abs(d) < 1e-6
                np.testing.assert_array_equal(s.handles[4].elements, mirror_elements(V, F, patch, n, d))
                np.testing.assert_allclose(np.sort(C[s.handles[4].elements] * [-1, 1, 1], axis=0),
                                           np.sort(C[patch], axis=0), atol=1e-9)  # fmt: skip

                # --- pivot of the moving handle: by a click on the mesh, then typed (Enter)
                _choose(page, "Handle", f"2: {s.handles[1].describe()}")
                _wait(lambda: s.selected == 1, "handle 2 selected")
                _choose(page, "Click adds", "set pivot")
                _wait(lambda: deform.click_mode.value == "set pivot", "the click mode")
                fb = int(np.flatnonzero(side)[np.argmax(C[side, 2])])
                page.mouse.click(*px[fb])
                _wait(lambda: s.handles[1].pivot_set, "the clicked pivot")
                pv = s.handles[1].center
                a, b, c = V[F[fb]]
                uvw = np.linalg.lstsq(np.column_stack([b - a, c - a]), pv - a, rcond=None)[0]
                assert abs(np.cross(b - a, c - a) @ (pv - a)) < 1e-9 and (uvw > -0.05).all() and uvw.sum() < 1.05
                for i, v in enumerate(("0.1", "-0.2", "1.5")):
                    _row_inputs(page, "Pivot").nth(i).fill(v)
                _row_inputs(page, "Pivot").nth(2).press("Enter")
                _wait(lambda: np.allclose(s.handles[1].center, [0.1, -0.2, 1.5]), "the typed pivot (Enter)")
                assert s.to_json()["handles"][1]["rotate"]["center"] == [0.1, -0.2, 1.5]

                # --- a typed angle applied with Enter
                _row_inputs(page, "Angle (deg)").first.fill("90")
                _row_inputs(page, "Angle (deg)").first.press("Enter")
                _wait(lambda: s.handles[1].angle_deg == 90, "the typed angle (Enter)")
                _settle(page, app)
                _shot(page, "pivot_angle")
                pose = s.handles[1].matrix()
                np.testing.assert_allclose(pose @ [0.1, -0.2, 1.5, 1], [0.1, -0.2, 1.5, 1], atol=1e-12)

                # --- Ctrl+Z / Ctrl+Shift+Z (outside the fields), the Redo button, the History list
                steps = len(s.history()[0])
                page.evaluate("document.activeElement && document.activeElement.blur()")
                page.keyboard.press("Control+z")
                _wait(lambda: s.handles[1].angle_deg == 0, "Ctrl+Z")
                assert len(s.history()[0]) == steps - 1 and s.history()[1] == ["motion of handle 2"]
                page.keyboard.press("Control+Shift+z")
                _wait(lambda: s.handles[1].angle_deg == 90, "Ctrl+Shift+Z")
                page.get_by_role("button", name="Undo").click()
                _wait(lambda: s.handles[1].angle_deg == 0, "the Undo button")
                page.get_by_role("button", name="Redo").click()
                _wait(lambda: s.handles[1].angle_deg == 90, "the Redo button")
                _choose(page, "History", "2: add handle 2")
                _wait(lambda: len(s.handles) == 2 and len(s.history()[0]) == 2, "the history step")
                assert s.history()[1][0] == "add handle 3"
                _settle(page, app)
            finally:
                ctx.close()
    finally:
        app.stop()
