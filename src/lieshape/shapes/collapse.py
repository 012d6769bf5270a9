"""A simulated collapse: a balloon (an icosphere) dropped on the ground while it loses its air, as registered frames.

Position-based dynamics (Mueller et al. 2007) in batched numpy: per substep, gravity moves the vertices, then
Jacobi iterations project (averaged per vertex, over-relaxed) the edge lengths (the skin barely stretches), a weak
hinge distance across every edge (the skin hardly resists bending, so it wrinkles), the enclosed volume (the air,
whose target falls from the rest volume to ``keep`` of it between the frames ``leak``) and the ground z >= 0 (with
friction). A tiny seeded jitter of the rest shape breaks the sphere's symmetry. The result has the character of a
real crumple: many faces turn by tens of degrees within two frames while their vertices move on nearly straight
lines, which is where interpolating element transformations is hardest (issue 17).

``collapse`` is deterministic (same arguments, same frames, bit for bit) and caches its frames on disk, keyed by
its arguments, under ``$LIESHAPE_CACHE`` or ``$XDG_CACHE_HOME/lieshape`` (``~/.cache/lieshape``), so benchmarks do
not simulate again.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from ._util import count, positive
from .icosphere import icosphere

GRAVITY = 9.81  # m / s^2, along -z
STRETCH = 1.0  # stiffness of the edge lengths per iteration
BEND = 0.02  # stiffness of the hinge distances per iteration
RELAX = 1.5  # over-relaxation of the averaged Jacobi corrections
FRICTION = 0.5  # share of the tangential velocity a vertex on the ground loses per substep
DAMPING = 0.998  # velocity kept per substep
JITTER = 1e-3  # of the radius: the seeded perturbation of the rest shape
VERSION = 1  # part of the cache key: bump when the simulation changes


def cache_folder() -> Path:
    """Where generated sequences are kept: ``$LIESHAPE_CACHE``, else ``$XDG_CACHE_HOME/lieshape`` (default
    ``~/.cache/lieshape``)."""
    if os.environ.get("LIESHAPE_CACHE"):
        return Path(os.environ["LIESHAPE_CACHE"])
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "lieshape"


def _hinges(F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unique edges (e, 2) and, per interior edge, the two vertices opposite it (h, 2)."""
    directed = np.stack([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]], axis=1).reshape(-1, 2)
    opposite = F[:, [2, 0, 1]].ravel()
    key = np.sort(directed, axis=1)
    edges, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    order = np.argsort(inverse.ravel(), kind="stable")
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    pair = counts == 2
    hinges = np.stack([opposite[order[starts[pair]]], opposite[order[starts[pair] + 1]]], axis=1)
    return edges, hinges


def _volume(x: np.ndarray, F: np.ndarray) -> float:
    X = x[F]
    return float(np.einsum("ij,ij->", X[:, 0], np.cross(X[:, 1], X[:, 2]))) / 6.0


def _distance_pass(
    x: np.ndarray, pairs: np.ndarray, rest: np.ndarray, stiffness: float, degree: np.ndarray, out: np.ndarray
) -> None:
    """Averaged Jacobi corrections of |x_a - x_b| towards ``rest`` for all pairs, added to ``out``."""
    d = x[pairs[:, 1]] - x[pairs[:, 0]]
    length = np.sqrt(np.einsum("ij,ij->i", d, d))
    c = (0.5 * stiffness * (length - rest) / np.maximum(length, 1e-12))[:, None] * d
    n = len(x)
    for j in range(3):
        out[:, j] += (np.bincount(pairs[:, 0], c[:, j], n) - np.bincount(pairs[:, 1], c[:, j], n)) / degree[:, 0]


