"""The browser app (viser): a thin page composed of one controller per tab (:mod:`.deform_tab`,
:mod:`.interpolate_tab`, :mod:`.transfer_tab`, :mod:`.files_tab`) over :mod:`.session`, :mod:`.picking` and
:mod:`.extras`.

The app holds what the tabs share and offers it through the interface of :class:`.tab.App`: the mesh and its
handle session, the scene and its lock, the status and message lines, the busy indicator, the workers and the
view. Tabs do not reach into each other; a handle change made elsewhere reaches the Deform tab through
:meth:`GuiApp.handles_changed`.

Threads: viser runs callbacks in its thread pool (gizmo callbacks on its event loop); they change the
:class:`~.session.HandleSession` (which locks) and ask the deform worker for a refresh. The worker alone computes
weights and vertices and updates the scene, the latest request winning, so a drag never queues up stale poses. The
interpolation / transfer tabs have a worker of their own. Every callback catches its errors and shows them in the
page (a notification and the panel's message line): the server does not die on bad input.

``app.vertices`` is what the page shows of the deformation: ``DeformEngine.vertices(app.session.snapshot())``.
"""

from __future__ import annotations

import functools
import sys
import threading
import time
import traceback

import numpy as np

from ..errors import LieshapeError
from ..io.up_axis import UP_AXES, axis_vector, guess_up, parse_up
from ..registry import DEFAULT_HANDLE_WEIGHTS, HANDLE_WEIGHTS
from .deform_tab import DeformTab
from .extras import find_transfer
from .files_tab import FilesTab
from .guard import guarded_server, needs_token, new_token
from .interpolate_tab import InterpolateTab
from .page_script import page_script
from .picking import surface_of
from .session import DeformEngine, HandleSession
from .transfer_tab import TransferTab
from .worker import LatestWorker

