"""The Files tab: open or upload a rest mesh, save the deformed mesh, save and load the handle set as ``lieshape
deform --handles`` JSON."""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

from ..errors import LieshapeError
from ..io.json_files import read_json
from .tab import Tab, file_path


class FilesTab(Tab):
    title = "Files"

    def build(self, gui) -> None:
        self.mesh_path = gui.add_text("Mesh file", "")
        self.button(gui, "Open mesh", self._on_open)
        up = gui.add_upload_button("Upload mesh", icon=None)
        up.on_upload(self.guarded("upload", self._on_upload))
        self.save_mesh_path = gui.add_text("Save mesh as", "deformed.obj")
        self.button(gui, "Save mesh", self._on_save_mesh)
        self.handles_path = gui.add_text("Handles file", "handles.json")
        self.button(gui, "Save handles", self._on_save_handles)
        self.button(gui, "Load handles", self._on_load_handles)

    def load_handles(self, path) -> None:
        """Replace the handle set by a ``--handles`` JSON file (LieshapeError when invalid)."""
        p = Path(path)
        data = read_json(p, "handles file")
        self.app.session.load_json(data, source=str(p))
        self.app.handles_changed(gizmos=True)

    def _open(self, V, F, name: str, verb: str, shown: str, client) -> None:
        self.app.open_mesh(V, F, name)
        self.app.say(verb, f"{shown}: {len(V)} vertices, {len(F)} elements", "green", client)

    def _on_open(self, event) -> None:
        from ..io.meshes import read_mesh

        path = self.mesh_path.value.strip()
        if not path:
            raise LieshapeError("type a mesh file path first")
        V, F = read_mesh(Path(path).expanduser())
        self._open(V, F, Path(path).name, "opened", path, event.client)

    def _on_upload(self, event) -> None:
        from ..io.meshes import read_mesh

        f = event.target.value
        name = Path(f.name).name or "upload.obj"
        with tempfile.TemporaryDirectory() as tmp:
            p = Path(tmp) / name
            p.write_bytes(f.content)
            try:
                V, F = read_mesh(p)
            except LieshapeError as exc:  # name the upload, not the temp path
                raise LieshapeError(str(exc).replace(str(p), name)) from None
        self._open(V, F, name, "uploaded", name, event.client)

    def _on_save_mesh(self, event) -> None:
        from ..io.meshes import MESH_FORMATS, write_mesh

        path = file_path(self.save_mesh_path.value, "mesh", MESH_FORMATS)
        self.app.wait_deform()
        write_mesh(path, self.app.vertices, self.app.F)
        self.app.say("saved mesh", str(path.resolve()), "green", event.client)

    def _on_save_handles(self, event) -> None:
        from ..io.arrays import atomic_write

        path = file_path(self.handles_path.value, "handles file")
        text = json.dumps(self.app.session.to_json(), indent=1) + "\n"
        atomic_write(path, lambda tmp: Path(tmp).write_text(text))
        replay = f"lieshape deform MESH --handles {path.name} --weights {self.app.engine.weights} -o OUT"
        self.app.say("saved handles", f"{path.resolve()} (replay: {replay})", "green", event.client)

    def _on_load_handles(self, event) -> None:
        path = file_path(self.handles_path.value)
        self.load_handles(path)
        self.app.say("loaded handles", f"{path}: {len(self.app.session.handles)} handles", "green", event.client)
