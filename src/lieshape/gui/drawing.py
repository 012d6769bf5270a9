"""The deformed mesh in the page: drawn once, then moved by new vertex positions only.

viser sends a mesh node's arrays when it is made and each array again when it is assigned, so :class:`PartedMesh`
makes its nodes (one per colour level, :mod:`.colours`) only when the levels change (:meth:`PartedMesh.show`:
positions and faces) and otherwise assigns new positions (:meth:`PartedMesh.move`: float32, no faces; the browser
computes the normals). Updates that pile up while the link or the browser is busy replace each other in viser's
send buffer (one slot per node and property), so a drag never queues stale poses on the websocket.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np


def surface_side(V, tris) -> str:
    """``"front"`` when the triangles close a surface oriented outward (each edge used once in each direction and
    a positive enclosed volume): the browser may skip the back faces, which it never shows there; else
    ``"double"``."""
    tris = np.asarray(tris, dtype=np.int64)
    if len(tris) == 0:
        return "double"
    n = int(tris.max()) + 1
    a, b = tris.ravel(), np.roll(tris, -1, axis=1).ravel()
    edges = a * n + b
    unique, counts = np.unique(edges, return_counts=True)
    if (counts != 1).any() or not np.isin(b * n + a, unique).all():
        return "double"
    P = np.asarray(V, dtype=float)[tris]
    volume = np.einsum("ij,ij->i", P[:, 0], np.cross(P[:, 1], P[:, 2])).sum() / 6.0
    return "front" if volume > 0 else "double"


class PartedMesh:
    """One mesh drawn as parts of one colour each, under the scene node ``name``."""

    def __init__(self, server, name: str, on_click: Callable | None = None):
        self.server = server
        self.name = name
        self.on_click = on_click
        self.parts: list = []  # (viser mesh handle, its vertex indices into the whole mesh)
        self.level: np.ndarray | None = None  # the colour level of each triangle shown
        self.colors: list = []
        self.shows = 0  # how often the parts were made (faces sent)
        self.moves = 0  # how often only positions were sent

    def same_levels(self, level: np.ndarray, colors: Sequence) -> bool:
        return self.level is not None and np.array_equal(self.level, level) and list(self.colors) == list(colors)

    def show(self, X, tris, level, colors: Sequence, visible: bool, side: str = "double") -> None:
        """Make the parts: the triangles ``tris`` of level i in ``colors[i]``, at positions X."""
        X32 = np.asarray(X, dtype=np.float32)
        tris = np.asarray(tris)
        level = np.asarray(level, dtype=np.int64)
        scene = self.server.scene
        with self.server.atomic():
            self.remove()
            order = np.argsort(level, kind="stable")
            bounds = np.searchsorted(level[order], np.arange(len(colors) + 1))
            for i, color in enumerate(colors):
                fi = order[bounds[i] : bounds[i + 1]]
                if fi.size == 0:
                    continue
                vid, local = np.unique(tris[fi], return_inverse=True)
                part = scene.add_mesh_simple(
                    f"{self.name}/part_{i}",
                    X32[vid],
                    local.reshape(-1, 3).astype(np.uint32),
                    color=tuple(int(c) for c in color),
                    flat_shading=False,
                    side=side,
                    visible=visible,
                    cast_shadow=False,
                    receive_shadow=False,
                )
                if self.on_click is not None:
                    part.on_click(self.on_click)
                self.parts.append((part, vid))
        self.level, self.colors = level.copy(), list(colors)
        self.shows += 1

    def move(self, X) -> None:
        """New positions for every part (one message per part, sent together)."""
        X32 = np.asarray(X, dtype=np.float32)
        with self.server.atomic():
            for part, vid in self.parts:
                part.vertices = X32[vid]
        self.moves += 1

    def set_visible(self, shown: bool) -> None:
        for part, _ in self.parts:
            part.visible = shown

    def remove(self) -> None:
        for part, _ in self.parts:
            part.remove()
        self.parts = []
        self.level = None