VIEWS = ("deformation", "interpolation", "transfer")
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
    :mod:`.extras`), None for none, default: look in ``lieshape.transfer``.

    The tabs: ``deform_tab``, ``interpolate_tab``, ``transfer_tab``, ``files_tab`` (their widgets are theirs)."""

    def __init__(
        self,
        V,
        F,
        *,
        name: str = "mesh",
        host: str = "127.0.0.1",
        port: int = 8080,
        weights: str = DEFAULT_HANDLE_WEIGHTS,
        transfer=_AUTO,
        up: str | None = None,
        verbose: bool = False,
        token: str | None = None,
    ):
        HANDLE_WEIGHTS.check(weights)
        if token is None and needs_token(host):
            token = new_token()  # reachable from other machines: never without a token (guard.needs_token)
        self.token = token
        # the websocket refuses foreign origins (and requests without the token): guard.guarded_server
        self.server, self.origin_guard = guarded_server(host, port, token, verbose)
        self.up = guess_up(V, F).up if up is None else parse_up(up)
        self.server.scene.set_up_direction(self.up)
        self._light_scene()
        self.weights = weights
        self.scene_lock = threading.RLock()
        self._handlers = 0  # GUI callbacks running now (wait_idle waits for them: they submit the jobs)
        self._handlers_cond = threading.Condition()
        self.status_text = ""
        self.message = ""
        if transfer is _AUTO:
            self.transfer, self.transfer_why = find_transfer()
        elif transfer is None:
            self.transfer, self.transfer_why = None, "no deformation transfer was given"
        else:
            self.transfer, self.transfer_why = find_transfer(transfer)
        self.worker = LatestWorker("lieshape-deform", on_error=self._job_error)
        self.side_worker = LatestWorker("lieshape-tabs", on_error=self._job_error)
        self.deform_tab = DeformTab(self, weights)
        self.interpolate_tab = InterpolateTab(self)
        self.transfer_tab = TransferTab(self, self.transfer, self.transfer_why)
        self.files_tab = FilesTab(self)
        self.tabs = (self.deform_tab, self.interpolate_tab, self.transfer_tab, self.files_tab)
        self._build_gui()
        keys = {k: v for tab in self.tabs for k, v in getattr(tab, "enter_buttons", {}).items()}
        # Enter in a field presses its button; Ctrl+drag draws a lasso (page_script)
        self.origin_guard.page_script = page_script(keys, lasso_field=self.deform_tab.lasso_label)
        self._load(np.asarray(V, dtype=float), np.asarray(F, dtype=np.int64), name)

    # ------------------------------------------------------------------------------------------ lifecycle

    @property
    def port(self) -> int:
        return self.server.get_port()

    @property
    def url(self) -> str:
        host = self.server.get_host()
        shown = "127.0.0.1" if host in ("0.0.0.0", "") else ("[::1]" if host == "::" else host)
        if ":" in shown and not shown.startswith("["):
            shown = f"[{shown}]"
        return f"http://{shown}:{self.port}/" + (f"{self.token}/" if self.token else "")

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

    def wait_deform(self, timeout: float = 120.0) -> None:
        if not self.worker.wait_idle(timeout):
            raise LieshapeError("the deformation is still being computed; try again")

    def serve_forever(self) -> None:
        try:
            while True:
                time.sleep(3600)
        finally:
            self.stop()

    def stop(self) -> None:
        for tab in self.tabs:
            tab.close()
        self.worker.stop()
        self.side_worker.stop()
        self.server.stop()

    # ------------------------------------------------------------------------------------------ for scripts

    @property
    def vertices(self) -> np.ndarray:
        """The deformed mesh the page shows."""
        return self.deform_tab.vertices

    def click(self, origin, direction, client=None) -> int | None:
        """What a click on the mesh does, by the click mode; returns the picked element (or None)."""
        return self.deform_tab.click(origin, direction, client)

    def load_handles_file(self, path) -> None:
        """Replace the handle set by a ``--handles`` JSON file (LieshapeError when invalid)."""
        self.files_tab.load_handles(path)

    # ------------------------------------------------------------------------------------------ messages

    def say(self, title: str, body: str, color: str = "blue", client=None) -> None:
        """A notification (to ``client``, or to every client) and the panel's message line."""
        self.message = f"{title}: {body}" if body else title
        icon = {"red": "⚠️ ", "green": "✔ "}.get(color, "")
        try:  # timestamped, and cleared by the next action in the page (clear_message): never stale
            self.message_md.content = f"{time.strftime('%H:%M:%S')} {icon}**{title}**" + (f" — {body}" if body else "")
            clients = [client] if client is not None else list(self.server.get_clients().values())
            for c in clients:
                c.add_notification(title, body or " ", color=color, auto_close_seconds=8.0)
        except Exception:  # noqa: BLE001 - a client that went away must not break the caller
            traceback.print_exc()

    def clear_message(self) -> None:
        """Empty the message line (an action in the page makes the last message stale)."""
        if self.message:
            self.message = ""
            self.message_md.content = " "

    def error(self, what: str, exc: BaseException, client=None) -> None:
        if not isinstance(exc, LieshapeError):
            traceback.print_exception(exc, file=sys.stderr)
            text = f"{type(exc).__name__}: {exc}"
        else:
            text = str(exc)
        self.say(f"{what} failed", text, "red", client)

    def _job_error(self, exc: BaseException) -> None:
        self.set_busy(False)
        self.error("background job", exc)

    def guard(self, what: str):
        """Decorator for GUI callbacks: errors become messages in the page."""

        def deco(fn):
            @functools.wraps(fn)
            def wrapper(event=None):
                with self._handlers_cond:
                    self._handlers += 1
                try:
                    if getattr(event, "client", None) is not None:  # a user's action, not the server's own
                        self.clear_message()
                    return fn(event)
                except Exception as exc:  # noqa: BLE001
                    self.error(what, exc, getattr(event, "client", None))
                finally:
                    with self._handlers_cond:
                        self._handlers -= 1
                        self._handlers_cond.notify_all()

            return wrapper

        return deco

    def set_busy(self, busy: bool, text: str = "") -> None:
        self.progress.visible = busy
        if busy:
            self.status_md.content = text

    def update_status(self) -> None:
        hs = self.session.snapshot()
        nf = sum(h.fixed for h in hs)
        kind = "tets" if self.F.shape[1] == 4 else "faces"
        self.status_text = (
            f"**{self.name}**: {len(self.V)} vertices, {len(self.F)} {kind} · handles: {len(hs)} "
            f"({nf} fixed, {len(hs) - nf} moving) · {self.engine.weights} weights · ready"
        )
        self.status_md.content = self.status_text

    # ------------------------------------------------------------------------------------------ page

    def _build_gui(self) -> None:
        gui = self.server.gui
        gui.configure_theme(control_width="large")
        self.status_md = gui.add_markdown("starting…")
        self.progress = gui.add_progress_bar(100.0, animated=True, visible=False)
        self.message_md = gui.add_markdown(" ")
        self.view = gui.add_dropdown("View", VIEWS, initial_value="deformation")
        self.view.on_update(self.guard("view")(lambda e: self.show_view(self.view.value)))
        self.up_pick = gui.add_dropdown("Up axis", UP_AXES, initial_value=self.up)
        self.up_pick.on_update(self.guard("up axis")(lambda e: self.set_up(self.up_pick.value)))
        group = gui.add_tab_group()
        for tab in self.tabs:
            with group.add_tab(tab.title):
                tab.build(gui)

    def _light_scene(self) -> None:
        """Lights that cost the browser little: no environment map (viser's default one keeps the page nearly
        transparent until its image is decoded, half a minute in software WebGL) and no shadows (each would draw
        the mesh again per frame), a hemisphere light for the fill the map gave."""
        scene = self.server.scene
        scene.configure_environment_map(None)
        scene.configure_default_lights(True, cast_shadow=False)
        scene.add_light_hemisphere("/lights/fill", sky_color=(255, 255, 255), ground_color=(120, 120, 130),
                                   intensity=1.4)  # fmt: skip

    @property
    def current_view(self) -> str:
        return self.view.value

    def show_view(self, view: str) -> None:
        with self.scene_lock:
            if self.view.value != view:
                self.view.value = view  # calls back here once more; harmless
            for tab in self.tabs:
                if tab.view is not None:
                    tab.set_visible(tab.view == view)

    # ------------------------------------------------------------------------------------------ mesh

    def _load(self, V: np.ndarray, F: np.ndarray, name: str) -> None:
        """Show a new rest mesh: new session, no handles (runs in the caller's thread)."""
        with self.scene_lock:
            self.V, self.F, self.name = V, F, name
            self.session = HandleSession(V, F, axis=axis_vector(self.up))
            self.engine = DeformEngine(V, F, self.weights)
            self.tris, self.owner = surface_of(F)
            lo, hi = V.min(axis=0), V.max(axis=0)
            self.diag = float(np.linalg.norm(hi - lo)) or 1.0
            self.set_busy(True, f"⏳ sending the mesh ({len(self.tris)} triangles)…")
            for tab in self.tabs:
                tab.reset()
            self._look()
        self.show_view("deformation")
        self.server.flush()  # the geometry goes out before the status line says "ready"
        self.set_busy(False)
        self.update_status()

    def _look(self) -> None:
        """Point the initial and every client's camera at the mesh, from the side with the up axis upward."""
        lo, hi = self.V.min(axis=0), self.V.max(axis=0)
        center = 0.5 * (lo + hi)
        eye = center + 1.3 * self.diag * _view_direction(self.up)
        self.server.initial_camera.up = tuple(axis_vector(self.up))
        self.server.initial_camera.look_at = tuple(center)
        self.server.initial_camera.position = tuple(eye)
        for c in self.server.get_clients().values():
            c.camera.look_at = tuple(center)
            c.camera.position = tuple(eye)

    def set_up(self, up: str) -> None:
        """Change the up axis at any time (the "Up axis" switch): the scene's up direction, the camera, and the
        rotation axis of new handles and of the motion panel when no handle is selected."""
        up = parse_up(up)
        with self.scene_lock:
            self.up = up
            self.server.scene.set_up_direction(up)
            self.session.default_axis = axis_vector(up)
            if self.session.selected is None:
                self.deform_tab.axis_in.value = tuple(axis_vector(up))
            if self.up_pick.value != up:
                self.up_pick.value = up  # calls back here once more; harmless
            self._look()

    def open_mesh(self, V: np.ndarray, F: np.ndarray, name: str) -> None:
        """Show a new rest mesh, in the deformation worker (after the refreshes asked for before)."""
        self.worker.submit("load", lambda: self._load(V, F, name))

    def handles_changed(self, gizmos: bool = False) -> None:
        """The session's handles were changed outside the Deform tab: it shows their deformation."""
        self.deform_tab.changed(gizmos=gizmos)

    def set_weights(self, weights: str) -> None:
        self.weights = self.engine.weights = weights
