"""What the app's colours mean: handle colours, a handle's weights and the area distortion, as colour levels.

viser's updatable meshes carry one colour each, so the page draws a mesh as a few parts, one per colour level:
:func:`handle_levels`, :func:`weight_levels` and :func:`distortion_levels` give each drawn triangle its level and
each level its RGB colour. A pose change then moves the parts' vertices only; the levels change only with the
handle set, the shown handle or (area distortion) a settled pose.

- Handles: handle k in ``registry.HANDLE_COLORS[k]`` (the colours of ``lieshape render`` and the demo page),
  the selected one lighter; free triangles in ``registry.MESH_COLOR`` (:data:`FREE_COLOR`), as in renders.
- Weights: the weight w in [0, 1] of the selected handle (``Deformer.W``: one per element and handle), in
  ``WEIGHT_LEVELS`` equal steps of a sequential ramp (dark blue 0 to yellow 1).
- Area distortion: the ratio r = deformed / rest area per triangle on a log scale, diverging: blue where the
  surface shrinks, white where r = 1, red where it grows, saturated at r = 1 / ``AREA_SPAN`` and ``AREA_SPAN``.
"""

from __future__ import annotations

import numpy as np

from ..registry import HANDLE_COLORS, MESH_COLOR

WEIGHT_LEVELS = 10
AREA_LEVELS = 9
AREA_SPAN = 4.0
WEIGHT_RAMP = ((68, 1, 84), (59, 82, 139), (33, 145, 140), (94, 201, 98), (253, 231, 37))  # viridis' stops
AREA_RAMP = ((33, 102, 172), (247, 247, 247), (178, 24, 43))  # shrink, equal, grow

Levels = tuple[np.ndarray, list[tuple[int, int, int]]]  # (level of each triangle, colour of each level)


def hex_rgb(color: str) -> tuple[int, int, int]:
    """``"#d62728"`` -> (214, 39, 40)."""
    c = color.lstrip("#")
    return int(c[0:2], 16), int(c[2:4], 16), int(c[4:6], 16)


FREE_COLOR = hex_rgb(MESH_COLOR)  # faces of no handle, as in renders


def handle_rgb(k: int, selected: bool = False) -> tuple[int, int, int]:
    """Handle k's colour; the selected handle's is mixed 45 % towards white."""
    rgb = np.array(hex_rgb(HANDLE_COLORS[k % len(HANDLE_COLORS)]), dtype=float)
    if selected:
        rgb = rgb + 0.45 * (255.0 - rgb)
    return tuple(int(round(x)) for x in rgb)  # type: ignore[return-value]


def ramp(stops, t) -> np.ndarray:
    """(n, 3) float RGB of a piecewise linear colour ramp through equally spaced ``stops`` at t in [0, 1]
    (clipped)."""
    stops = np.asarray(stops, dtype=float)
    x = np.clip(np.asarray(t, dtype=float).ravel(), 0.0, 1.0) * (len(stops) - 1)
    i = np.minimum(x.astype(np.int64), len(stops) - 2)
    f = (x - i)[:, None]
    return (1 - f) * stops[i] + f * stops[i + 1]


def level_colors(stops, n: int) -> list[tuple[int, int, int]]:
    """The colours of n equal levels of [0, 1]: the ramp at each level's middle, (i + 1/2) / n."""
    rgb = np.rint(ramp(stops, (np.arange(n) + 0.5) / n)).astype(int)
    return [tuple(int(x) for x in c) for c in rgb]  # type: ignore[misc]


def quantize(t, n: int) -> np.ndarray:
    """Level in 0..n-1 of values t in [0, 1] (clipped; 1 falls in the top level), NaN in the middle level."""
    t = np.asarray(t, dtype=float)
    level = np.clip(np.floor(np.nan_to_num(t, nan=0.5) * n), 0, n - 1).astype(np.int64)
    return level


def handle_levels(owner, n_elements: int, handle_sets, selected: int | None = None) -> Levels:
    """Handle colours: level 0 free, level k + 1 handle k (element sets ``handle_sets`` of a mesh of
    ``n_elements``; ``owner``: the element of each drawn triangle)."""
    group = np.zeros(n_elements, dtype=np.int64)
    for k, el in enumerate(handle_sets):
        group[el] = k + 1
    colors = [FREE_COLOR] + [handle_rgb(k, k == selected) for k in range(len(handle_sets))]
    return group[np.asarray(owner)], colors


def weight_levels(w_elements, owner, n: int = WEIGHT_LEVELS) -> Levels:
    """One handle's weights per element -> levels of its drawn triangles (``owner``: element of each)."""
    return quantize(np.asarray(w_elements, dtype=float)[np.asarray(owner)], n), level_colors(WEIGHT_RAMP, n)


def area_ratio(V, X, tris) -> np.ndarray:
    """Deformed over rest area of each triangle (1 where the rest triangle has no area)."""
    V, X, tris = np.asarray(V, dtype=float), np.asarray(X, dtype=float), np.asarray(tris, dtype=np.int64)

    def areas(P):
        return 0.5 * np.linalg.norm(np.cross(P[tris[:, 1]] - P[tris[:, 0]], P[tris[:, 2]] - P[tris[:, 0]]), axis=1)

    rest, now = areas(V), areas(X)
    out = np.ones(len(tris))
    ok = rest > 0
    out[ok] = now[ok] / rest[ok]
    return out


def distortion_t(ratio, span: float = AREA_SPAN) -> np.ndarray:
    """Position in [0, 1] of area ratios on the diverging scale: log(r) / log(span) mapped from [-1, 1]
    (1/2 at r = 1; r and 1/r symmetric about it)."""
    r = np.asarray(ratio, dtype=float)
    with np.errstate(divide="ignore"):
        s = np.log(np.maximum(r, 1e-300)) / np.log(span)
    return np.clip(0.5 * (s + 1.0), 0.0, 1.0)


def distortion_levels(V, X, tris, n: int = AREA_LEVELS, span: float = AREA_SPAN) -> Levels:
    """Area distortion of the pose X (rest V) -> levels of the drawn triangles ``tris``."""
    return quantize(distortion_t(area_ratio(V, X, tris), span), n), level_colors(AREA_RAMP, n)


def swatch(rgb) -> str:
    """A small coloured square (HTML) for the panel's legend."""
    r, g, b = rgb
    return (
        f'<span style="display:inline-block;width:0.9em;height:0.9em;border-radius:2px;vertical-align:-0.1em;'
        f'background:rgb({r},{g},{b})"></span>'
    )
