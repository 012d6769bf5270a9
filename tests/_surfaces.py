"""Analytic test surfaces for the selection tools: a flat (optionally jittered) grid and a unit icosphere."""

from __future__ import annotations

import numpy as np


def grid(n: int, half: float = 1.0, jitter: float = 0.0, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """The square [-half, half]^2 at z = 0 in n x n cells of two triangles each; inner vertices moved by up to
    ``jitter`` cell widths (an irregular mesh)."""
    x = np.linspace(-half, half, n + 1)
    X, Y = np.meshgrid(x, x, indexing="ij")
    V = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    if jitter:
        inner = (np.abs(V[:, 0]) < half) & (np.abs(V[:, 1]) < half)
        shift = np.random.default_rng(seed).uniform(-jitter, jitter, (len(V), 2)) * (2 * half / n)
        V[inner, :2] += shift[inner]
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    return V, np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])


def icosphere(subdivisions: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """The unit sphere as a subdivided icosahedron (symmetric about the three coordinate planes)."""
    import trimesh

    s = trimesh.creation.icosphere(subdivisions=subdivisions, radius=1.0)
    return np.asarray(s.vertices, dtype=float), np.asarray(s.faces, dtype=np.int64)
