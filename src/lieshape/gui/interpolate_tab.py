"""The Interpolate tab: a path through a list of keyframes of one connectivity (mesh files, the rest mesh, poses
taken from the Deform tab; none added: the rest mesh and the current pose), at key times that may be uneven. Two
keys follow the chosen method, more the C1 ``lie-spline`` (:class:`.extras.KeyframePath`). The path is shown at the
slider's ``t`` (over all keys), played back and forth, and its frames saved in the server's folder (a frames folder
as ``lieshape interpolate -o`` writes it, asking before one is replaced) or downloaded (``.glb``, USD, or the
frames zipped). Paths are prepared and frames computed in the app's side worker."""

from __future__ import annotations

import tempfile
import threading
import time
from pathlib import Path

import numpy as np

from ..errors import LieshapeError
from ..registry import DEFAULT_MESH_INTERPOLATION
from .dialogs import confirm_overwrite
from .exports import (
    FRAMES_DOWNLOADS,
    check_frames_folder,
    default_name,
    frame_times,
    send_download,
    write_animation,
    zip_folder,
)
from .extras import INTERPOLATION_METHODS, KeyframePath, parse_times, read_pair
from .tab import ResultTab

FRAME_FORMATS = (".obj", ".ply", ".off")


class InterpolateTab(ResultTab):
    title = "Interpolate"
    view = "interpolation"
    node_name = "/interp/mesh"

    def __init__(self, app):
        super().__init__(app)
        self._interp: KeyframePath | None = None
        self._playing = False
        self.keys: list[tuple[str, np.ndarray]] = []  # (label, vertices) in time order

    def build(self, gui) -> None:
        gui.add_markdown(
            "Keyframes of one connectivity, at key times (uneven allowed; empty: 0, 1, 2, …). Two keys: the "
            "method's path; more: the C1 lie-spline. No keys added: the rest mesh and the current pose."
        )
        self.keys_md = gui.add_markdown("")
        self.key_path = gui.add_text("Key mesh file", "")
        self.button(gui, "Add key from file", self._on_add_file)
        self.button(gui, "Add current pose as key", self._on_add_pose)
        self.button(gui, "Add rest mesh as key", self._on_add_rest)
        self.button(gui, "Remove last key", self._on_remove_key)
        self.times_in = gui.add_text("Key times", "")
        self.method = gui.add_dropdown("Method", INTERPOLATION_METHODS, initial_value=DEFAULT_MESH_INTERPOLATION)
        self.button(gui, "Prepare", self._on_prepare)
        self.t_slider = gui.add_slider("t", -0.5, 1.5, 0.01, 0.5)
        self.t_slider.on_update(self.guarded("t", lambda e: self._request_frame()))
        self.button(gui, "Play / pause", self._on_play)
        self.info_md = gui.add_markdown("not prepared")
        with gui.add_folder("Frames"):
            self.n_frames = gui.add_number("Frames", 25, min=2, max=5000, step=1)
            self.frame_format = gui.add_dropdown("Frame format", FRAME_FORMATS, initial_value=FRAME_FORMATS[0])
            self.frames_dir = gui.add_text("Save frames to", "")
            self.button(gui, "Save frames", self._on_save_frames)
            self.download_format = gui.add_dropdown("Download as", FRAMES_DOWNLOADS, initial_value=FRAMES_DOWNLOADS[0])
            self.button(gui, "Download frames", self._on_download_frames)

    def reset(self) -> None:
        self._playing = False
        self._interp = None
        self.keys = []
        super().reset()
        self.info_md.content = "not prepared"
        self.frames_dir.value = default_name(self.app.name, "frames")
        self._show_keys()

    def close(self) -> None:
        self._playing = False

    # ------------------------------------------------------------------------------------------ keyframes

    def _show_keys(self) -> None:
        if not self.keys:
            self.keys_md.content = "Keys: rest mesh → current pose (none added)"
            return
        try:
            times = parse_times(self.times_in.value, len(self.keys)).tolist()
        except LieshapeError:
            times = [None] * len(self.keys)
        rows = [f"{i + 1}. {label}" + ("" if t is None else f" (t = {t:g})") for i, ((label, _), t) in
                enumerate(zip(self.keys, times, strict=True))]  # fmt: skip
        self.keys_md.content = "Keys:\n\n" + "\n".join(rows)

    def add_key(self, label: str, V: np.ndarray) -> None:
        if np.shape(V) != np.shape(self.app.V):
            raise LieshapeError(f"{label}: {len(V)} vertices, the open mesh has {len(self.app.V)}")
        self.keys.append((label, np.array(V, dtype=float)))
        self._show_keys()

    def _on_add_file(self, event) -> None:
        path = self.key_path.value.strip()
        if not path:
            raise LieshapeError("type a key mesh file path first")
        self.add_key(Path(path).name, read_pair(path, self.app.F, "open mesh"))

    def _on_add_pose(self, event) -> None:
        self.app.wait_deform()
        self.add_key(f"pose {len(self.keys) + 1}", self.app.vertices.copy())

    def _on_add_rest(self, event) -> None:
        self.add_key("rest mesh", self.app.V)

    def _on_remove_key(self, event) -> None:
        if not self.keys:
            raise LieshapeError("no keys to remove")
        self.keys.pop()
        self._show_keys()

    def key_meshes(self) -> tuple[list[str], list[np.ndarray]]:
        """The keys' labels and vertices: the added ones, or the rest mesh and the current pose."""
        if self.keys:
            return [k[0] for k in self.keys], [k[1] for k in self.keys]
        self.app.wait_deform()
        return ["rest mesh", "current pose"], [self.app.V, self.app.vertices.copy()]

    # ------------------------------------------------------------------------------------------ the path

    def _on_prepare(self, event) -> None:
        app = self.app
        labels, keys = self.key_meshes()
        times = parse_times(self.times_in.value, len(keys))
        method = self.method.value
        self._show_keys()

        def job():
            self.info_md.content = f"⏳ preparing {method if len(keys) == 2 else 'lie-spline'}…"
            path = KeyframePath(keys, app.F, times, method)
            lo, hi, step = path.slider_range()
            t = float(np.clip(self.t_slider.value, lo, hi))
            self._interp = path
            with app.scene_lock:
                self.t_slider.min, self.t_slider.max, self.t_slider.step = lo, hi, step
                self.t_slider.precision = max(0, int(-np.floor(np.log10(step))))
                self.t_slider.value = t
            span = ", ".join(f"{x:g}" for x in times)
            self.info_md.content = f"{path.method}: {' → '.join(labels)} at t = {span}"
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
                lo, hi = float(self.t_slider.min), float(self.t_slider.max)
                step = (hi - lo) / 100.0
                t = float(self.t_slider.value) + step
                self.t_slider.value = lo if t > hi + 1e-9 * (hi - lo) else t
                self.app.side_worker.wait_idle(5.0)
                time.sleep(0.04)
        except Exception as exc:  # noqa: BLE001
            self._playing = False
            self.app.error("play", exc)

    # ------------------------------------------------------------------------------------------ frames

    def frame_entries(self) -> tuple[KeyframePath, list[dict]]:
        """The prepared path and its frames' entries ``{"t": ...}``: evenly from the first key to the last."""
        path = self._interp
        if path is None:
            raise LieshapeError("prepare an interpolation first")
        t = frame_times(self.n_frames.value, float(path.times[0]), float(path.times[-1]))
        return path, [{"t": float(x)} for x in t]

    def _meta(self, path: KeyframePath) -> dict:
        labels = [k[0] for k in self.keys] or ["rest mesh", "current pose"]
        return {"mesh": self.app.name, "method": path.method, "keys": labels, "times": path.times.tolist()}

    def write_frames(self, folder, path: KeyframePath, entries: list[dict], ext: str) -> list[Path]:
        """Write the frames as ``lieshape interpolate -o folder`` does (all or nothing: ``io.frames``)."""
        from ..io.frames import write_frames

        return write_frames(folder, entries, lambda e: path(e["t"]), path.F, ext, meta=self._meta(path))

    def save_frames(self, folder, path: KeyframePath, entries: list[dict], ext: str, client=None) -> list[Path]:
        out = self.write_frames(folder, path, entries, ext)
        self.app.say("saved frames", f"{len(out)} frames in {Path(folder).resolve()}", "green", client)
        return out

    def _on_save_frames(self, event) -> None:
        from ..io.staging import check_folder

        text = self.frames_dir.value.strip()
        if not text:
            raise LieshapeError("type a folder for the frames first")
        folder = check_folder(Path(text).expanduser(), "the folder field", "frames folder")
        check_frames_folder(folder)
        path, entries = self.frame_entries()
        ext = self.frame_format.value

        def write() -> None:
            def job() -> None:
                self.save_frames(folder, path, entries, ext, event.client)

            self.app.side_worker.submit("save frames", job)

        confirm_overwrite(self.app, event.client, folder, write, "frames folder")

    def frames_download(self, suffix: str) -> tuple[str, bytes]:
        """(file name, bytes) of the frames as one ``.glb`` / USD animation, or a ``.zip`` of the frames folder."""
        if suffix not in FRAMES_DOWNLOADS:
            raise LieshapeError(f"frames download: {suffix!r} is none of {', '.join(FRAMES_DOWNLOADS)}")
        path, entries = self.frame_entries()
        stem = default_name(self.app.name, "frames")
        with tempfile.TemporaryDirectory(prefix=".lieshape-download.") as tmp:
            if suffix == ".zip":
                folder = Path(tmp) / stem
                self.write_frames(folder, path, entries, self.frame_format.value)
                return stem + ".zip", zip_folder(folder)
            frames = [path(e["t"]) for e in entries]
            times = np.arange(len(frames)) / 24.0
            p = Path(tmp) / (stem + suffix)
            write_animation(p, frames, path.F, times, self.app.up)
            return p.name, p.read_bytes()

    def _on_download_frames(self, event) -> None:
        suffix = self.download_format.value
        self.frame_entries()  # refuse at once when nothing is prepared

        def job():
            self.info_md.content = f"⏳ making the {suffix} download…"
            send_download(self.app, event.client, *self.frames_download(suffix))
            self.info_md.content = f"{self._interp.method if self._interp else ''}: downloaded {suffix}"

        self.app.side_worker.submit(f"download frames {suffix}", job)
