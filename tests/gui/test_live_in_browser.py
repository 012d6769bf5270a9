"""Live editing in real headless Chromium (Playwright, software WebGL), checked on the server's side.

A bar with a fixed and a moving handle opens in the page; the page's frames are watched by the init script of
``lieshape bench gui``. A motion typed and applied in the panel, and its undo, reach the page as new vertex
positions only (viser's queued messages: updates of the parts' ``vertices``, no faces, the same scene nodes) and
change the picture; the "Colours" dropdown makes the parts anew in the weight levels of the selected handle
(gui.colours) and changes the picture; the legend explains them; "ready" shows in the status line.
"""

from __future__ import annotations

import numpy as np
import pytest

from _browser import need_browser
from lieshape.gui.headless import choose, free_port, launch, open_app, row_inputs, wait_for

pytestmark = pytest.mark.slow  # the app driven in headless Chromium

W, H = 1280, 800
TIMEOUT = 90.0


class _Recorder:
    def __init__(self, app):
        self.messages: list = []
        handler = app.server._websock_server
        original = handler.queue_message

        def record(message):
            self.messages.append(message)
            return original(message)

        handler.queue_message = record

    def mesh(self) -> list:
        return [m for m in self.messages if str(getattr(m, "name", "")).startswith("/deform/mesh")]


def _only_positions(messages) -> bool:
    return bool(messages) and all(
        type(m).__name__ == "SceneNodeUpdateMessage" and set(m.updates) == {"vertices"} for m in messages
    )


def test_live_updates_and_colours_in_chromium(tmp_path):
    sync_playwright = need_browser()
    from lieshape.bench.gui import SAMPLER_JS, _now_ms, _Screen
    from lieshape.gui import colours
    from lieshape.gui.app import GuiApp
    from lieshape.shapes import bar

    V, F = bar(length=2.0, width=0.6, depth=0.6, segments=(8, 2, 2))
    app = GuiApp(V, F, name="live bar", port=free_port(), transfer=None, weights="biharmonic")
    deform = app.deform_tab
    z = V[F].mean(axis=1)[:, 2]
    app.session.add_handle(np.flatnonzero(z < 0.1), fixed=True)
    k = app.session.add_handle(np.flatnonzero(z > 1.9), fixed=False)
    app.handles_changed()
    assert app.wait_idle(TIMEOUT)
    try:
        with sync_playwright() as p:
            ctx = launch(p, tmp_path / "chromium-profile", W, H)
            try:
                ctx.add_init_script(SAMPLER_JS)
                t_open = _now_ms()
                page, _ = open_app(ctx, app, W, H, TIMEOUT)
                screen = _Screen(page)
                frames = screen.settle(t_open, "the page to open", shown=True)
                assert frames[-1][1] > 0.005, "no mesh on the screen"
                page.get_by_text("· ready").first.wait_for()
                parts = [part for part, _ in deform._parts]
                shows = deform.mesh.shows

                # --- a typed motion, applied: positions only, the same nodes, a new picture
                sent = _Recorder(app)
                row_inputs(page, "Angle (deg)").first.fill("120")
                row_inputs(page, "Angle (deg)").first.press("Tab")
                wait_for(lambda: deform.angle_in.value == 120, "the typed angle", TIMEOUT)
                before = screen.count()
                t0 = _now_ms()
                page.get_by_role("button", name="Apply motion").click()
                wait_for(lambda: app.session.handles[k].angle_deg == 120, "the motion", TIMEOUT)
                assert app.wait_idle(TIMEOUT)
                screen.settle(t0, "the motion")
                assert screen.count() > before, "the picture did not change with the motion"
                assert _only_positions(sent.mesh()), [type(m).__name__ for m in sent.mesh()]
                assert [part for part, _ in deform._parts] == parts and deform.mesh.shows == shows

                # --- undo: positions only again, back to the rest pose
                sent.messages.clear()
                t0 = _now_ms()
                page.get_by_role("button", name="Undo").click()
                wait_for(lambda: app.session.handles[k].angle_deg == 0, "the undo", TIMEOUT)
                assert app.wait_idle(TIMEOUT)
                screen.settle(t0, "the undo")
                assert _only_positions(sent.mesh()) and deform.mesh.shows == shows
                np.testing.assert_allclose(app.vertices, V, atol=1e-9)

                # --- the weights of the selected handle as colours: parts made anew in the weight levels
                page.get_by_text("2: moving").first.wait_for()  # the legend explains the handle colours
                t0 = _now_ms()
                choose(page, "Colours", "weights of the selected handle")
                wait_for(lambda: deform.mesh.shows == shows + 1, "the weight colours", TIMEOUT)
                assert app.wait_idle(TIMEOUT)
                frames = screen.settle(t0, "the weight colours")
                assert any(f[4] > 100 for f in frames), "the picture did not change with the colours"
                W_ = app.engine.deformer(app.session.snapshot()).W
                level, cols = colours.weight_levels(W_[:, k], app.owner)
                assert sorted(part.color for part, _ in deform._parts) == sorted(cols[i] for i in set(level.tolist()))
                page.get_by_text(f"weight of handle {k + 1}").first.wait_for()
            finally:
                ctx.close()
    finally:
        app.stop()
