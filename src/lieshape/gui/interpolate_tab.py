"""The Interpolate tab: a path between two meshes of one connectivity (default: the rest mesh and the current
pose), shown at the slider's ``t`` and played back and forth. Paths are prepared and frames computed in the app's
side worker."""

from __future__ import annotations

import threading
import time

from ..errors import LieshapeError
from ..registry import DEFAULT_MESH_INTERPOLATION
from .extras import INTERPOLATION_METHODS, Interpolator, read_pair
from .tab import ResultTab


class InterpolateTab(ResultTab):
    title = "Interpolate"
    view = "interpolation"
    node_name = "/interp/mesh"

    def __init__(self, app):
        super().__init__(app)
        self._interp: Interpolator | None = None
        self._playing = False

    def build(self, gui) -> None:
        gui.add_markdown("Two meshes of one connectivity; empty fields: the rest mesh and the current pose.")
        self.mesh_a = gui.add_text("Mesh A", "")
        self.mesh_b = gui.add_text("Mesh B", "")
        self.method = gui.add_dropdown("Method", INTERPOLATION_METHODS, initial_value=DEFAULT_MESH_INTERPOLATION)
        self.button(gui, "Prepare", self._on_prepare)
        self.t_slider = gui.add_slider("t", -0.5, 1.5, 0.01, 0.5)
        self.t_slider.on_update(self.guarded("t", lambda e: self._request_frame()))
        self.button(gui, "Play / pause", self._on_play)
        self.info_md = gui.add_markdown("not prepared")

    def reset(self) -> None:
        self._playing = False
        self._interp = None
        super().reset()
        self.info_md.content = "not prepared"

    def close(self) -> None:
        self._playing = False

    def _on_prepare(self, event) -> None:
        app = self.app
        app.wait_deform()
        a, b = self.mesh_a.value.strip(), self.mesh_b.value.strip()
        V0 = read_pair(a, app.F, "current mesh") if a else app.V
        V1 = read_pair(b, app.F, "current mesh") if b else app.vertices.copy()
        method = self.method.value

        def job():
            self.info_md.content = f"⏳ preparing {method}…"
            self._interp = Interpolator(V0, V1, app.F, method)
            self.info_md.content = f"{method}: {a or 'rest mesh'} → {b or 'current pose'}"
            self._frame()
            app.show_view(self.view)

        self._interp = None
        app.side_worker.submit("prepare", job)

    def _request_frame(self) -> None:
        if self._interp is not None:
            self.app.side_worker.submit("frame", self._frame)

    def _frame(self) -> None:
        path = self._interp
        if path is None:
            return
        self.result_mesh.update(path(float(self.t_slider.value)))

    def _on_play(self, event) -> None:
        if self._interp is None:
            raise LieshapeError("prepare an interpolation first")
        self._playing = not self._playing
        if self._playing:
            threading.Thread(target=self._play, name="lieshape-play", daemon=True).start()

    def _play(self) -> None:
        try:
            while self._playing and self._interp is not None:
                t = float(self.t_slider.value) + 0.02
                self.t_slider.value = round(-0.5 if t > 1.5 + 1e-9 else t, 2)
                self.app.side_worker.wait_idle(5.0)
                time.sleep(0.04)
        except Exception as exc:  # noqa: BLE001
            self._playing = False
            self.app.error("play", exc)
