"""The Transfer tab: give this mesh (its rest pose) the deformation from a source rest mesh to a source pose, with
the transfer callable of :mod:`.extras`; shown in the transfer view and saved on demand."""

from __future__ import annotations

from pathlib import Path

from ..errors import LieshapeError
from .extras import read_pair, run_transfer
from .tab import ResultTab, file_path


class TransferTab(ResultTab):
    """``transfer``: the transfer callable, or None with ``why`` it is missing (the tab then says so)."""

    title = "Transfer"
    view = "transfer"
    node_name = "/transfer/mesh"

    def __init__(self, app, transfer, why: str):
        super().__init__(app)
        self.transfer, self.why = transfer, why
        self.result = None

    def build(self, gui) -> None:
        if self.transfer is None:
            gui.add_markdown(f"Deformation transfer is not available: {self.why}.")
            return
        gui.add_markdown(
            "Give this mesh (its rest pose) the deformation from a source rest mesh to a source pose. Registered "
            "meshes (one connectivity); for different meshes use `lieshape transfer --markers`."
        )
        self.source_rest = gui.add_text("Source rest mesh", "")
        self.source_pose = gui.add_text("Source pose mesh", "")
        methods = tuple(getattr(self.transfer, "methods", ()) or ())
        if methods:
            self.method = gui.add_dropdown("Method", methods, initial_value=self.transfer.method)

            def on_method(event):
                self.transfer.method = self.method.value

            self.method.on_update(self.guarded("method", on_method))
        self.button(gui, "Transfer", self._on_transfer)
        self.out_path = gui.add_text("Save result as", "transferred.obj")
        self.button(gui, "Save result", self._on_save)
        self.info_md = gui.add_markdown(" ")

    def reset(self) -> None:
        super().reset()
        self.result = None

    def _on_transfer(self, event) -> None:
        from ..io.meshes import read_mesh

        app = self.app
        a, b = self.source_rest.value.strip(), self.source_pose.value.strip()
        if not a or not b:
            raise LieshapeError("give the source rest mesh and the source pose")
        S0, FS = read_mesh(Path(a).expanduser())
        S1 = read_pair(b, FS, "source rest mesh")

        def job():
            self.info_md.content = "⏳ transferring…"
            X = run_transfer(self.transfer, S0, S1, FS, app.V, app.F)
            self.result = X
            self.result_mesh.update(X)
            self.info_md.content = f"transferred {Path(b).name} onto {app.name}"
            app.show_view(self.view)

        app.side_worker.submit("transfer", job)

    def _on_save(self, event) -> None:
        from ..io.meshes import MESH_FORMATS, write_mesh

        if self.result is None:
            raise LieshapeError("nothing transferred yet")
        path = file_path(self.out_path.value, "mesh", MESH_FORMATS)
        write_mesh(path, self.result, self.app.F)
        self.app.say("saved", str(path.resolve()), "green", event.client)
