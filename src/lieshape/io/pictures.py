"""Quick pictures of meshes side by side (matplotlib, headless): flat-shaded triangles, one panel per mesh."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from .arrays import StrPath, atomic_write


def _surface(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    if F.shape[1] == 3:
        return F
    from ..shapes import boundary_faces

    return boundary_faces(F)


def render_meshes(
    meshes: Sequence[tuple[ArrayLike, ArrayLike]],
    path: StrPath,
    titles: Sequence[str] | None = None,
    *,
    columns: int | None = None,
    view: tuple[float, float] = (20.0, -60.0),
    colour: tuple[float, float, float] = (0.85, 0.65, 0.3),
    size: float = 3.0,
) -> Path:
    """Draw meshes [(V, F), ...] in a grid (``columns`` per row, default all in one row) with one shared scale and
    write a PNG atomically; returns the path.

    Tetrahedral meshes are drawn by their boundary faces. Lambert shading from a light at the camera.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    allV = np.concatenate([np.asarray(V) for V, _ in meshes])
    lo, hi = allV.min(0), allV.max(0)
    centre, half = (lo + hi) / 2, (hi - lo).max() / 2
    elev, azim = np.radians(view[0]), np.radians(view[1])
    eye = np.array([np.cos(elev) * np.cos(azim), np.cos(elev) * np.sin(azim), np.sin(elev)])
    cols = columns or len(meshes)
    rows = -(-len(meshes) // cols)
    fig = plt.figure(figsize=(size * cols, size * 1.1 * rows))
    for i, (V, F) in enumerate(meshes):
        V = np.asarray(V)
        S = _surface(V, np.asarray(F))
        tri = V[S]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
        shade = 0.25 + 0.75 * np.abs(n @ eye)
        ax = fig.add_subplot(rows, cols, i + 1, projection="3d")
        ax.add_collection3d(Poly3DCollection(tri, facecolors=shade[:, None] * np.array(colour), edgecolor="none"))
        for lim, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre, strict=True):
            lim(c - half, c + half)
        ax.set_box_aspect((1, 1, 1))
        ax.view_init(*view)
        ax.set_axis_off()
        if titles:
            ax.set_title(titles[i], fontsize=10)
    fig.tight_layout()
    out = Path(path)
    atomic_write(out, lambda tmp: fig.savefig(tmp, dpi=90, format="png"))
    plt.close(fig)
    return out
