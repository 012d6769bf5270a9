"""The Transfer tab: give this mesh (its rest pose) the deformation from a source rest mesh to a source pose: with
the transfer callable of :mod:`.extras` for registered meshes (one connectivity), or through a markers file for
different meshes, as ``lieshape transfer --markers`` does (:class:`.extras.MarkerTransfer`). The transfer view shows
the source pose beside the result; the result is saved (asking before a file is replaced) or downloaded."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..errors import LieshapeError
from .dialogs import confirm_overwrite
from .exports import MESH_DOWNLOADS, default_name, send_download, write_posed_mesh, written_bytes
from .extras import MarkerTransfer, read_pair, run_transfer, side_offset
from .picking import surface_of
from .tab import ResultTab, file_path

SOURCE_COLOR = (190, 170, 120)


class TransferTab(ResultTab):
    """``transfer``: the transfer callable, or None with ``why`` it is missing (the tab then says so)."""

    title = "Transfer"
    view = "transfer"
    node_name = "/transfer/mesh"

    def __init__(self, app, transfer, why: str):
        super().__init__(app)
        self.transfer, self.why = transfer, why
        self.result = None
        self.source: tuple[np.ndarray, np.ndarray] | None = None  # (source pose, its faces) beside the result
        self.source_node: Any = None
        self.marker_transfer = MarkerTransfer()

    def build(self, gui) -> None:
        if self.transfer is None:
            gui.add_markdown(f"Deformation transfer is not available: {self.why}.")
            return
        gui.add_markdown(
            "Give this mesh (its rest pose) the deformation from a source rest mesh to a source pose. Registered "
            "meshes (one connectivity) need nothing else; different meshes need a markers file (`.cons` / "
            "`.json` pairs of source and target vertices, as `lieshape transfer --markers`)."
        )
        self.source_rest = gui.add_text("Source rest mesh", "")
        self.source_pose = gui.add_text("Source pose mesh", "")
        self.markers_path = gui.add_text("Markers file", "")
        self.repair = gui.add_checkbox("Repair source meshes", False, hint="merge duplicate vertices and faces")
        methods = tuple(getattr(self.transfer, "methods", ()) or ())
        if methods:
            self.method = gui.add_dropdown("Method", methods, initial_value=self.transfer.method)

            def on_method(event):
                self.transfer.method = self.method.value

            self.method.on_update(self.guarded("method", on_method))
        self.button(gui, "Transfer", self._on_transfer)
        self.out_path = gui.add_text("Save result as", "")
        self.button(gui, "Save result", self._on_save)
        self.result_format = gui.add_dropdown("Result format", MESH_DOWNLOADS, initial_value=MESH_DOWNLOADS[0])
        self.button(gui, "Download result", self._on_download)
        self.info_md = gui.add_markdown(" ")

    def reset(self) -> None:
        super().reset()
        self.result = None
        self._remove_source()
        if self.transfer is not None:
            self.out_path.value = default_name(self.app.name, "transfer")

    def set_visible(self, shown: bool) -> None:
        super().set_visible(shown)
        if self.source_node is not None:
            self.source_node.visible = shown

    def _remove_source(self) -> None:
        if self.source_node is not None:
            self.source_node.remove()
        self.source_node, self.source = None, None

    def _show(self, X: np.ndarray, S1: np.ndarray, FS: np.ndarray) -> None:
        """The result in place, the source pose beside it (offset along a horizontal axis)."""
        app = self.app
        self.result_mesh.update(X)
        tris, _ = surface_of(FS)
        offset = side_offset(S1, X, app.up)
        with app.scene_lock:
            first = self.source is None
            self._remove_source()
            self.source_node = app.server.scene.add_mesh_simple(
                "/transfer/source",
                S1,
                tris,
                color=SOURCE_COLOR,
                side="double",
                position=tuple(float(x) for x in offset),
                visible=app.current_view == self.view,
            )
            self.source = (S1, FS)
            if first:  # the first result on this mesh: every page's camera turned to both, from where it looks
                self._frame_both(np.vstack([X, S1 + offset]))

    def _frame_both(self, points: np.ndarray) -> None:
        lo, hi = points.min(axis=0), points.max(axis=0)
        centre, size = 0.5 * (lo + hi), float(np.linalg.norm(hi - lo))
        for c in self.app.server.get_clients().values():
            d = np.asarray(c.camera.position, dtype=float) - np.asarray(c.camera.look_at, dtype=float)
            d = d / (np.linalg.norm(d) or 1.0)
            c.camera.position = tuple(centre + 1.1 * size * d)
            c.camera.look_at = tuple(centre)  # after the position: viser keeps the direction when it moves

    @property
    def method_name(self) -> str:
        method = getattr(self, "method", None)
        return method.value if method is not None else "lie"

    def _on_transfer(self, event) -> None:
        from ..io.meshes import read_mesh

        app = self.app
        a, b = self.source_rest.value.strip(), self.source_pose.value.strip()
        markers = self.markers_path.value.strip()
        if not a or not b:
            raise LieshapeError("give the source rest mesh and the source pose")
        S0, FS = read_mesh(Path(a).expanduser(), repair=self.repair.value)
        if self.repair.value:
            S1, F1 = read_mesh(Path(b).expanduser(), repair=True)
            if not np.array_equal(F1, FS):
                raise LieshapeError(f"{b}: connectivity differs from the source rest mesh's")
        else:
            S1 = read_pair(b, FS, "source rest mesh")
        if len(S1) != len(S0):
            raise LieshapeError(f"{b}: {len(S1)} vertices, the source rest mesh has {len(S0)}")
        registered = FS.shape == app.F.shape and np.array_equal(FS, app.F)
        if not markers and not registered:
            raise LieshapeError(
                f"{a}: connectivity differs from {app.name}'s: give a markers file (source and target vertex pairs)"
            )
        method, V, F, name = self.method_name, app.V, app.F, app.name

        def job():
            how = f"through the markers of {Path(markers).name}" if markers else "(registered)"
            self.info_md.content = f"⏳ transferring {how}…"
            app.set_busy(True, f"⏳ transferring {how}…")
            try:
                if markers:
                    X = self.marker_transfer(method, markers, S0, S1, FS, V, F)
                else:
                    X = run_transfer(self.transfer, S0, S1, FS, V, F)
            finally:
                app.set_busy(False)
                app.update_status()
            self.result = X
            self._show(X, S1, FS)
            self.info_md.content = f"transferred {Path(b).name} onto {name} {how} (the source pose beside it)"
            app.show_view(self.view)

        app.side_worker.submit("transfer", job)

    def _on_save(self, event) -> None:
        from ..io.meshes import MESH_FORMATS

        if self.result is None:
            raise LieshapeError("nothing transferred yet")
        path = file_path(self.out_path.value, "mesh", MESH_FORMATS)
        X, F, app = self.result, self.app.F, self.app

        def write() -> None:
            write_posed_mesh(path, X, F, app.up)
            app.say("saved", str(path.resolve()), "green", event.client)

        confirm_overwrite(app, event.client, path, write, "mesh")

    def _on_download(self, event) -> None:
        if self.result is None:
            raise LieshapeError("nothing transferred yet")
        X, F, app = self.result, self.app.F, self.app
        name = Path(default_name(app.name, "transfer")).with_suffix(self.result_format.value).name
        send_download(app, event.client, name, written_bytes(name, lambda p: write_posed_mesh(p, X, F, app.up)))
