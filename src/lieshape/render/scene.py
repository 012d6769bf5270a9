"""Pictures of meshes with pyvista, off-screen: panels side by side under one camera, per-element colours with a
colour bar, handles in distinct colours, titles; a PNG, or a GIF / MP4 of a sequence or a turntable.

Example::

    from lieshape.render import render_meshes, preview
    render_meshes([(V0, F), (V1, F)], "pair.png", titles=["rest", "posed"])
    render_meshes([(V, F) for V in frames], "morph.gif")                # one frame per mesh, camera fixed
    render_meshes([(V, T)], "spin.mp4", turntable=36)                    # 36 views around the vertical axis
    preview("posed.png", V1, F, scalars=ratio, scalar_title="area ratio", log_scale=True, cmap="coolwarm")
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import LieshapeError
from ..io.progress import progress, stage
from ..io.up_axis import parse_up, rotate
from ..registry import HANDLE_COLORS, MESH_COLOR
from . import offscreen
from .surface import check_mesh, surface
from .writers import output_format, write_frames

LAYOUTS = ("row", "grid")
BASE_COLOR = MESH_COLOR
PANEL = (640, 520)  # default pixels per panel
VIEW_ANGLE = 30.0  # vertical field of view, degrees
BAR_WEIGHT = 0.25  # width of the colour-bar column, in panels
EDGES_UP_TO = 3000  # draw element edges on meshes with at most this many triangles (edges=None)


@dataclass
class _Panel:
    V: np.ndarray
    S: np.ndarray  # triangles drawn
    values: np.ndarray | None  # per drawn triangle, or None
    labels: np.ndarray  # per drawn triangle: handle number, -1 for none
    color: object
    title: str | None


def render_meshes(
    meshes,
    path,
    *,
    layout: str = "row",
    colors=None,
    scalars=None,
    handles=None,
    titles=None,
    turntable: int = 0,
    size=None,
    view=(20.0, -60.0),
    cmap=None,
    clim=None,
    log_scale: bool = False,
    scalar_title: str | None = None,
    edges: bool | None = None,
    fps: float = 10.0,
    up: str = "+z",
) -> Path:
    """Draw ``meshes`` [(V, F), ...] and write ``path`` (.png, .gif or .mp4) atomically; returns the path.

    - ``F`` (m, 3) triangles or (m, 4) tets (drawn by their boundary faces); all meshes share one camera framing
      that fits every one of them, so differences in size and place show.
    - PNG: the meshes side by side, ``layout="row"`` (one row) or ``"grid"`` (about square). GIF / MP4:
      ``turntable=N`` gives N views of that layout turning once around the vertical (z) axis; ``turntable=0``
      gives one frame per mesh, in order, under the camera that fits them all.
    - ``colors``: one colour for all meshes or one per mesh (any pyvista / matplotlib colour).
    - ``scalars``: one array (or None) per mesh, one value per element (per tet for tet meshes); coloured with
      ``cmap`` (default viridis) over ``clim`` (default: all values' range), ``log_scale`` for ratios, and one
      colour bar titled ``scalar_title``.
    - ``handles``: per mesh a list of element index arrays, drawn in distinct colours (over ``scalars``).
    - ``titles``: one per mesh (text above each panel, or above each frame of a sequence).
    - ``size``: (width, height) in pixels of the whole picture (default 640 x 520 per panel).
    - ``view``: camera (elevation, azimuth) in degrees, z up; ``edges``: draw element edges (default: on meshes
      with at most 3000 triangles).

    - ``up``: the meshes' up axis, ``"+z"`` (default), ``"+y"`` (most OBJ / glTF data), ``"-y"``, ... (any
      spelling of ``io.up_axis``): the meshes are turned by ``io.up_axis.rotation(up, "+z")`` so that it points up
      in the picture (y up as Blender imports it: the front of a y-up model, +z, faces the viewer's -y).

    Bad arguments raise :class:`~lieshape.errors.LieshapeError`; nothing is written then.
    """
    suffix = output_format(path)
    up = parse_up(up, "up")
    meshes = [(rotate(V, up, "+z"), F) for V, F in meshes]
    n = len(meshes)
    if n == 0:
        raise LieshapeError("render_meshes: no meshes to draw")
    if layout not in LAYOUTS:
        raise LieshapeError(f"layout: expected one of {', '.join(LAYOUTS)}, got {layout!r}")
    turntable = int(turntable)
    if turntable < 0:
        raise LieshapeError(f"turntable: expected a number of views >= 0, got {turntable}")
    if turntable and suffix == ".png":
        raise LieshapeError(f"{path}: a turntable is an animation: write a .gif or .mp4")
    if not (np.isfinite(fps) and fps > 0):
        raise LieshapeError(f"fps: expected a positive number, got {fps}")
    panels = _panels(meshes, colors, scalars, handles, titles)
    has_values = any(p.values is not None for p in panels)
    clim = _clim(panels, clim, log_scale) if has_values else None

    sequence = suffix != ".png" and turntable == 0
    cols = 1 if sequence else (n if layout == "row" else int(np.ceil(np.sqrt(n))))
    rows = 1 if sequence else -(-n // cols)
    bar = BAR_WEIGHT if has_values else 0.0
    if size is None:
        size = (round(PANEL[0] * (cols + bar)), PANEL[1] * rows)
    width, height = _size(size)

    try:
        elev, azim = (float(x) for x in view)
    except (TypeError, ValueError):
        raise LieshapeError(f"view: expected (elevation, azimuth) in degrees, got {view!r}") from None
    if not (np.isfinite(elev) and np.isfinite(azim)):
        raise LieshapeError(f"view: expected finite degrees, got {view!r}")
    azims = [azim + 360.0 * k / turntable for k in range(turntable)] if turntable else [azim]
    eyes = [_eye(elev, a) for a in azims]
    aspect = (width / (cols + bar)) / (height / rows)
    top = 0.86 if any(p.title for p in panels) else 1.0  # keep the top of each panel free for its title
    centre, distance = _framing([p.V for p in panels], eyes, aspect, top)

    style = dict(cmap=cmap or "viridis", clim=clim, log_scale=log_scale, scalar_title=scalar_title, edges=edges)
    pv = offscreen.pyvista()
    shape = (rows, cols + 1) if bar else (rows, cols)
    kw = dict(col_weights=[1.0] * cols + [bar], groups=[(np.s_[:], cols)]) if bar and rows > 1 else {}
    if bar and rows == 1:
        kw = dict(col_weights=[1.0] * cols + [bar])
    plotter = pv.Plotter(off_screen=True, window_size=(width, height), shape=shape, border=False, **kw)
    try:
        plotter.set_background("white", all_renderers=True)
        plotter.enable_anti_aliasing("ssaa", all_renderers=True)
        frames = []
        if sequence:
            for p in progress(panels, desc="drawing", unit="frame"):
                _fill(plotter, [p], 1, style, bar)
                frames.append(_shoot(plotter, [(0, 0)], centre, distance, eyes[0]))
                plotter.clear()
        else:
            _fill(plotter, panels, cols, style, bar)
            cells = [(i // cols, i % cols) for i in range(n)]
            shots = progress(eyes, desc="drawing", unit="view") if len(eyes) > 1 else eyes
            frames = [_shoot(plotter, cells, centre, distance, e) for e in shots]
    finally:
        plotter.close()
    if len(frames) > 1:
        stage(f"writing {Path(path).name} ({len(frames)} frames)")
    write_frames(path, frames, fps)
    return Path(path)


def render_rows(path, rows: list[dict]) -> Path:
    """Several pictures stacked top to bottom into one PNG ``path`` (atomic): each row is the keyword arguments of
    one :func:`render_meshes` call (``meshes``, ``titles``, ``size``, ...); narrower rows are centred on white."""
    if len(rows) == 1:
        return render_meshes(path=path, **rows[0])
    from PIL import Image

    from ..io.staging import scratch
    from .writers import write_png

    with scratch(".rows.") as tmp:
        images = []
        for i, row in enumerate(rows):
            shot = Path(tmp) / f"row{i}.png"
            render_meshes(path=shot, **row)
            images.append(np.asarray(Image.open(shot).convert("RGB")))
    width = max(im.shape[1] for im in images)
    canvas = np.full((sum(im.shape[0] for im in images), width, 3), 255, dtype=np.uint8)
    y = 0
    for im in images:
        x = (width - im.shape[1]) // 2
        canvas[y : y + im.shape[0], x : x + im.shape[1]] = im
        y += im.shape[0]
    write_png(path, canvas)
    return Path(path)


def preview(path, V, F, *, scalars=None, handles=None, title=None, color=None, size=(800, 600), **kw) -> Path:
    """One mesh to a PNG (or GIF / MP4 with ``turntable=N``): ``scalars`` one value per element, ``handles`` a
    list of element index arrays, ``title`` one line of text; other keywords as :func:`render_meshes`."""
    return render_meshes(
        [(V, F)],
        path,
        colors=color,
        scalars=None if scalars is None else [scalars],
        handles=None if handles is None else [handles],
        titles=None if title is None else [title],
        size=size,
        **kw,
    )


# --------------------------------------------------------------------------------------------------- inputs


def _per_mesh(value, n: int, what: str) -> list:
    if value is None:
        return [None] * n
    value = list(value)
    if len(value) != n:
        raise LieshapeError(f"{what}: expected one per mesh ({n}), got {len(value)}")
    return value


def _panels(meshes, colors, scalars, handles, titles) -> list[_Panel]:
    n = len(meshes)
    if colors is None or isinstance(colors, str) or all(isinstance(c, int | float | np.number) for c in colors):
        colors = [colors] * n
    colors = _per_mesh(colors, n, "colors")
    scalars = _per_mesh(scalars, n, "scalars")
    handles = _per_mesh(handles, n, "handles")
    titles = _per_mesh(titles, n, "titles")
    out = []
    for i, mesh in enumerate(meshes):
        try:
            V, F = mesh
        except (TypeError, ValueError):
            raise LieshapeError(f"meshes[{i}]: expected a (V, F) pair") from None
        V, F = check_mesh(V, F, f"meshes[{i}]")
        S, owner = surface(F)
        values = None
        if scalars[i] is not None:
            s = np.asarray(scalars[i], dtype=float).ravel()
            if len(s) != len(F):
                raise LieshapeError(f"scalars[{i}]: expected {len(F)} values (one per element), got {len(s)}")
            values = s[owner]
        element_label = np.full(len(F), -1)
        for k, h in enumerate(handles[i] or []):
            idx = np.asarray(h).ravel()
            if idx.size and (idx.dtype.kind not in "iu" or idx.min() < 0 or idx.max() >= len(F)):
                raise LieshapeError(f"handles[{i}][{k}]: expected element indices in [0, {len(F)})")
            element_label[idx.astype(np.int64)] = k
        out.append(_Panel(V, S, values, element_label[owner], colors[i] or BASE_COLOR, titles[i]))
    return out


def _clim(panels, clim, log_scale: bool) -> tuple[float, float]:
    if clim is not None:
        lo, hi = float(clim[0]), float(clim[1])
        if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi) or (log_scale and lo <= 0):
            raise LieshapeError(f"clim: expected finite lo < hi (lo > 0 for log_scale), got {clim!r}")
        return lo, hi
    v = np.concatenate([p.values for p in panels if p.values is not None])
    v = v[np.isfinite(v)]
    if log_scale:
        v = v[v > 0]
    if v.size == 0:
        return (0.5, 2.0) if log_scale else (0.0, 1.0)
    lo, hi = float(v.min()), float(v.max())
    if lo == hi:
        pad = abs(lo) * 0.01 or 1.0
        return (lo / 1.01, hi * 1.01) if log_scale else (lo - pad, hi + pad)
    return lo, hi


def _size(size) -> tuple[int, int]:
    try:
        w, h = (int(x) for x in size)
    except (TypeError, ValueError):
        raise LieshapeError(f"size: expected (width, height) in pixels, got {size!r}") from None
    if not (16 <= w <= 8192 and 16 <= h <= 8192):
        raise LieshapeError(f"size: width and height must be 16 to 8192 pixels, got {w} x {h}")
    return w, h


# --------------------------------------------------------------------------------------------------- camera


def _eye(elev: float, azim: float) -> np.ndarray:
    e, a = np.radians(elev), np.radians(azim)
    return np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])


def _frame_axes(eye: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    up = np.array([0.0, 0.0, 1.0])
    right = np.cross(-eye, up)
    if np.linalg.norm(right) < 1e-9:  # looking straight down or up: y is up on screen
        right = np.cross(-eye, [0.0, 1.0, 0.0])
    right /= np.linalg.norm(right)
    return right, np.cross(right, -eye)


def _framing(Vs, eyes, aspect: float, top: float) -> tuple[np.ndarray, float]:
    """Centre (bounding-box centre of all meshes) and the camera distance at which every mesh fits its panel from
    every eye direction, with a small margin."""
    pts = np.concatenate([V if len(V) <= 200_000 else V[:: -(-len(V) // 200_000)] for V in Vs])
    lo, hi = pts.min(0), pts.max(0)
    centre = (lo + hi) / 2
    c = pts - centre
    tan_v = np.tan(np.radians(VIEW_ANGLE) / 2) * top
    tan_h = np.tan(np.radians(VIEW_ANGLE) / 2) * aspect
    d = 0.0
    for eye in eyes:
        right, up = _frame_axes(eye)
        z = c @ eye
        d = max(d, float(np.max(np.abs(c @ right) / tan_h + z)), float(np.max(np.abs(c @ up) / tan_v + z)))
    scale = float(np.linalg.norm(hi - lo)) or 1.0
    return centre, max(d * 1.06, 1e-3 * scale)


# --------------------------------------------------------------------------------------------------- drawing


def _fill(plotter, panels, cols: int, style: dict, bar: float) -> None:
    pv = offscreen.pyvista()
    mapper = None
    for i, p in enumerate(panels):
        plotter.subplot(i // cols, i % cols)
        edges = style["edges"] if style["edges"] is not None else len(p.S) <= EDGES_UP_TO
        common = dict(show_edges=edges, edge_color="#505050", line_width=0.5, ambient=0.2, diffuse=0.85)
        rest = p.labels < 0
        if rest.any():
            poly = pv.PolyData.from_regular_faces(p.V, p.S[rest])
            if p.values is not None:
                poly.cell_data["values"] = p.values[rest]
                actor = plotter.add_mesh(
                    poly,
                    scalars="values",
                    preference="cell",
                    cmap=style["cmap"],
                    clim=style["clim"],
                    log_scale=style["log_scale"],
                    nan_color="#808080",
                    show_scalar_bar=False,
                    **common,
                )
                mapper = actor.mapper
            else:
                plotter.add_mesh(poly, color=p.color, **common)
        for k in np.unique(p.labels[~rest]):
            poly = pv.PolyData.from_regular_faces(p.V, p.S[p.labels == k])
            plotter.add_mesh(poly, color=HANDLE_COLORS[k % len(HANDLE_COLORS)], **common)
        if p.title:
            plotter.add_text(str(p.title), position="upper_edge", font_size=12, color="black")
    if bar and mapper is not None:
        plotter.subplot(0, plotter.shape[1] - 1)
        plotter.add_scalar_bar(
            title=style["scalar_title"] or "",
            mapper=mapper,
            vertical=True,
            position_x=0.12,
            position_y=0.08,
            width=0.45,
            height=0.7,
            color="black",
            n_labels=5,
            fmt="%.3g",
            title_font_size=14,
            label_font_size=12,
        )


def _shoot(plotter, cells, centre, distance: float, eye: np.ndarray) -> np.ndarray:
    _, up = _frame_axes(eye)
    for r, c in cells:
        plotter.subplot(r, c)
        plotter.camera_position = [tuple(centre + distance * eye), tuple(centre), tuple(up)]
        plotter.camera.view_angle = VIEW_ANGLE
        plotter.renderer.reset_camera_clipping_range()
    plotter.render()  # screenshot() renders only the first time (before that, render() does nothing)
    img = plotter.screenshot(None, return_img=True)
    return np.ascontiguousarray(img[..., :3], dtype=np.uint8)
