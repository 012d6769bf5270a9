"""The browser app (viser): thin wiring of :mod:`.session`, :mod:`.picking` and :mod:`.extras` to the page.

Threads: viser runs callbacks in its thread pool (gizmo callbacks on its event loop); they change the
:class:`~.session.HandleSession` (which locks) and ask the deform worker for a refresh. The worker alone computes
weights and vertices and updates the scene, the latest request winning, so a drag never queues up stale poses. The
interpolation / transfer tabs have a worker of their own. Every callback catches its errors and shows them in the
page (a notification and the panel's message line): the server does not die on bad input.

``app.vertices`` is what the page shows of the deformation: ``DeformEngine.vertices(app.session.snapshot())``.
"""

from __future__ import annotations

import functools
import json
import sys
import tempfile
import threading
import time
import traceback
from pathlib import Path

import numpy as np

from ..errors import LieshapeError
from ..io.json_files import read_json
from .extras import INTERPOLATION_METHODS, Interpolator, find_transfer, read_pair, run_transfer
from .picking import pick_element, surface_of
from .session import WEIGHTS, DeformEngine, HandleSession
from .worker import LatestWorker

CLICK_MODES = ("new fixed handle", "new moving handle", "add to selected handle", "select handle", "off")
VIEWS = ("deformation", "interpolation", "transfer")
FREE_COLOR = (150, 170, 200)
FIXED_COLOR, FIXED_SELECTED = (200, 60, 60), (255, 120, 120)
MOVING_COLOR, MOVING_SELECTED = (225, 140, 30), (255, 215, 60)
RESULT_COLOR = (120, 190, 140)
_AUTO = object()


def _view_direction(up: str) -> np.ndarray:
    """Unit vector from the mesh centre to the initial camera: mostly sideways, a little from above."""
    axis = "xyz".index(up.strip()[-1].lower())
    sign = -1.0 if up.strip().startswith("-") else 1.0
    d = np.array([0.9, -0.7, 0.9])
    d = np.roll(d, axis - 2)  # the third component lies along the up axis
    d[axis] = sign * abs(d[axis]) * 0.5
    return d / np.linalg.norm(d)


