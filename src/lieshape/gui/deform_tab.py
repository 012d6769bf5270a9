"""The Deform tab: handles made by clicking the mesh, their motions typed or dragged, the deformed mesh shown.

Selections: a click takes a round brush patch (its radius in pixels, a geodesic distance on the mesh at the hit
point: :mod:`.geodesic`, :mod:`.screen`) or one element (radius 0); Shift+drag takes the elements seen in a box,
Ctrl+drag those in a lasso (drawn by the page script, :mod:`.page_script`); others come by plane, by mirroring a
handle across the mesh's symmetry plane (:mod:`.regions`) and by growing or shrinking a handle by a geodesic
distance. What a selection does is the click mode's: a new handle, added to or removed from the selected one, the
handle selected, its pivot placed. Ctrl+Z / Ctrl+Shift+Z undo and redo (viser commands), Enter in a field presses
its button (:data:`ENTER_BUTTONS`, the page script).

The scene of the deformation view: the mesh in parts of one colour each (:class:`.drawing.PartedMesh`; the
colours by the "Colours" choice: handles, the selected handle's weights or the area distortion, :mod:`.colours`)
and one gizmo per moving handle. Callbacks change the session and ask the deformation worker for a refresh; the
worker alone computes the vertices (:meth:`DeformTab.refresh`) and moves the parts, making them anew only when the
colour levels change (a new handle set or selection, another colour mode, the area distortion of a settled pose).
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from ..errors import LieshapeError
from ..io.up_axis import axis_vector
from . import colours
from .drawing import PartedMesh, surface_side
from .geodesic import connected_to
from .picking import ray_hits
from .regions import AXES, plane_side
from .screen import Camera, elements_in_region
from .session import WEIGHTS
from .tab import Tab

CLICK_MODES = (
    "new fixed handle",
    "new moving handle",
    "add to selected handle",
    "remove from selected handle",
    "select handle",
    "set pivot",
    "off",
)
BRUSH_PX = 15.0  #: default brush radius in pixels (0: one element per click)
#: Enter in the field labelled KEY presses the button VALUE of the same tab (the page script of :mod:`.guard`)
ENTER_BUTTONS = {
    "Axis": "Apply motion",
    "Angle (deg)": "Apply motion",
    "Translate": "Apply motion",
    "Pivot": "Set pivot",
    "Rings": "Grow by rings",
    "Distance": "Grow",
    "Plane point": "Select by plane",
    "Plane normal": "Select by plane",
}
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
        self.last_brush: tuple | None = None  # (element, hit point, radius) of the last brush click
        self.last_region: np.ndarray | None = None  # the elements of the last box or lasso
        self.mesh = PartedMesh(app.server, "/deform/mesh", self._on_mesh_click)
        self._gizmos: dict[int, Any] = {}  # viser transform controls
        self._parts_key = None
        self._gizmo_key = None
        self._syncing = False
        self._dragging = 0
        self.enter_buttons = ENTER_BUTTONS
        self.lasso_label = "Lasso"
        self._weights_for: tuple | None = None  # the handle set and weights whose weights were last shown
        self._side = "double"  # which sides of the triangles the browser draws (drawing.surface_side)

    def build(self, gui) -> None:
        self.click_mode = gui.add_dropdown("Click adds", CLICK_MODES, initial_value="new fixed handle")
        self.brush = gui.add_number("Brush (px)", BRUSH_PX, min=0.0, max=1000.0, step=1.0)
        self.handle_pick = gui.add_dropdown("Handle", ("none",), initial_value="none")
        self.handle_pick.on_update(self.guarded("select", self._on_handle_pick))
        self.weights_pick = gui.add_dropdown("Weights", WEIGHTS, initial_value=self._initial_weights)
        self.weights_pick.on_update(self.guarded("weights", self._on_weights))
        self.button(gui, "Fixed / moving", self._on_toggle_fixed)
        self.button(gui, "Remove handle", self._on_remove)
        with gui.add_folder("Select"):
            self.distance = gui.add_number("Distance", 0.05, min=0.0, step=1e-3)
            self.button(gui, "Grow", self._on_grow_by)
            self.button(gui, "Shrink", self._on_shrink_by)
            self.rings = gui.add_number("Rings", 1, min=1, max=50, step=1)
            self.button(gui, "Grow by rings", self._on_grow)
            self.plane_point = gui.add_vector3("Plane point", (0.0, 0.0, 0.0), step=0.01)
            self.plane_normal = gui.add_vector3("Plane normal", tuple(axis_vector(self.app.up)), step=0.1)
            self.button(gui, "Select by plane", self._on_plane)
            self.mirror_axis = gui.add_dropdown("Symmetry axis", AXES, initial_value="x")
            self.button(gui, "Mirror handle", self._on_mirror)
            self.through = gui.add_checkbox("Box takes hidden faces", False)
            self.lasso = gui.add_text(self.lasso_label, "")
            self.lasso.on_update(self.guarded("lasso", self._on_lasso))
            gui.add_markdown(
                "Shift+drag in the view: a box; Ctrl+drag: a lasso (its points, as fractions of the view, land in "
                "the Lasso field). Both take the faces seen there, used as the click mode says."
            )
        with gui.add_folder("Motion of the selected handle"):
            self.axis_in = gui.add_vector3("Axis", tuple(axis_vector(self.app.up)), step=0.1)
            self.angle_in = gui.add_number("Angle (deg)", 0.0, step=1.0)
            self.translate_in = gui.add_vector3("Translate", (0.0, 0.0, 0.0), step=0.01)
            self.button(gui, "Apply motion", self._on_apply_motion)
            self.pivot_in = gui.add_vector3("Pivot", (0.0, 0.0, 0.0), step=0.01)
            self.button(gui, "Set pivot", self._on_set_pivot)
        self.button(gui, "Undo", self._on_undo)
        self.button(gui, "Redo", self._on_redo)
        self.history = gui.add_dropdown("History", ("0: start",), initial_value="0: start")
        self.history.on_update(self.guarded("history", self._on_history))
        self.button(gui, "Reset pose", self._on_reset)
        self.button(gui, "Clear handles", self._on_clear)
        gui.add_markdown(
            "Click the mesh to add handles (handles keep one ring apart): a round patch of the brush radius, one "
            "face at 0. Drag a moving handle's gizmo, or type a motion: any angle, 540° twists one and a half "
            "turns. Keys: Ctrl+Z undo, Ctrl+Shift+Z redo, Enter in a field presses its button."
        )
        if hasattr(gui, "add_command"):  # viser's command palette (Ctrl+K) and hotkeys, outside text fields
            undo = gui.add_command("Undo", hotkey="Z", modifier="cmd/ctrl", description="undo the last change")
            undo.on_trigger(self.guarded("undo", self._on_undo))
            redo = gui.add_command("Redo", hotkey="Z", modifier="cmd/ctrl+shift", description="redo")
            redo.on_trigger(self.guarded("redo", self._on_redo))
        self.app.server.scene.on_rect_select(modifier="shift")(self.guarded("box selection", self._on_box))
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
        step = float(10.0 ** np.floor(np.log10(app.diag / 1000.0)))
        self.distance.step = step
        self.distance.value = float(np.round(0.05 * app.diag / step) * step)
        self.plane_point.value = tuple(float(x) for x in 0.5 * (app.V.min(axis=0) + app.V.max(axis=0)))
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
                    session.checkpoint(f"drag handle {k + 1}")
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
                self.pivot_in.value = tuple(float(x) for x in h.center)
            done, undone = session.history()
            steps = ["0: start"] + [f"{i + 1}: {w}" for i, w in enumerate(done)]
            steps += [f"{len(done) + i + 1}: {w} (undone)" for i, w in enumerate(undone)]
            self.history.options = steps
            self.history.value = steps[len(done)]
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

    def _hit(self, origin, direction) -> tuple[int, np.ndarray, np.ndarray] | None:
        """(element, point on the shown mesh, the same point on the rest mesh) where the ray first meets the shown
        mesh, or None. The rest point has the hit's barycentric coordinates in the rest triangle."""
        o = np.asarray(origin, dtype=float).reshape(3)
        d = np.asarray(direction, dtype=float).reshape(3)
        X, tris = self.vertices, self.app.tris
        assert X is not None  # set by reset() when a mesh opens
        t = ray_hits(X, tris, o, d)
        if t.size == 0 or not np.isfinite(t.min()):
            return None
        k = int(np.argmin(t))
        q = o + t[k] * d
        a, b, c = X[tris[k]]
        uv = np.linalg.lstsq(np.column_stack([b - a, c - a]), q - a, rcond=None)[0]
        rest = self.app.V[tris[k]].T @ np.array([1.0 - uv.sum(), uv[0], uv[1]])
        return int(self.app.owner[k]), q, rest

    def _camera(self, client) -> Camera | None:
        if client is None:
            return None
        try:
            return Camera.of(client.camera)
        except LieshapeError:
            return None

    def click(self, origin, direction, client=None) -> int | None:
        """What a click on the mesh does, by the click mode; returns the picked element (or None). With a brush
        radius and a client (whose camera turns pixels into lengths) it takes the round patch about the hit
        point; else the one element."""
        app = self.app
        mode = self.click_mode.value
        if mode == "off" or app.current_view != self.view:
            return None
        hit = self._hit(origin, direction)
        self.last_pick = None if hit is None else hit[0]
        if hit is None:
            return None
        el, point, rest = hit
        s = app.session
        if mode == "set pivot":  # where the click is on the shown mesh: the gizmo goes there
            k = s.selected_index()
            s.set_pivot(s.handles[k].rest_point(point), index=k)
            app.say("pivot placed", "at " + ", ".join(f"{x:.4g}" for x in point), "blue", client)
            self.changed(gizmos=True)
            return el
        cam = self._camera(client)
        radius_px = float(self.brush.value)
        if cam is None or radius_px <= 0 or (mode.startswith("new") and s.handle_of(el) is not None):
            self._one(el, mode, client)
        else:  # the patch on the rest mesh about the rest point of the hit
            radius = cam.world_radius(radius_px, point)
            self.last_brush = (el, rest, radius)
            self.apply_selection(s.geodesics.within_point(el, rest, radius), mode, client, "brush", seed=el)
        self.changed(gizmos=True)
        return el

    def _one(self, el: int, mode: str, client) -> None:
        """A click taking one element (brush radius 0, or a click on a handle in a "new" mode: it selects it);
        clicking the selected handle's element toggles it."""
        app, s = self.app, self.app.session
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
            if k == s.selected or mode.startswith("remove"):
                s.remove_elements([el])
            else:
                s.add_elements([el])

    def apply_selection(self, elements, mode: str, client=None, what: str = "selection", seed=None) -> None:
        """What a selection (brush, box, plane) does, by the click mode. Elements touching another handle than the
        one they go to are left out (only those linked to ``seed`` kept, when given); none left is an error."""
        app, s = self.app, self.app.session
        el = np.unique(np.asarray(elements, dtype=np.int64))
        if el.size == 0:
            app.say(f"{what}: nothing selected", "no element there", "yellow", client)
            return
        if mode == "select handle":
            owners = [k for k in (s.handle_of(int(e)) for e in el) if k is not None]
            if not owners:
                app.say("no handle there", f"the {what} touches no handle", "yellow", client)
                return
            s.select(int(np.bincount(owners).argmax()))
            return
        if mode == "set pivot":
            s.set_pivot(s.V[np.unique(s.F[el])].mean(axis=0), index=s.selected_index())
            return
        if mode.startswith("remove"):
            k = s.selected_index()
            gone = s.remove_elements(np.intersect1d(el, s.handles[k].elements), index=k) if el.size else 0
            app.say(f"{what}: {gone} removed", f"from handle {k + 1}", "blue", client)
            return
        target = None if mode.startswith("new") else s.selected_index()
        free = s.free(el, target) if el.size else el
        if seed is not None and seed in free:
            free = connected_to(s.adjacency, free, [seed])
        if free.size == 0:
            raise LieshapeError(
                "handles must not share vertices: this touches another handle (pick at least one ring away, or "
                "add it to that handle)"
            )
        left = len(el) - len(free)
        note = f" ({left} touching another handle left out)" if left else ""
        if target is None:
            k = s.add_handle(free, fixed=mode == "new fixed handle")
            app.say(f"handle {k + 1} added", f"{what}: {len(free)} elements{note}", "blue", client)
        else:
            added = s.add_elements(free, index=target)
            app.say(f"{what}: {added} added", f"to handle {target + 1}{note}", "blue", client)

    def _on_box(self, event) -> None:
        """Shift+drag: the elements seen in the box (or all in it, hidden ones too), by the click mode."""
        self._region(event.client, "box", box=(event.screen_min, event.screen_max))

    def _on_lasso(self, event) -> None:
        """The Lasso field (Ctrl+drag types it): JSON [[x, y], ...] as fractions of the view."""
        text = (self.lasso.value or "").strip()
        if getattr(event, "client", None) is None or not text:  # set by the server, or empty
            return
        try:
            points = np.asarray(json.loads(text), dtype=float).reshape(-1, 2)
        except (ValueError, TypeError):
            raise LieshapeError("the lasso: expected [[x, y], ...] with x, y fractions of the view") from None
        self._region(event.client, "lasso", lasso=points)

    def _region(self, client, what: str, box=None, lasso=None) -> None:
        """The elements seen in a box or lasso given as fractions of the view, by the click mode."""
        app = self.app
        mode = self.click_mode.value
        if mode == "off" or app.current_view != self.view:
            return
        cam = self._camera(client)
        if cam is None:
            raise LieshapeError(f"the {what} needs the page's camera")
        size = np.array([cam.width, cam.height], dtype=float)
        if box is not None:
            box = (np.asarray(box[0]) * size, np.asarray(box[1]) * size)
        else:
            lasso = np.asarray(lasso) * size
        el = elements_in_region(
            cam, self.vertices, app.tris, app.owner, box=box, lasso=lasso, through=bool(self.through.value)
        )
        self.last_region = el
        self.apply_selection(el, mode, client, what)
        self.changed(gizmos=True)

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

    def _on_grow_by(self, event) -> None:
        session = self.app.session
        if not session.grow_by(float(self.distance.value), index=session.selected_index()):
            self.app.say("nothing to add", "the handle cannot grow further (mesh or other handles reached)", "yellow")
        self.changed(gizmos=True)

    def _on_shrink_by(self, event) -> None:
        session = self.app.session
        if not session.shrink_by(float(self.distance.value), index=session.selected_index()):
            self.app.say("nothing to drop", "the handle has no border to shrink from", "yellow")
        self.changed(gizmos=True)

    def _on_plane(self, event) -> None:
        app = self.app
        el = plane_side(app.V, app.F, self.plane_point.value, self.plane_normal.value)
        self.apply_selection(el, self.click_mode.value, event.client, "plane")
        self.changed()

    def _on_mirror(self, event) -> None:
        session = self.app.session
        axis = self.mirror_axis.value
        if not session.symmetry_plane_ready(axis):
            self.app.set_busy(True, f"⏳ finding the mesh's symmetry plane along {axis}…")
            try:
                session.symmetry_plane(axis)
            finally:
                self.app.set_busy(False)
                self.app.update_status()
        k = session.mirror(self.mirror_axis.value, index=session.selected_index())
        self.app.say("mirrored", f"into handle {k + 1}", "blue", event.client)
        self.changed(gizmos=True)

    def _on_set_pivot(self, event) -> None:
        session = self.app.session
        session.set_pivot(self.pivot_in.value, index=session.selected_index())
        self.changed(gizmos=True)

    def _on_redo(self, event) -> None:
        if not self.app.session.redo():
            self.app.say("nothing to redo", "", "yellow", getattr(event, "client", None))
        self.changed(gizmos=True)

    def _on_history(self, event) -> None:
        if getattr(event, "client", None) is None:  # the panel's own update (viser calls back at once, no client)
            return
        step = int(str(self.history.value).split(":", 1)[0])
        self.app.session.go_to(step)
        self.changed(gizmos=True)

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
            self.app.say("nothing to undo", "", "yellow", getattr(event, "client", None))
        self.changed(gizmos=True)

    def _on_reset(self, event) -> None:
        self.app.session.reset_motions()
        self.changed(gizmos=True)

    def _on_clear(self, event) -> None:
        self.app.session.clear()
        self.changed()
