"""``lieshape bench interpolate-keys``: in-betweens from keyframes on the horse gallop, against the held-out frames.

Every ``s``-th frame of the gallop (../shared/data/sumner/horse-gallop, 48 frames; s = 2, 4, 8) is a key at its
frame number as its time; every other frame between the first and the last key is reconstructed and compared with
the true frame: mean and max vertex error in % of the bounding-box diagonal, per method:

- ``lie-spline``: ``meshes.spline.MeshSpline`` through all keys, its default ``paths`` model (lie-winding per
  segment made C1);
- ``lie-spline-algebra``: its ``algebra`` model (C1 in M^n, eq. 2.5-2.6 lifted);
- ``lie-spline-tension-1``: the default model with tension 1 (zero velocity at every key), for keys too sparse for
  their velocities (spacing 8 samples the gallop's near 12-frame period 1.5 times a period);
- ``catmull-rom``: a cubic Hermite spline on vertex positions with the same key velocities
  (``spline.key_velocities``: Catmull-Rom for even keys), the vertex-space counterpart;
- ``linear``: linear vertex blending per interval;
- ``lie-winding``: the two-key ``lie-winding`` path per interval (C0 at the keys).

``n`` (optional): a single spacing instead of 2, 4 and 8.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from ..io.data import data_dir
from ..meshes.spline import MeshSpline, hermite_weights, key_velocities, locate
from ..meshes.winding import WindingInterpolation

SPACINGS = (2, 4, 8)
METHODS = ("lie-spline", "lie-spline-algebra", "lie-spline-tension-1", "catmull-rom", "linear", "lie-winding")


class VertexSpline:
    """Cubic Hermite curve through key vertex positions (K, n, 3) at ``times`` with ``key_velocities``: the
    Catmull-Rom spline on vertices (even times), linear along the end velocities outside the keys."""

    def __init__(self, keys, times):
        self.keys, self.times = np.asarray(keys, dtype=float), np.asarray(times, dtype=float)
        self.X = np.diff(self.keys, axis=0)
        self.W = key_velocities(self.X, np.diff(self.times))

    def __call__(self, t: float) -> np.ndarray:
        T = self.times
        if t <= T[0] or t >= T[-1]:
            end = 0 if t <= T[0] else -1
            return self.keys[end] + (t - T[end]) * self.W[end]
        k, tau = locate(t, T)
        d = T[k + 1] - T[k]
        a, b = hermite_weights(tau)
        return self.keys[k] + tau * self.X[k] + a * (d * self.W[k] - self.X[k]) + b * (d * self.W[k + 1] - self.X[k])


class PerInterval:
    """A two-key path per interval between consecutive keys (``make(V0, V1)`` called with t in [0, 1])."""

    def __init__(self, keys, times, make):
        self.times = np.asarray(times, dtype=float)
        self.paths = [make(keys[k], keys[k + 1]) for k in range(len(keys) - 1)]

    def __call__(self, t: float) -> np.ndarray:
        k, tau = locate(t, self.times)
        return self.paths[k](tau)


def keyframe_errors(frames, F, spacing: int, methods=METHODS) -> dict:
    """Mean / max error (% of the first frame's bbox diagonal) per method for keys every ``spacing`` frames, over
    the frames strictly between keys; the seconds to set the path up (with its first frame) and the milliseconds
    per frame after that."""
    frames = np.asarray(frames, dtype=float)
    diag = float(np.linalg.norm(frames[0].max(0) - frames[0].min(0)))
    key_ids = np.arange(0, len(frames), spacing)
    held = [i for i in range(key_ids[0], key_ids[-1]) if i % spacing]
    keys, times = frames[key_ids], key_ids.astype(float)
    makers: dict[str, Callable[[], Callable[[float], np.ndarray]]] = {
        "lie-spline": lambda: MeshSpline(keys, F, times),
        "lie-spline-algebra": lambda: MeshSpline(keys, F, times, model="algebra"),
        "lie-spline-tension-1": lambda: MeshSpline(keys, F, times, tension=1.0),
        "catmull-rom": lambda: VertexSpline(keys, times),
        "linear": lambda: PerInterval(keys, times, lambda a, b: lambda t: (1.0 - t) * a + t * b),
        "lie-winding": lambda: PerInterval(keys, times, lambda a, b: WindingInterpolation(a, b, F)),
    }
    out: dict = {f"s{spacing}_keys": len(key_ids), f"s{spacing}_held_out": len(held)}
    for m in methods:
        t0 = time.perf_counter()
        path = makers[m]()
        path(float(held[0]))  # compiles (or loads) any kernel before the frames are timed
        t1 = time.perf_counter()
        got = [path(float(i)) for i in held]
        t2 = time.perf_counter()
        e = np.concatenate([np.linalg.norm(x - frames[i], axis=1) for x, i in zip(got, held, strict=True)]) / diag
        out[f"s{spacing}_{m}_mean_pct"] = round(100 * float(e.mean()), 4)
        out[f"s{spacing}_{m}_max_pct"] = round(100 * float(e.max()), 4)
        out[f"s{spacing}_{m}_setup_seconds"] = round(t1 - t0, 2)
        out[f"s{spacing}_{m}_ms_per_frame"] = round(1e3 * (t2 - t1) / len(held), 2)
    return out


def bench_interpolate_keys(n: int | None = None) -> dict:
    """All figures on the gallop (``n``: one spacing only)."""
    from ..io.sequences import read_sequence

    folder = data_dir() / "sumner" / "horse-gallop"
    if not folder.is_dir():
        return {"gallop_skipped": f"{folder} not found"}
    _, frames, F = read_sequence(sorted(folder.glob("00*.obj")), progress=False)
    out: dict = {}
    for s in (n,) if n else SPACINGS:
        out.update(keyframe_errors(frames, F, s))
    return out
