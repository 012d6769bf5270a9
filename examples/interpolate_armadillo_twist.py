"""In-between a real mesh twisted by one and a half turns: the 86k-face armadillo twisted by 540 degrees about its
vertical axis, half way (t = 0.5), by lie-unwrap and lie-winding, next to the exact twist by 270 degrees, coloured by
each vertex's distance to it. Needs ../shared/data (``LIESHAPE_DATA``).

Run: .venv/bin/python examples/interpolate_armadillo_twist.py [OUT.png]
"""

import sys

import numpy as np

from lieshape import shapes
from lieshape.io.data import data_dir
from lieshape.io.meshes import read_mesh
from lieshape.meshes import interpolation
from lieshape.render import render_rows

V, F = read_mesh(data_dir() / "meshes" / "armadillo-86k.obj")
V = V - V.mean(axis=0)
theta = 3 * np.pi
target, truth = shapes.twist(V, theta, axis="y"), shapes.twist(V, 0.5 * theta, axis="y")
diag = np.linalg.norm(np.ptp(V, axis=0))
meshes, titles, scalars = [(target, F)], ["target: 540 degrees"], [np.zeros(len(F))]
for method in ("lie-unwrap", "lie-winding"):
    X = interpolation(V, target, F, method=method)(0.5)
    err = np.linalg.norm(X - truth, axis=1) / diag
    print(f"{method:12s} t = 0.5: max vertex error {100 * err.max():.3f} % of the diagonal")
    meshes.append((X, F))
    titles.append(f"{method}, t = 0.5: max error {100 * err.max():.2g} %")
    scalars.append(100 * err[F].mean(axis=1))
meshes.append((truth, F))
titles.append("exact: 270 degrees")
scalars.append(np.zeros(len(F)))
out = sys.argv[1] if len(sys.argv) > 1 else "armadillo_twist.png"
row = dict(meshes=meshes, titles=titles, scalars=scalars, scalar_title="err. %", up="y", edges=False)
render_rows(out, [row])
print(f"wrote {out}")
