"""The Deform tab: handles made by clicking the mesh, their motions typed or dragged, the deformed mesh shown.

The scene of the deformation view: the mesh in parts of one colour each (:class:`.drawing.PartedMesh`; the
colours by the "Colours" choice: handles, the selected handle's weights or the area distortion, :mod:`.colours`)
and one gizmo per moving handle. Callbacks change the session and ask the deformation worker for a refresh; the
worker alone computes the vertices (:meth:`DeformTab.refresh`) and moves the parts, making them anew only when the
colour levels change (a new handle set or selection, another colour mode, the area distortion of a settled pose).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import LieshapeError
from ..io.up_axis import axis_vector
from . import colours
from .drawing import PartedMesh, surface_side
from .picking import pick_element
from .session import WEIGHTS
from .tab import Tab

CLICK_MODES = ("new fixed handle", "new moving handle", "add to selected handle", "select handle", "off")
COLOUR_MODES = ("handles", "weights of the selected handle", "area distortion")


class DeformTab(Tab):
    """Handles and motions; ``vertices`` is what the page shows of the deformation."""

    title = "Deform"
    view = "deformation"

    def __init__(self, app, weights: str):
        super().__init__(app)
        self._initial_weights = weights
        self.vertices: np.ndarray | None = None
        self.gizmo_scale = 1e-3
        self.last_pick: int | None = None
        self.mesh = PartedMesh(app.server, "/deform/mesh", self._on_mesh_click)
        self._gizmos: dict[int, Any] = {}  # viser transform controls
        self._parts_key = None
        self._gizmo_key = None
        self._syncing = False
        self._dragging = 0
        self._weights_for: tuple | None = None  # the handle set and weights whose weights were last shown
        self._side = "double"  # which sides of the triangles the browser draws (drawing.surface_side)

    def build(self, gui) -> None:
        self.click_mode = gui.add_dropdown("Click adds", CLICK_MODES, initial_value="new fixed handle")
        self.handle_pick = gui.add_dropdown("Handle", ("none",), initial_value="none")
        self.handle_pick.on_update(self.guarded("select", self._on_handle_pick))
        self.weights_pick = gui.add_dropdown("Weights", WEIGHTS, initial_value=self._initial_weights)
        self.weights_pick.on_update(self.guarded("weights", self._on_weights))
        self.rings = gui.add_number("Rings", 1, min=1, max=50, step=1)
        self.button(gui, "Grow by rings", self._on_grow)
        self.button(gui, "Fixed / moving", self._on_toggle_fixed)
        self.button(gui, "Remove handle", self._on_remove)
        with gui.add_folder("Motion of the selected handle"):
            self.axis_in = gui.add_vector3("Axis", tuple(axis_vector(self.app.up)), step=0.1)
            self.angle_in = gui.add_number("Angle (deg)", 0.0, step=1.0)
            self.translate_in = gui.add_vector3("Translate", (0.0, 0.0, 0.0), step=0.01)
            self.button(gui, "Apply motion", self._on_apply_motion)
        self.button(gui, "Undo", self._on_undo)
        self.button(gui, "Reset pose", self._on_reset)
        self.button(gui, "Clear handles", self._on_clear)
        gui.add_markdown(
            "Click the mesh to add handles (handles keep one ring apart). Drag a moving handle's gizmo, or type a "
            "motion: any angle, 540° twists one and a half turns."
        )
        self._build_colours(gui)

    def _build_colours(self, gui) -> None:
        self.colour_pick = gui.add_dropdown("Colours", COLOUR_MODES, initial_value=COLOUR_MODES[0])
        self.colour_pick.on_update(self.guarded("colours", lambda e: self.request_refresh()))
        self.legend = gui.add_html("")

    @property
    def _parts(self) -> list:
        return self.mesh.parts

    # ------------------------------------------------------------------------------------------ scene

    def reset(self) -> None:
        app = self.app
        self.vertices = app.V.copy()
        self._parts_key = self._gizmo_key = None
        self.mesh.remove()  # another mesh: its levels say nothing about these triangles
        self._side = surface_side(app.V, app.tris)
        self.gizmo_scale = max(0.15 * app.diag, 1e-3)
        self._rebuild_scene(app.session.snapshot(), app.session.structure_key())
        self._sync_panel()

    def set_visible(self, shown: bool) -> None:
        self.mesh.set_visible(shown)
        for g in self._gizmos.values():
            g.visible = shown

    def _levels(self, handles, selected: int | None, X: np.ndarray, settled: bool):
        """The colour level of each drawn triangle and the levels' colours, by the colour mode, with the legend's
        text; None: keep the levels shown (the area distortion while a drag is in flight)."""
        app = self.app
        mode = self.colour_pick.value if hasattr(self, "colour_pick") else COLOUR_MODES[0]
        if mode == "area distortion":
            if not settled and self.mesh.level is not None:
                return None
            levels = colours.distortion_levels(app.V, X, app.tris)
            return levels, self._legend_ramp(
                levels[1], f"deformed / rest area: 1/{colours.AREA_SPAN:g}", "1", f"{colours.AREA_SPAN:g}"
            )
        handle_levels = colours.handle_levels(app.owner, len(app.F), [h.elements for h in handles], selected)
        legend = self._legend_handles(handles, selected)
        if mode.startswith("weights") and selected is not None and selected < len(handles):
            key = app.engine.key(handles, app.engine.weights)
            if key != self._weights_for:
                app.set_busy(True, f"⏳ computing {app.engine.weights} weights for {len(handles)} handles…")
            W = app.engine.deformer(handles).W
            self._weights_for = key
            levels = colours.weight_levels(W[:, selected], app.owner)
            return levels, self._legend_ramp(levels[1], f"weight of handle {selected + 1}: 0", "½", "1")
        if mode.startswith("weights"):
            legend = "<small>No handle selected: its weights show once one is.</small><br>" + legend
        return handle_levels, legend

    @staticmethod
    def _legend_handles(handles, selected) -> str:
        free = f"{colours.swatch(colours.FREE_COLOR)} free"
        rows = [
            f"{colours.swatch(colours.handle_rgb(k, k == selected))} {k + 1}: {'fixed' if h.fixed else 'moving'}"
            + (" (selected, lighter)" if k == selected else "")
            for k, h in enumerate(handles)
        ]
        return "<small>" + " · ".join([free, *rows]) + "</small>"

    @staticmethod
    def _legend_ramp(level_colors, low: str, mid: str, high: str) -> str:
        bar = "".join(colours.swatch(c) for c in level_colors)
        return f"<small>{low} {bar} {high} (middle: {mid})</small>"

    def _show_mesh(self, handles, selected, X: np.ndarray, settled: bool = True) -> None:
        """Move the parts to X, or make them anew when the colour levels changed (under the scene lock)."""
        app = self.app
        try:
            found = self._levels(handles, selected, X, settled)
        finally:
            app.set_busy(False)
        if found is None or self.mesh.same_levels(*found[0]):
            if found is not None and found[1] != self.legend.content:
                self.legend.content = found[1]
            self.mesh.move(X)
            return
        (level, cols), legend = found
        n = len(app.tris)
        app.set_busy(True, f"⏳ sending the mesh ({n} triangles)…")
        try:
            self.mesh.show(X, app.tris, level, cols, visible=app.current_view == self.view, side=self._side)
            self.legend.content = legend
            app.server.flush()
        finally:
            app.set_busy(False)

    def _rebuild_scene(self, handles, key) -> None:
        """The mesh's parts and one gizmo per moving handle."""
        app = self.app
        shown = app.current_view == self.view
        with app.server.atomic():
            X = self.vertices
            assert X is not None  # set by reset() when a mesh opens, before any scene is built
            self._show_mesh(handles, key[1], X, settled=not self._dragging)
            gkey = key[0]
            if gkey != self._gizmo_key:
                for g in self._gizmos.values():
                    g.remove()
                self._gizmos = {}
                for k, h in enumerate(handles):
                    if not h.fixed:
                        self._gizmos[k] = self._add_gizmo(k, h, shown)
                self._gizmo_key = gkey
        self._parts_key = key

    def _add_gizmo(self, k: int, spec, shown: bool):
        app = self.app
        wxyz, pos = spec.gizmo_pose()
        g = app.server.scene.add_transform_controls(
            f"/deform/gizmo_{k + 1}",
            scale=self.gizmo_scale,
            depth_test=False,
            wxyz=tuple(wxyz),
            position=tuple(pos),
            visible=shown,
        )

        async def on_update(event, k=k):
            try:
                session = app.session
                if event.phase == "start":
                    self._dragging += 1
                    session.checkpoint()
                    session.select(k)
                elif event.phase == "end":
                    self._dragging = max(self._dragging - 1, 0)
                session.set_pose(event.target.wxyz, event.target.position, index=k, undoable=False)
                if event.phase == "end":
                    self._sync_panel()
                self.request_refresh()
            except Exception as exc:  # noqa: BLE001
                app.error("gizmo", exc, event.client)

        g.on_update(on_update)
        return g

    def _sync_gizmos(self) -> None:
        """Put the gizmos where the handles' motions say (after a change not made by dragging)."""
        with self.app.scene_lock:
            handles = self.app.session.snapshot()
            for k, g in list(self._gizmos.items()):
                if k < len(handles) and not handles[k].fixed:
                    wxyz, pos = handles[k].gizmo_pose()
                    g.wxyz, g.position = tuple(wxyz), tuple(pos)

    def request_refresh(self) -> None:
        self.app.worker.submit("refresh", self.refresh)

    def refresh(self) -> None:
        """Worker: vertices for the current handles (weights first when the handle set is new), then the scene."""
        app = self.app
        session, engine = app.session, app.engine
        with session.lock:
            handles, key = session.snapshot(), session.structure_key()
        if engine.needs_setup(handles):
            n = len(handles)
            app.set_busy(True, f"⏳ computing {engine.weights} weights for {n} handle{'s' * (n != 1)}…")
        try:
            X = engine.vertices(handles)
        except LieshapeError as exc:
            app.say("invalid handle set", str(exc), "red")
            X = app.V.copy()
        finally:
            app.set_busy(False)
        if session is not app.session:  # a new mesh was opened meanwhile
            return
        with app.scene_lock:
            self.vertices = X
            if key != self._parts_key:
                self._rebuild_scene(handles, key)
                self._sync_panel()
            else:
                self._show_mesh(handles, key[1], X, settled=not self._dragging)
        app.update_status()

    def _sync_panel(self) -> None:
        """Handle dropdown and motion fields from the session (server-side sets: callbacks ignored)."""
        session = self.app.session
        hs = session.snapshot()
        sel = session.selected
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

    def changed(self, gizmos: bool = False) -> None:
        """After a handle change: the deformation view, the panel (and the gizmos) from the session, a refresh."""
        if self.app.current_view != self.view:  # a handle change: show what it does
            self.app.show_view(self.view)
        self._sync_panel()
        if gizmos:
            self._sync_gizmos()
        self.request_refresh()

    # ------------------------------------------------------------------------------------------ callbacks

    def _on_mesh_click(self, event) -> None:
        try:
            self.click(event.ray_origin, event.ray_direction, event.client)
        except Exception as exc:  # noqa: BLE001
            self.app.error("click", exc, event.client)

    def click(self, origin, direction, client=None) -> int | None:
        """What a click on the mesh does, by the click mode; returns the picked element (or None)."""
        app = self.app
        mode = self.click_mode.value
        if mode == "off" or app.current_view != self.view:
            return None
        el = pick_element(self.vertices, app.tris, app.owner, origin, direction)
        self.last_pick = el
        if el is None:
            return None
        s = app.session
        k = s.handle_of(el)
        if mode == "select handle" or (k is not None and mode.startswith("new")):
            if k is None:
                app.say("no handle there", f"element {el} belongs to no handle", "yellow", client)
            else:
                s.select(k)
        elif mode.startswith("new"):
            k = s.add_handle([el], fixed=mode == "new fixed handle")
            app.say(f"handle {k + 1} added", f"element {el}", "blue", client)
        else:
            if s.selected is None:
                raise LieshapeError("no handle selected: add one first")
            if k == s.selected:
                s.remove_elements([el])
            else:
                s.add_elements([el])
        self.changed()
        return el

    def _on_handle_pick(self, event) -> None:
        if self._syncing or self.handle_pick.value == "none":
            return
        k = int(self.handle_pick.value.split(":", 1)[0]) - 1
        self.app.session.select(k)
        self.changed()

    def _on_weights(self, event) -> None:
        if self._syncing:
            return
        self.app.set_weights(self.weights_pick.value)
        self.request_refresh()

    def _on_grow(self, event) -> None:
        session = self.app.session
        k = session.selected_index()
        added = session.grow(int(self.rings.value), index=k)
        if not added:
            self.app.say("nothing to add", "the handle cannot grow further (mesh or other handles reached)", "yellow")
        self.changed(gizmos=True)

    def _on_toggle_fixed(self, event) -> None:
        session = self.app.session
        k = session.selected_index()
        session.set_fixed(not session.handles[k].fixed, index=k)
        self.changed()

    def _on_remove(self, event) -> None:
        session = self.app.session
        session.remove(session.selected_index())
        self.changed()

    def _on_apply_motion(self, event) -> None:
        session = self.app.session
        session.set_motion(
            axis=self.axis_in.value,
            angle_deg=self.angle_in.value,
            translate=self.translate_in.value,
            index=session.selected_index(),
        )
        self.changed(gizmos=True)

    def _on_undo(self, event) -> None:
        if not self.app.session.undo():
            self.app.say("nothing to undo", "", "yellow", event.client)
        self.changed(gizmos=True)

    def _on_reset(self, event) -> None:
        self.app.session.reset_motions()
        self.changed(gizmos=True)

    def _on_clear(self, event) -> None:
        self.app.session.clear()
        self.changed()