class GuiApp:
    """A viser server showing one mesh and its handles. ``GuiApp(V, F)`` starts serving at once (background
    threads); ``serve_forever()`` blocks, ``stop()`` ends it. ``transfer``: a transfer callable / object (see
    :mod:`.extras`), None for none, default: look in ``lieshape.transfer``."""

    def __init__(
        self,
        V,
        F,
        *,
        name: str = "mesh",
        host: str = "127.0.0.1",
        port: int = 8080,
        weights: str = "biharmonic",
        transfer=_AUTO,
        up: str = "+z",
        verbose: bool = False,
    ):
        import viser

        if weights not in WEIGHTS:
            raise LieshapeError(f"unknown weights {weights!r}; choose one of {', '.join(WEIGHTS)}")
        self.server = viser.ViserServer(host=host, port=port, verbose=verbose)
        self.server.scene.set_up_direction(up)
        self.up = up
        self.weights = weights
        self._scene_lock = threading.RLock()
        self._handlers = 0  # GUI callbacks running now (wait_idle waits for them: they submit the jobs)
        self._handlers_cond = threading.Condition()
        self._parts: list = []
        self._gizmos: dict[int, object] = {}
        self._parts_key = None
        self._gizmo_key = None
        self._syncing = False
        self._dragging = 0
        self._playing = False
        self._interp: Interpolator | None = None
        self._interp_node = None
        self._transfer_node = None
        self._transfer_result = None
        self.status_text = ""
        self.message = ""
        self.vertices = None
        self.last_pick: int | None = None
        if transfer is _AUTO:
            self.transfer, self.transfer_why = find_transfer()
        elif transfer is None:
            self.transfer, self.transfer_why = None, "no deformation transfer was given"
        else:
            self.transfer, self.transfer_why = find_transfer(transfer)
        self.worker = LatestWorker("lieshape-deform", on_error=self._job_error)
        self.side_worker = LatestWorker("lieshape-tabs", on_error=self._job_error)
        self._build_gui()
        self._load(np.asarray(V, dtype=float), np.asarray(F, dtype=np.int64), name)

    # ------------------------------------------------------------------------------------------ lifecycle

    @property
    def port(self) -> int:
        return self.server.get_port()

    @property
    def url(self) -> str:
        host = self.server.get_host()
        shown = "127.0.0.1" if host in ("0.0.0.0", "") else ("[::1]" if host == "::" else host)
        return f"http://{shown}:{self.port}/"

    def wait_idle(self, timeout: float = 60.0) -> bool:
        """Block until no GUI callback is running and both workers are idle (for scripts and tests).

        The callbacks first: one that has changed the session but not yet submitted its job would otherwise leave
        the workers idle for a moment (an undo followed at once by this call saw the old vertices)."""
        end = time.monotonic() + timeout
        with self._handlers_cond:
            if not self._handlers_cond.wait_for(lambda: self._handlers == 0, timeout):
                return False
        ok = self.worker.wait_idle(max(end - time.monotonic(), 0.0))
        return ok and self.side_worker.wait_idle(max(end - time.monotonic(), 0.0)) and self.worker.wait_idle(0.1)

    def serve_forever(self) -> None:
        try:
            while True:
                time.sleep(3600)
        finally:
            self.stop()

    def stop(self) -> None:
        self._playing = False
        self.worker.stop()
        self.side_worker.stop()
        self.server.stop()

    # ------------------------------------------------------------------------------------------ messages

    def _say(self, title: str, body: str, color: str = "blue", client=None) -> None:
        """A notification (to ``client``, or to every client) and the panel's message line."""
        self.message = f"{title}: {body}" if body else title
        icon = {"red": "⚠️ ", "green": "✔ "}.get(color, "")
        try:
            self.message_md.content = f"{icon}**{title}**" + (f" — {body}" if body else "")
            clients = [client] if client is not None else list(self.server.get_clients().values())
            for c in clients:
                c.add_notification(title, body or " ", color=color, auto_close_seconds=8.0)
        except Exception:  # noqa: BLE001 - a client that went away must not break the caller
            traceback.print_exc()

    def _error(self, what: str, exc: BaseException, client=None) -> None:
        if not isinstance(exc, LieshapeError):
            traceback.print_exception(exc, file=sys.stderr)
            text = f"{type(exc).__name__}: {exc}"
        else:
            text = str(exc)
        self._say(f"{what} failed", text, "red", client)

    def _job_error(self, exc: BaseException) -> None:
        self._set_busy(False)
        self._error("background job", exc)

    def _guard(self, what: str):
        """Decorator for GUI callbacks: errors become messages in the page."""

        def deco(fn):
            @functools.wraps(fn)
            def wrapper(event=None):
                with self._handlers_cond:
                    self._handlers += 1
                try:
                    return fn(event)
                except Exception as exc:  # noqa: BLE001
                    self._error(what, exc, getattr(event, "client", None))
                finally:
                    with self._handlers_cond:
                        self._handlers -= 1
                        self._handlers_cond.notify_all()

            return wrapper

        return deco

    # ------------------------------------------------------------------------------------------ GUI

    def _build_gui(self) -> None:
        gui = self.server.gui
        gui.configure_theme(control_width="large")
        self.status_md = gui.add_markdown("starting…")
        self.progress = gui.add_progress_bar(100.0, animated=True, visible=False)
        self.message_md = gui.add_markdown(" ")
        self.view = gui.add_dropdown("View", VIEWS, initial_value="deformation")
        self.view.on_update(self._guard("view")(lambda e: self._show_view(self.view.value)))
        tabs = gui.add_tab_group()
        with tabs.add_tab("Deform"):
            self._build_deform_tab(gui)
        with tabs.add_tab("Interpolate"):
            self._build_interp_tab(gui)
        with tabs.add_tab("Transfer"):
            self._build_transfer_tab(gui)
        with tabs.add_tab("Files"):
            self._build_files_tab(gui)

    def _button(self, gui, label: str, fn, **kw):
        b = gui.add_button(label, **kw)
        b.on_click(self._guard(label.lower())(fn))
        return b

    def _build_deform_tab(self, gui) -> None:
        self.click_mode = gui.add_dropdown("Click adds", CLICK_MODES, initial_value="new fixed handle")
        self.handle_pick = gui.add_dropdown("Handle", ("none",), initial_value="none")
        self.handle_pick.on_update(self._guard("select")(self._on_handle_pick))
        self.weights_pick = gui.add_dropdown("Weights", WEIGHTS, initial_value=self.weights)
        self.weights_pick.on_update(self._guard("weights")(self._on_weights))
        self.rings = gui.add_number("Rings", 1, min=1, max=50, step=1)
        self._button(gui, "Grow by rings", self._on_grow)
        self._button(gui, "Fixed / moving", self._on_toggle_fixed)
        self._button(gui, "Remove handle", self._on_remove)
        with gui.add_folder("Motion of the selected handle"):
            self.axis_in = gui.add_vector3("Axis", (0.0, 0.0, 1.0), step=0.1)
            self.angle_in = gui.add_number("Angle (deg)", 0.0, step=1.0)
            self.translate_in = gui.add_vector3("Translate", (0.0, 0.0, 0.0), step=0.01)
            self._button(gui, "Apply motion", self._on_apply_motion)
        self._button(gui, "Undo", self._on_undo)
        self._button(gui, "Reset pose", self._on_reset)
        self._button(gui, "Clear handles", self._on_clear)
        gui.add_markdown(
            "Click the mesh to add handles (handles keep one ring apart). Drag a moving handle's gizmo, or type a "
            "motion: any angle, 540° twists one and a half turns."
        )

    def _build_interp_tab(self, gui) -> None:
        gui.add_markdown("Two meshes of one connectivity; empty fields: the rest mesh and the current pose.")
        self.interp_a = gui.add_text("Mesh A", "")
        self.interp_b = gui.add_text("Mesh B", "")
        self.interp_method = gui.add_dropdown("Method", INTERPOLATION_METHODS, initial_value="lie-winding")
        self._button(gui, "Prepare", self._on_interp_prepare)
        self.interp_t = gui.add_slider("t", -0.5, 1.5, 0.01, 0.5)
        self.interp_t.on_update(self._guard("t")(lambda e: self._request_interp()))
        self._button(gui, "Play / pause", self._on_play)
        self.interp_md = gui.add_markdown("not prepared")

    def _build_transfer_tab(self, gui) -> None:
        if self.transfer is None:
            gui.add_markdown(f"Deformation transfer is not available: {self.transfer_why}.")
            return
        gui.add_markdown(
            "Give this mesh (its rest pose) the deformation from a source rest mesh to a source pose. Registered "
            "meshes (one connectivity); for different meshes use `lieshape transfer --markers`."
        )
        self.source_rest = gui.add_text("Source rest mesh", "")
        self.source_pose = gui.add_text("Source pose mesh", "")
        methods = tuple(getattr(self.transfer, "methods", ()) or ())
        if methods:
            self.transfer_method = gui.add_dropdown("Method", methods, initial_value=self.transfer.method)

            def on_method(event):
                self.transfer.method = self.transfer_method.value

            self.transfer_method.on_update(self._guard("method")(on_method))
        self._button(gui, "Transfer", self._on_transfer)
        self.transfer_out = gui.add_text("Save result as", "transferred.obj")
        self._button(gui, "Save result", self._on_save_transfer)
        self.transfer_md = gui.add_markdown(" ")

    def _build_files_tab(self, gui) -> None:
        self.mesh_path = gui.add_text("Mesh file", "")
        self._button(gui, "Open mesh", self._on_open)
        up = gui.add_upload_button("Upload mesh", icon=None)
        up.on_upload(self._guard("upload")(self._on_upload))
        self.save_mesh_path = gui.add_text("Save mesh as", "deformed.obj")
        self._button(gui, "Save mesh", self._on_save_mesh)
        self.handles_path = gui.add_text("Handles file", "handles.json")
        self._button(gui, "Save handles", self._on_save_handles)
        self._button(gui, "Load handles", self._on_load_handles)

    # ------------------------------------------------------------------------------------------ mesh

    def _load(self, V: np.ndarray, F: np.ndarray, name: str) -> None:
        """Show a new rest mesh: new session, no handles (runs in the caller's thread)."""
        self._playing = False
        with self._scene_lock:
            self.V, self.F, self.name = V, F, name
            self.session = HandleSession(V, F)
            self.engine = DeformEngine(V, F, self.weights)
            self.tris, self.owner = surface_of(F)
            self.vertices = V.copy()
            self._interp = None
            for node in (self._interp_node, self._transfer_node):
                if node is not None:
                    node.remove()
            self._interp_node = self._transfer_node = self._transfer_result = None
            self._parts_key = self._gizmo_key = None
            lo, hi = V.min(axis=0), V.max(axis=0)
            self._diag = float(np.linalg.norm(hi - lo)) or 1.0
            self.gizmo_scale = max(0.15 * self._diag, 1e-3)
            self._rebuild_scene(self.session.snapshot(), self.session.structure_key())
            center = 0.5 * (lo + hi)
            eye = center + 1.3 * self._diag * _view_direction(self.up)
            self.server.initial_camera.look_at = tuple(center)
            self.server.initial_camera.position = tuple(eye)
            for c in self.server.get_clients().values():
                c.camera.look_at = tuple(center)
                c.camera.position = tuple(eye)
        self.interp_md.content = "not prepared"
        self._sync_panel()
        self._show_view("deformation")
        self._update_status()

    def _on_open(self, event) -> None:
        from ..io.meshes import read_mesh

        path = self.mesh_path.value.strip()
        if not path:
            raise LieshapeError("type a mesh file path first")
        V, F = read_mesh(Path(path).expanduser())
        self.worker.submit("load", lambda: self._load(V, F, Path(path).name))
        self._say("opened", f"{path}: {len(V)} vertices, {len(F)} elements", "green", event.client)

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
        self.worker.submit("load", lambda: self._load(V, F, name))
        self._say("uploaded", f"{name}: {len(V)} vertices, {len(F)} elements", "green", event.client)

    # ------------------------------------------------------------------------------------------ scene

    def _colors(self, spec, selected: bool):
        if spec.fixed:
            return FIXED_SELECTED if selected else FIXED_COLOR
        return MOVING_SELECTED if selected else MOVING_COLOR

    def _rebuild_scene(self, handles, key) -> None:
        """Mesh parts (free faces, each handle's faces) and one gizmo per moving handle."""
        scene = self.server.scene
        with self.server.atomic():
            for part, _ in self._parts:
                part.remove()
            self._parts = []
            group = np.full(len(self.F), -1)
            for k, h in enumerate(handles):
                group[h.elements] = k
            tri_group = group[self.owner]
            X = self.vertices
            selected = key[1]
            for k in range(-1, len(handles)):
                fi = np.flatnonzero(tri_group == k)
                if fi.size == 0:
                    continue
                vid, local = np.unique(self.tris[fi], return_inverse=True)
                color = FREE_COLOR if k < 0 else self._colors(handles[k], k == selected)
                part = scene.add_mesh_simple(
                    f"/deform/part_{k + 1}",
                    X[vid],
                    local.reshape(-1, 3),
                    color=color,
                    flat_shading=False,
                    side="double",
                    visible=self.view.value == "deformation",
                )
                part.on_click(self._on_mesh_click)
                self._parts.append((part, vid))
            gkey = key[0]
            if gkey != self._gizmo_key:
                for g in self._gizmos.values():
                    g.remove()
                self._gizmos = {}
                for k, h in enumerate(handles):
                    if not h.fixed:
                        self._gizmos[k] = self._add_gizmo(k, h)
                self._gizmo_key = gkey
        self._parts_key = key

    def _add_gizmo(self, k: int, spec):
        wxyz, pos = spec.gizmo_pose()
        g = self.server.scene.add_transform_controls(
            f"/deform/gizmo_{k + 1}",
            scale=self.gizmo_scale,
            depth_test=False,
            wxyz=tuple(wxyz),
            position=tuple(pos),
            visible=self.view.value == "deformation",
        )

        async def on_update(event, k=k):
            try:
                if event.phase == "start":
                    self._dragging += 1
                    self.session.checkpoint()
                    self.session.select(k)
                elif event.phase == "end":
                    self._dragging = max(self._dragging - 1, 0)
                self.session.set_pose(event.target.wxyz, event.target.position, index=k, undoable=False)
                if event.phase == "end":
                    self._sync_panel()
                self.request_refresh()
            except Exception as exc:  # noqa: BLE001
                self._error("gizmo", exc, event.client)

        g.on_update(on_update)
        return g

    def _sync_gizmos(self) -> None:
        """Put the gizmos where the handles' motions say (after a change not made by dragging)."""
        with self._scene_lock:
            handles = self.session.snapshot()
            for k, g in list(self._gizmos.items()):
                if k < len(handles) and not handles[k].fixed:
                    wxyz, pos = handles[k].gizmo_pose()
                    g.wxyz, g.position = tuple(wxyz), tuple(pos)

    def request_refresh(self) -> None:
        self.worker.submit("refresh", self._refresh)

    def _set_busy(self, busy: bool, text: str = "") -> None:
        self.progress.visible = busy
        if busy:
            self.status_md.content = text

    def _refresh(self) -> None:
        """Worker: vertices for the current handles (weights first when the handle set is new), then the scene."""
        session = self.session
        with session.lock:
            handles, key = session.snapshot(), session.structure_key()
        if self.engine.needs_setup(handles):
            n = len(handles)
            self._set_busy(True, f"⏳ computing {self.engine.weights} weights for {n} handle{'s' * (n != 1)}…")
        try:
            X = self.engine.vertices(handles)
        except LieshapeError as exc:
            self._say("invalid handle set", str(exc), "red")
            X = self.V.copy()
        finally:
            self._set_busy(False)
        if session is not self.session:  # a new mesh was opened meanwhile
            return
        with self._scene_lock:
            self.vertices = X
            self.shown_handles = handles
            if key != self._parts_key:
                self._rebuild_scene(handles, key)
                self._sync_panel()
            else:
                with self.server.atomic():
                    for part, vid in self._parts:
                        part.vertices = X[vid].astype(np.float32)
        self._update_status()

    def _update_status(self) -> None:
        hs = self.session.snapshot()
        nf = sum(h.fixed for h in hs)
        kind = "tets" if self.F.shape[1] == 4 else "faces"
        self.status_text = (
            f"**{self.name}**: {len(self.V)} vertices, {len(self.F)} {kind} · handles: {len(hs)} "
            f"({nf} fixed, {len(hs) - nf} moving) · {self.engine.weights} weights · ready"
        )
        self.status_md.content = self.status_text

    def _sync_panel(self) -> None:
        """Handle dropdown and motion fields from the session (server-side sets: callbacks ignored)."""
        hs = self.session.snapshot()
        sel = self.session.selected
        self._syncing = True
        try:
            labels = [f"{k + 1}: {h.describe()}" for k, h in enumerate(hs)] or ["none"]
            self.handle_pick.options = labels
            self.handle_pick.value = labels[sel] if sel is not None and sel < len(hs) else labels[0]
            if sel is not None and sel < len(hs):
                h = hs[sel]
                self.axis_in.value = tuple(float(x) for x in h.axis)
                self.angle_in.value = float(h.angle_deg)
                self.translate_in.value = tuple(float(x) for x in h.translate)
        finally:
            self._syncing = False

    def _changed(self, gizmos: bool = False) -> None:
        if self.view.value != "deformation":  # a handle change: show what it does
            self._show_view("deformation")
        self._sync_panel()
        if gizmos:
            self._sync_gizmos()
        self.request_refresh()

    # ------------------------------------------------------------------------------------------ deform tab

    def _on_mesh_click(self, event) -> None:
        try:
            self.click(event.ray_origin, event.ray_direction, event.client)
        except Exception as exc:  # noqa: BLE001
            self._error("click", exc, event.client)

    def click(self, origin, direction, client=None) -> int | None:
        """What a click on the mesh does, by the click mode; returns the picked element (or None)."""
        mode = self.click_mode.value
        if mode == "off" or self.view.value != "deformation":
            return None
        el = pick_element(self.vertices, self.tris, self.owner, origin, direction)
        self.last_pick = el
        if el is None:
            return None
        s = self.session
        k = s.handle_of(el)
        if mode == "select handle" or (k is not None and mode.startswith("new")):
            if k is None:
                self._say("no handle there", f"element {el} belongs to no handle", "yellow", client)
            else:
                s.select(k)
        elif mode.startswith("new"):
            k = s.add_handle([el], fixed=mode == "new fixed handle")
            self._say(f"handle {k + 1} added", f"element {el}", "blue", client)
        else:
            if s.selected is None:
                raise LieshapeError("no handle selected: add one first")
            if k == s.selected:
                s.remove_elements([el])
            else:
                s.add_elements([el])
        self._changed()
        return el

    def _selected_index(self) -> int:
        if self.session.selected is None:
            raise LieshapeError("no handle selected: click the mesh to add one")
        return self.session.selected

    def _on_handle_pick(self, event) -> None:
        if self._syncing or self.handle_pick.value == "none":
            return
        k = int(self.handle_pick.value.split(":", 1)[0]) - 1
        self.session.select(k)
        self._changed()

    def _on_weights(self, event) -> None:
        if self._syncing:
            return
        self.weights = self.engine.weights = self.weights_pick.value
        self.request_refresh()

    def _on_grow(self, event) -> None:
        k = self._selected_index()
        added = self.session.grow(int(self.rings.value), index=k)
        if not added:
            self._say("nothing to add", "the handle cannot grow further (mesh or other handles reached)", "yellow")
        self._changed(gizmos=True)

    def _on_toggle_fixed(self, event) -> None:
        k = self._selected_index()
        self.session.set_fixed(not self.session.handles[k].fixed, index=k)
        self._changed()

    def _on_remove(self, event) -> None:
        self.session.remove(self._selected_index())
        self._changed()

    def _on_apply_motion(self, event) -> None:
        self.session.set_motion(
            axis=self.axis_in.value,
            angle_deg=self.angle_in.value,
            translate=self.translate_in.value,
            index=self._selected_index(),
        )
        self._changed(gizmos=True)

    def _on_undo(self, event) -> None:
        if not self.session.undo():
            self._say("nothing to undo", "", "yellow", event.client)
        self._changed(gizmos=True)

    def _on_reset(self, event) -> None:
        self.session.reset_motions()
        self._changed(gizmos=True)

    def _on_clear(self, event) -> None:
        self.session.clear()
        self._changed()

    # ------------------------------------------------------------------------------------------ files

    def _on_save_mesh(self, event) -> None:
        from ..io.meshes import write_mesh

        path = self._path(self.save_mesh_path.value)
        self.wait_deform()
        write_mesh(path, self.vertices, self.F)
        self._say("saved mesh", str(path.resolve()), "green", event.client)

    def _on_save_handles(self, event) -> None:
        from ..io.arrays import atomic_write

        path = self._path(self.handles_path.value)
        text = json.dumps(self.session.to_json(), indent=1) + "\n"
        atomic_write(path, lambda tmp: Path(tmp).write_text(text))
        replay = f"lieshape deform MESH --handles {path.name} --weights {self.engine.weights} -o OUT"
        self._say("saved handles", f"{path.resolve()} (replay: {replay})", "green", event.client)

    def _on_load_handles(self, event) -> None:
        path = self._path(self.handles_path.value)
        data = read_json(path, "handles file")
        self.session.load_json(data, source=str(path))
        self._changed(gizmos=True)
        self._say("loaded handles", f"{path}: {len(self.session.handles)} handles", "green", event.client)

    def load_handles_file(self, path) -> None:
        """Replace the handle set by a ``--handles`` JSON file (LieshapeError when invalid)."""
        p = Path(path)
        data = read_json(p, "handles file")
        self.session.load_json(data, source=str(p))
        self._changed(gizmos=True)

    @staticmethod
    def _path(text: str) -> Path:
        text = (text or "").strip()
        if not text:
            raise LieshapeError("type a file name first")
        return Path(text).expanduser()

    def wait_deform(self, timeout: float = 120.0) -> None:
        if not self.worker.wait_idle(timeout):
            raise LieshapeError("the deformation is still being computed; try again")

    # ------------------------------------------------------------------------------------------ views

    def _show_view(self, view: str) -> None:
        with self._scene_lock:
            if self.view.value != view:
                self.view.value = view  # calls back here once more; harmless
            for part, _ in self._parts:
                part.visible = view == "deformation"
            for g in self._gizmos.values():
                g.visible = view == "deformation"
            if self._interp_node is not None:
                self._interp_node.visible = view == "interpolation"
            if self._transfer_node is not None:
                self._transfer_node.visible = view == "transfer"

    def _show_result(self, attr: str, name: str, X: np.ndarray):
        with self._scene_lock:
            node = getattr(self, attr)
            if node is not None:
                node.vertices = X.astype(np.float32)
                return
            node = self.server.scene.add_mesh_simple(
                name, X, self.tris, color=RESULT_COLOR, side="double", visible=False
            )
            setattr(self, attr, node)

    # ------------------------------------------------------------------------------------------ interpolation

    def _on_interp_prepare(self, event) -> None:
        self.wait_deform()
        a, b = self.interp_a.value.strip(), self.interp_b.value.strip()
        V0 = read_pair(a, self.F, "current mesh") if a else self.V
        V1 = read_pair(b, self.F, "current mesh") if b else self.vertices.copy()
        method = self.interp_method.value

        def job():
            self.interp_md.content = f"⏳ preparing {method}…"
            self._interp = Interpolator(V0, V1, self.F, method)
            self.interp_md.content = f"{method}: {a or 'rest mesh'} → {b or 'current pose'}"
            self._interp_frame()
            self._show_view("interpolation")

        self._interp = None
        self.side_worker.submit("prepare", job)

    def _request_interp(self) -> None:
        if self._interp is not None:
            self.side_worker.submit("frame", self._interp_frame)

    def _interp_frame(self) -> None:
        path = self._interp
        if path is None:
            return
        t = float(self.interp_t.value)
        self._show_result("_interp_node", "/interp/mesh", path(t))
        self.interp_frame_t = t

    def _on_play(self, event) -> None:
        if self._interp is None:
            raise LieshapeError("prepare an interpolation first")
        self._playing = not self._playing
        if self._playing:
            threading.Thread(target=self._play, name="lieshape-play", daemon=True).start()

    def _play(self) -> None:
        try:
            while self._playing and self._interp is not None:
                t = float(self.interp_t.value) + 0.02
                self.interp_t.value = round(-0.5 if t > 1.5 + 1e-9 else t, 2)
                self.side_worker.wait_idle(5.0)
                time.sleep(0.04)
        except Exception as exc:  # noqa: BLE001
            self._playing = False
            self._error("play", exc)

    # ------------------------------------------------------------------------------------------ transfer

    def _on_transfer(self, event) -> None:
        from ..io.meshes import read_mesh

        a, b = self.source_rest.value.strip(), self.source_pose.value.strip()
        if not a or not b:
            raise LieshapeError("give the source rest mesh and the source pose")
        S0, FS = read_mesh(Path(a).expanduser())
        S1 = read_pair(b, FS, "source rest mesh")

        def job():
            self.transfer_md.content = "⏳ transferring…"
            X = run_transfer(self.transfer, S0, S1, FS, self.V, self.F)
            self._transfer_result = X
            self._show_result("_transfer_node", "/transfer/mesh", X)
            self.transfer_md.content = f"transferred {Path(b).name} onto {self.name}"
            self._show_view("transfer")

        self.side_worker.submit("transfer", job)

    def _on_save_transfer(self, event) -> None:
        from ..io.meshes import write_mesh

        if self._transfer_result is None:
            raise LieshapeError("nothing transferred yet")
        path = self._path(self.transfer_out.value)
        write_mesh(path, self._transfer_result, self.F)
        self._say("saved", str(path.resolve()), "green", event.client)
