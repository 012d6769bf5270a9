"""What a tab of the browser app is and what it may use of the app.

A tab (:class:`Tab`) builds its widgets, answers their callbacks and owns its scene nodes. It talks to the app only
through :class:`App` (the mesh and its handle session, the scene, messages, the busy indicator, the workers and
the view), never to another tab: a change another tab must show goes through the app (``handles_changed``).
"""

from __future__ import annotations

import threading
from abc import ABC, abstractmethod
from collections.abc import Callable
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from ..errors import LieshapeError
from .session import DeformEngine, HandleSession
from .worker import LatestWorker

RESULT_COLOR = (120, 190, 140)


class App(Protocol):
    """What a tab may use of :class:`~.app.GuiApp`.

    The mesh: ``V``, ``F``, ``name``, ``diag`` (its bounding box diagonal); its surface triangles ``tris`` and
    their ``owner`` elements; ``vertices`` (the deformation shown); ``session`` (the handles) and ``engine`` (weights
    and vertices). The scene: ``server`` and ``scene_lock``. ``worker`` runs the deformation (latest request wins),
    ``side_worker`` the other tabs' jobs.
    """

    server: Any
    scene_lock: threading.RLock
    V: np.ndarray
    F: np.ndarray
    name: str
    diag: float
    up: str  # the up axis (io.up_axis): the scene's, and the default rotation axis of handles
    tris: np.ndarray
    owner: np.ndarray
    session: HandleSession
    engine: DeformEngine
    worker: LatestWorker
    side_worker: LatestWorker

    @property
    def vertices(self) -> np.ndarray: ...

    @property
    def current_view(self) -> str: ...

    def say(self, title: str, body: str, color: str = "blue", client=None) -> None:
        """A notification and the panel's message line."""

    def error(self, what: str, exc: BaseException, client=None) -> None:
        """``what failed`` with the error, as a message."""

    def guard(self, what: str) -> Callable:
        """Decorator for GUI callbacks: errors become messages in the page."""

    def set_busy(self, busy: bool, text: str = "") -> None:
        """Show (with a status text) or hide the progress bar."""

    def update_status(self) -> None:
        """The status line from the mesh, the handles and the weights."""

    def show_view(self, view: str) -> None:
        """Show one view's scene nodes, hide the others'."""

    def wait_deform(self, timeout: float = 120.0) -> None:
        """Wait for the deformation worker (LieshapeError when it does not finish)."""

    def open_mesh(self, V: np.ndarray, F: np.ndarray, name: str) -> None:
        """Show a new rest mesh (in the deformation worker)."""

    def handles_changed(self, gizmos: bool = False) -> None:
        """The session's handles changed: show the deformation of the new ones."""

    def set_weights(self, weights: str) -> None:
        """Use these handle weights from now on."""


class Tab(ABC):
    """One tab of the page. ``view``: the entry of the View dropdown whose scene this tab shows (None: none)."""

    title = ""
    view: str | None = None

    def __init__(self, app: App):
        self.app = app

    @abstractmethod
    def build(self, gui) -> None:
        """Add the widgets (inside the tab)."""

    def reset(self) -> None:  # noqa: B027 - a hook, nothing by default
        """A new mesh was loaded (under the scene lock): forget what belonged to the old one."""

    def set_visible(self, shown: bool) -> None:  # noqa: B027 - a hook, nothing by default
        """Show or hide this tab's scene nodes (under the scene lock)."""

    def close(self) -> None:  # noqa: B027 - a hook, nothing by default
        """The app stops."""

    def guarded(self, what: str, fn: Callable) -> Callable:
        return self.app.guard(what)(fn)

    def button(self, gui, label: str, fn: Callable, **kw):
        """A button whose errors become messages named after its label."""
        b = gui.add_button(label, **kw)
        b.on_click(self.guarded(label.lower(), fn))
        return b


class ResultMesh:
    """A result shown in its own view (an interpolation frame, a transferred mesh): one scene node, made hidden on
    the first result and updated in place after it."""

    def __init__(self, app: App, name: str):
        self.app = app
        self.name = name
        self.node = None

    def update(self, X: np.ndarray) -> None:
        with self.app.scene_lock:
            if self.node is not None:
                self.node.vertices = X.astype(np.float32)
                return
            self.node = self.app.server.scene.add_mesh_simple(
                self.name, X, self.app.tris, color=RESULT_COLOR, side="double", visible=False
            )

    def set_visible(self, shown: bool) -> None:
        if self.node is not None:
            self.node.visible = shown

    def remove(self) -> None:
        if self.node is not None:
            self.node.remove()
        self.node = None


class ResultTab(Tab):
    """A tab that shows one result mesh in its view."""

    node_name = ""

    def __init__(self, app: App):
        super().__init__(app)
        self.result_mesh = ResultMesh(app, self.node_name)

    def reset(self) -> None:
        self.result_mesh.remove()

    def set_visible(self, shown: bool) -> None:
        self.result_mesh.set_visible(shown)


def file_path(text: str, saves: str | None = None, suffixes: tuple[str, ...] | None = None) -> Path:
    """The path typed into a file field (LieshapeError when it is empty; with ``saves``, the noun of what is saved
    there, also when no such file can be written there: ``io.staging.check_file``)."""
    text = (text or "").strip()
    if not text:
        raise LieshapeError("type a file name first")
    p = Path(text).expanduser()
    if saves is not None:
        from ..io.staging import check_file

        check_file(p, "the file field", saves, suffixes)
    return p
