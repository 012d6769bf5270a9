"""Server-side times of the app's selection tools on the 86k-face armadillo (../shared/data/meshes), best of 3 after
one warm-up call: what a click, a box, a lasso, a grow / shrink and the first mirror cost before the page redraws.
The camera is the app's initial one at 1280 x 800 (from the side, a little from above).

Run: PYTHONPATH=src .venv/bin/python examples/selection_timings.py [MESH]
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from lieshape.gui.app import _view_direction
from lieshape.gui.geodesic import ElementGeodesics
from lieshape.gui.picking import ray_hits, surface_of
from lieshape.gui.regions import mirror_elements, symmetry_plane
from lieshape.gui.screen import Camera, elements_in_region
from lieshape.io.data import data_dir
from lieshape.io.meshes import read_mesh
from lieshape.io.up_axis import guess_up

W, H, FOV = 1280, 800, np.radians(75.0)


def best(fn, repeats: int = 3) -> tuple[float, object]:
    out = fn()
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def look_at(eye, target, up) -> Camera:
    z = (target - eye) / np.linalg.norm(target - eye)
    x = np.cross(z, -up)
    x /= np.linalg.norm(x)
    R = np.column_stack([x, np.cross(z, x), z])
    from scipy.spatial.transform import Rotation

    qx, qy, qz, qw = Rotation.from_matrix(R).as_quat()
    return Camera(eye, np.array([qw, qx, qy, qz]), FOV, W, H)


def main(argv: list[str]) -> int:
    path = Path(argv[0]) if argv else data_dir() / "meshes" / "armadillo-86k.obj"
    V, F = read_mesh(path)[:2]
    up = guess_up(V, F).up
    upv = np.eye(3)["xyz".index(up[-1])] * (-1 if up.startswith("-") else 1)
    lo, hi = V.min(axis=0), V.max(axis=0)
    centre, diag = 0.5 * (lo + hi), float(np.linalg.norm(hi - lo))
    cam = look_at(centre + 1.3 * diag * _view_direction(up), centre, upv)
    tris, owner = surface_of(F)
    d = cam.R @ [0.0, 0.0, 1.0]
    out: dict = {"mesh": path.name, "faces": len(F)}
    t, hits = best(lambda: ray_hits(V, tris, cam.position, d))
    out["pick_s"] = t
    k = int(np.argmin(hits))
    p = cam.position + hits[k] * d
    t, g = best(lambda: ElementGeodesics(V, F))
    out["geodesics_setup_s"] = t
    r = cam.world_radius(20.0, p)
    t, patch = best(lambda: g.within_point(int(owner[k]), p, r))
    out["brush_20px_s"], out["brush_20px_faces"] = t, len(patch)
    box = ((W / 2 - 300, H / 2 - 200), (W / 2 + 300, H / 2 + 200))
    t, el = best(lambda: elements_in_region(cam, V, tris, owner, box=box))
    out["box_600x400_s"], out["box_faces"] = t, len(el)
    a = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    lasso = np.column_stack([W / 2 + 250 * np.cos(a), H / 2 + 180 * np.sin(a)])
    t, el = best(lambda: elements_in_region(cam, V, tris, owner, lasso=lasso))
    out["lasso_60_points_s"], out["lasso_faces"] = t, len(el)
    t, grown = best(lambda: g.within_set(patch, 0.02 * diag))
    out["grow_2pct_s"], out["grown_faces"] = t, len(grown)
    t, kept = best(lambda: g.shrink(grown, 0.01 * diag))
    out["shrink_1pct_s"], out["shrunk_faces"] = t, len(kept)
    t0 = time.perf_counter()
    n, off = symmetry_plane(V, F, "x")
    out["symmetry_plane_s"] = time.perf_counter() - t0
    out["symmetry_normal"] = [round(float(x), 4) for x in n]
    t, mirrored = best(lambda: mirror_elements(V, F, patch, n, off))
    out["mirror_s"] = t
    print(json.dumps({k: (round(v, 4) if isinstance(v, float) else v) for k, v in out.items()}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