def simulate(
    level: int = 5, frames: int = 53, fps: float = 60.0, substeps: int = 4, iterations: int = 12, drop: float = 0.05,
    keep: float = 0.3, leak: tuple[int, int] = (2, 40), seed: int = 0,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Frames (frames, n, 3) and faces (m, 3) of the collapse, simulated (no cache); see the module docstring.

    Recorded at ``fps`` frames per second; the unit sphere starts ``drop`` above the ground at rest; the air's
    volume target falls linearly from the rest volume to ``keep`` of it between frames ``leak[0]`` and ``leak[1]``.
    """
    level, frames = count("level", level, 1), count("frames", frames, 2)
    substeps, iterations = count("substeps", substeps), count("iterations", iterations)
    positive(fps=fps, keep=keep)
    V, F = icosphere(level)
    rng = np.random.default_rng(seed)
    V = V * (1.0 + JITTER * rng.standard_normal((len(V), 1)))
    edges, hinges = _hinges(F)
    rest_e = np.linalg.norm(V[edges[:, 1]] - V[edges[:, 0]], axis=1)
    rest_h = np.linalg.norm(V[hinges[:, 1]] - V[hinges[:, 0]], axis=1)
    n = len(V)
    deg_e = np.maximum(np.bincount(edges.ravel(), minlength=n), 1)[:, None] / RELAX
    deg_h = np.maximum(np.bincount(hinges.ravel(), minlength=n), 1)[:, None] / RELAX
    rest_volume = _volume(V, F)
    x = V - [0.0, 0.0, V[:, 2].min() - drop]
    v = np.zeros_like(x)
    dt = 1.0 / (fps * substeps)
    out = np.empty((frames, n, 3))
    out[0] = x
    corr = np.empty_like(x)
    for k in range(1, frames):
        share = np.clip((k - leak[0]) / max(leak[1] - leak[0], 1), 0.0, 1.0)
        target = rest_volume * (1.0 - (1.0 - keep) * share)
        for _ in range(substeps):
            v[:, 2] -= GRAVITY * dt
            p = x + v * dt
            for _ in range(iterations):
                corr[:] = 0.0
                _distance_pass(p, edges, rest_e, STRETCH, deg_e, corr)
                _distance_pass(p, hinges, rest_h, BEND, deg_h, corr)
                p += corr
                # the air: one projection of the enclosed volume onto its target (gradient: area normals / 3)
                X = p[F]
                g = np.zeros_like(p)
                face_g = np.cross(X[:, 1] - X[:, 0], X[:, 2] - X[:, 0]) / 6.0
                for j in range(3):
                    g[:, j] = np.bincount(F.ravel(), np.repeat(face_g[:, j], 3), n)
                lam = (target - _volume(p, F)) / max(float(np.einsum("ij,ij->", g, g)), 1e-300)
                p += lam * g
                np.maximum(p[:, 2], 0.0, out=p[:, 2])  # the ground
            v = (p - x) / dt
            ground = p[:, 2] <= 1e-9
            v[ground, :2] *= 1.0 - FRICTION
            v[ground, 2] = np.maximum(v[ground, 2], 0.0)
            v *= DAMPING
            x = p
        out[k] = x
    return out, F


def collapse(cache: bool = True, **options: Any) -> tuple[np.ndarray, np.ndarray]:
    """Frames (frames, n, 3) and faces (m, 3) of :func:`simulate` (same options), read from the cache when it has
    them, else simulated and stored there (written to a temporary file, then renamed).

    >>> frames, F = collapse(level=2, frames=6, cache=False)
    >>> frames.shape, F.shape, bool(np.isfinite(frames).all())
    ((6, 162, 3), (320, 3), True)
    """
    if not cache:
        return simulate(**options)
    key = hashlib.sha256(repr((VERSION, sorted(options.items()))).encode()).hexdigest()[:16]
    path = cache_folder() / f"collapse-{key}.npz"
    try:
        with np.load(path) as data:
            return data["frames"], data["faces"]
    except (OSError, KeyError, ValueError, EOFError, zipfile.BadZipFile):  # absent or unreadable: simulate
        pass
    frames, F = simulate(**options)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path.parent, suffix=".npz", delete=False) as tmp:
            np.savez(tmp, frames=frames, faces=F)
        os.replace(tmp.name, path)
    except OSError:  # a read-only cache: the frames are still returned
        pass
    return frames, F
