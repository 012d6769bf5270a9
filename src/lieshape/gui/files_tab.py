"""The Files tab: open or upload a rest mesh, save or download the posed mesh, the handle set (``lieshape deform
--handles`` JSON) and the deformation as an animation (``.glb`` / USD).

Saves go to the server's folder under names that derive from the open mesh (reset when another opens:
:func:`.exports.default_name`), atomically, and ask before they replace a file (:func:`.dialogs.confirm_overwrite`).
Downloads are made by the same writers into a temporary folder and sent to the asking page. Opening another mesh
while the handles differ from the last saved, loaded or downloaded ones asks first: keep them (on a mesh of the
same connectivity; else download them first), drop them, or cancel.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from ..errors import LieshapeError
from ..io.json_files import read_json
from .dialogs import ask, confirm_overwrite
from .exports import (
    ANIMATION_DOWNLOADS,
    MESH_DOWNLOADS,
    default_name,
    deformation_frames,
    handles_fingerprint,
    handles_text,
    send_download,
    write_animation,
    write_posed_mesh,
    written_bytes,
)
from .tab import Tab, file_path


class FilesTab(Tab):
    title = "Files"

    def __init__(self, app):
        super().__init__(app)
        self.saved_handles: str | None = None  # the fingerprint of the handles last saved, loaded or downloaded

    def build(self, gui) -> None:
        self.mesh_path = gui.add_text("Mesh file", "")
        self.repair = gui.add_checkbox("Repair on open", False, hint="merge duplicate vertices and faces")
        self.button(gui, "Open mesh", self._on_open)
        up = gui.add_upload_button("Upload mesh", icon=None)
        up.on_upload(self.guarded("upload", self._on_upload))
        with gui.add_folder("Save in the server's folder"):
            self.save_mesh_path = gui.add_text("Save mesh as", "")
            self.button(gui, "Save mesh", self._on_save_mesh)
            self.handles_path = gui.add_text("Handles file", "")
            self.button(gui, "Save handles", self._on_save_handles)
            self.button(gui, "Load handles", self._on_load_handles)
        with gui.add_folder("Download"):
            self.mesh_format = gui.add_dropdown("Mesh format", MESH_DOWNLOADS, initial_value=MESH_DOWNLOADS[0])
            self.button(gui, "Download mesh", self._on_download_mesh)
            self.button(gui, "Download handles", self._on_download_handles)
            self.anim_frames = gui.add_number("Animation frames", 24, min=2, max=2000, step=1)
            self.anim_format = gui.add_dropdown(
                "Animation format", ANIMATION_DOWNLOADS, initial_value=ANIMATION_DOWNLOADS[0]
            )
            self.button(gui, "Download animation", self._on_download_animation)

    def reset(self) -> None:
        """Another mesh: save names of its own, no handles saved yet."""
        self.saved_handles = None
        self.save_mesh_path.value = default_name(self.app.name, "mesh")
        self.handles_path.value = default_name(self.app.name, "handles")

    # ------------------------------------------------------------------------------------------ handles

    def unsaved_handles(self) -> bool:
        """Whether there are handles that differ from the ones last saved, loaded or downloaded."""
        fp = handles_fingerprint(self.app.session)
        return fp is not None and fp != self.saved_handles

    def load_handles(self, path) -> None:
        """Replace the handle set by a ``--handles`` JSON file (LieshapeError when invalid)."""
        p = Path(path)
        data = read_json(p, "handles file")
        self.app.session.load_json(data, source=str(p))
        self.saved_handles = handles_fingerprint(self.app.session)
        self.app.handles_changed(gizmos=True)

    # ------------------------------------------------------------------------------------------ opening

    def _open(self, V, F, name: str, verb: str, shown: str, client) -> None:
        """Open the mesh, asking first when unsaved handles would be dropped."""
        app = self.app

        def do_open(keep: dict | None = None) -> None:
            app.open_mesh(V, F, name)
            if keep is not None:
                app.worker.submit("keep handles", lambda: self._keep(keep))
            app.say(verb, f"{shown}: {len(V)} vertices, {len(F)} elements", "green", client)

        if not self.unsaved_handles():
            do_open()
            return
        data = app.session.to_json()
        n = len(data["handles"])
        if F.shape == app.F.shape and np.array_equal(F, app.F):
            keep_label = "Keep handles"
            keep = lambda: do_open(data)  # noqa: E731
            how = "keep them (the new mesh has the same connectivity)"
        else:
            keep_label = "Download handles, then open"

            def keep() -> None:
                send_download(app, client, default_name(app.name, "handles"), handles_text(data).encode())
                do_open()

            how = "download them first (the new mesh has other faces: they do not fit it)"
        ask(
            app,
            client,
            "Unsaved handles",
            f"Opening **{shown}** drops the {n} handle{'s' if n != 1 else ''} of **{app.name}**, which are not "
            f"saved. {keep_label}: {how}.",
            [(keep_label, keep), ("Drop handles", do_open), ("Cancel", None)],
        )

    def _keep(self, data: dict) -> None:
        """The kept handles on the newly opened mesh (in the deformation worker, after the load): the same elements
        and motions, each rotation about the handle's centroid on the new mesh (its default pivot)."""
        data = {"handles": [{**h, "rotate": {k: v for k, v in h["rotate"].items() if k != "center"}} if "rotate" in h
                            else h for h in data["handles"]]}  # fmt: skip
        self.app.session.load_json(data, source="the kept handles")
        self.app.handles_changed(gizmos=True)

    def _on_open(self, event) -> None:
        from ..io.meshes import read_mesh

        path = self.mesh_path.value.strip()
        if not path:
            raise LieshapeError("type a mesh file path first")
        V, F = read_mesh(Path(path).expanduser(), repair=self.repair.value)
        self._open(V, F, Path(path).name, "opened", path, event.client)

    def _on_upload(self, event) -> None:
        from ..io.meshes import read_mesh

        f = event.target.value
        name = Path(f.name).name or "upload.obj"
        with tempfile.TemporaryDirectory() as tmp:
            p = Path(tmp) / name
            p.write_bytes(f.content)
            try:
                V, F = read_mesh(p, repair=self.repair.value)
            except LieshapeError as exc:  # name the upload, not the temp path
                raise LieshapeError(str(exc).replace(str(p), name)) from None
        self._open(V, F, name, "uploaded", name, event.client)

    # ------------------------------------------------------------------------------------------ saving

    def _on_save_mesh(self, event) -> None:
        from ..io.meshes import MESH_FORMATS

        app = self.app
        path = file_path(self.save_mesh_path.value, "mesh", MESH_FORMATS)
        app.wait_deform()
        V, F, up = app.vertices.copy(), app.F, app.up

        def write() -> None:
            write_posed_mesh(path, V, F, up)
            app.say("saved mesh", str(path.resolve()), "green", event.client)

        confirm_overwrite(app, event.client, path, write, "mesh")

    def _on_save_handles(self, event) -> None:
        from ..io.arrays import atomic_write

        app = self.app
        path = file_path(self.handles_path.value, "handles file")
        text = handles_text(app.session.to_json())
        weights = app.engine.weights

        def write() -> None:
            atomic_write(path, lambda tmp: Path(tmp).write_text(text))
            self.saved_handles = text
            replay = f"lieshape deform MESH --handles {path.name} --weights {weights} -o OUT"
            app.say("saved handles", f"{path.resolve()} (replay: {replay})", "green", event.client)

        confirm_overwrite(app, event.client, path, write, "handles file")

    def _on_load_handles(self, event) -> None:
        path = file_path(self.handles_path.value)
        self.load_handles(path)
        self.app.say("loaded handles", f"{path}: {len(self.app.session.handles)} handles", "green", event.client)

    # ------------------------------------------------------------------------------------------ downloads

    def mesh_download(self, suffix: str) -> tuple[str, bytes]:
        """(file name, bytes) of the posed mesh in the format of ``suffix``."""
        app = self.app
        if suffix not in MESH_DOWNLOADS:
            raise LieshapeError(f"mesh download: {suffix!r} is none of {', '.join(MESH_DOWNLOADS)}")
        app.wait_deform()
        V, F = app.vertices.copy(), app.F
        name = Path(default_name(app.name, "mesh")).with_suffix(suffix).name
        return name, written_bytes(name, lambda p: write_posed_mesh(p, V, F, app.up))

    def handles_download(self) -> tuple[str, bytes]:
        return default_name(self.app.name, "handles"), handles_text(self.app.session.to_json()).encode()

    def animation_download(self, suffix: str, count: int) -> tuple[str, bytes]:
        """(file name, bytes) of the handles' motion from rest to the pose, ``count`` frames, as ``.glb`` / USD."""
        app = self.app
        if suffix not in ANIMATION_DOWNLOADS:
            raise LieshapeError(f"animation download: {suffix!r} is none of {', '.join(ANIMATION_DOWNLOADS)}")
        app.wait_deform()
        frames, times = deformation_frames(app.engine, app.session.snapshot(), count)
        name = Path(default_name(app.name, "animation")).with_suffix(suffix).name
        return name, written_bytes(name, lambda p: write_animation(p, frames, app.F, times, app.up))

    def _on_download_mesh(self, event) -> None:
        send_download(self.app, event.client, *self.mesh_download(self.mesh_format.value))

    def _on_download_handles(self, event) -> None:
        name, data = self.handles_download()
        send_download(self.app, event.client, name, data)
        self.saved_handles = data.decode()

    def _on_download_animation(self, event) -> None:
        app = self.app
        app.set_busy(True, f"⏳ making the animation ({int(self.anim_frames.value)} frames)…")
        try:
            name, data = self.animation_download(self.anim_format.value, self.anim_frames.value)
        finally:
            app.set_busy(False)
            app.update_status()
        send_download(app, event.client, name, data)
