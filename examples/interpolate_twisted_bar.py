"""In-between and extrapolate a bar twisted by 540 degrees (like thesis Fig. 5.1): linear blending, the principal
Lie geodesic (short way round), the unwrapped Lie path and lie-winding (the default of ``lieshape interpolate``).

Run: .venv/bin/python examples/interpolate_twisted_bar.py [OUT.png]
"""

import sys

import numpy as np

from lieshape import shapes
from lieshape.io.pictures import render_meshes
from lieshape.meshes import interpolation

V, F = shapes.bar(segments=(40, 5, 5))
theta = 3.0 * np.pi
V1 = shapes.twist(V, theta)
times = [-0.25, 0.0, 0.5, 1.0, 1.25]
diag = np.linalg.norm(V.max(0) - V.min(0))
rows = []
for method in ("linear", "lie", "lie-unwrap", "lie-winding"):
    path = interpolation(V, V1, F, method=method)
    frames = [path(t) for t in times]
    err = (
        max(np.linalg.norm(X - shapes.twist(V, t * theta), axis=1).max() for X, t in zip(frames, times, strict=True))
        / diag
    )
    print(f"{method:10s} max error vs the analytic twist over t={times}: {100 * err:.2f} % of the diagonal")
    rows.append((method, frames))
out = sys.argv[1] if len(sys.argv) > 1 else "twisted_bar.png"
meshes, titles = [], []
for method, frames in rows:
    for t, X in zip(times, frames, strict=True):
        meshes.append((X, F))
        titles.append(f"{method} t={t:g}")
render_meshes(meshes, out, titles, columns=len(times), view=(15, -30), size=2.4)
print(f"wrote {out}")
