"""``lieshape bench interpolate-accuracy``: interpolation error against ground truth, per method (thesis ch. 5).

- Analytic: a bar, a cylinder and a tet bar twisted by theta and bent by beta (one end in place in both meshes);
  the in-between at t is the shape twisted by t theta (bent by t beta). Max vertex error over t in {0.25, 0.5, 0.75,
  -0.25, 1.25}, in % of the bounding-box diagonal.
- Real: the horse gallop (../shared/data/sumner/horse-gallop): frames k and k+2 interpolated at t = 0.5 against
  frame k+1, for every k; mean and max vertex error in % of the bbox diagonal.
"""

from __future__ import annotations

import time

import numpy as np

from .. import shapes
from ..io.data import data_dir
from ..meshes.methods import interpolation
from ..registry import MESH_INTERPOLATION, RECONSTRUCTION

TIMES = (0.25, 0.5, 0.75, -0.25, 1.25)
ANALYTIC = [
    ("cylinder", "twist", [np.pi / 2, np.pi, 1.5 * np.pi, 2 * np.pi, 3 * np.pi]),
    ("bar", "twist", [np.pi / 2, np.pi, 1.5 * np.pi, 2 * np.pi, 3 * np.pi]),
    ("tet_bar", "twist", [np.pi / 2, np.pi, 1.5 * np.pi, 2 * np.pi, 3 * np.pi]),
    ("cylinder", "bend", [np.pi / 2, np.pi, 1.5 * np.pi]),
    ("tet_bar", "bend", [np.pi / 2, np.pi, 1.5 * np.pi]),
]


def method_pairs(*pairs: tuple[str, str]) -> tuple[tuple[str, str], ...]:
    """(method, reconstruction) pairs, each name checked against its registry."""
    for method, rec in pairs:
        MESH_INTERPOLATION.check(method)
        RECONSTRUCTION.check(rec)
    return pairs


METHODS = method_pairs(
    ("linear", "poisson"),
    ("lie", "poisson"),
    ("lie-unwrap", "poisson"),
    ("lie-unwrap", "ls"),
    ("lie-winding", "poisson"),
)
SEGMENTED = method_pairs(("lie-segmented-thesis", "poisson"), ("lie-segmented", "poisson"))
BODIES = method_pairs(("lie-bodies", "poisson"))  # the gallop only


def analytic_errors(methods=METHODS) -> dict:
    out = {}
    for shape, kind, angles in ANALYTIC:
        V, F = getattr(shapes, shape)()
        deform = getattr(shapes, kind)
        diag = np.linalg.norm(V.max(0) - V.min(0))
        for a in angles:
            V1 = deform(V, a)
            for method, rec in methods:
                path = interpolation(V, V1, F, method, rec)
                err = max(np.linalg.norm(path(t) - deform(V, t * a), axis=1).max() for t in TIMES) / diag
                out[f"{shape}_{kind}_{a / np.pi:.2g}pi_{method}_{rec}_max_pct"] = round(100 * err, 4)
    return out


def gallop_errors(methods=METHODS + BODIES, step: int = 1) -> dict:
    from ..io.sequences import read_sequence

    folder = data_dir() / "sumner" / "horse-gallop"
    if not folder.is_dir():
        return {"gallop_skipped": f"{folder} not found"}
    _, frames, F = read_sequence(sorted(folder.glob("00*.obj")), progress=False)
    diag = np.linalg.norm(frames[0].max(0) - frames[0].min(0))
    out = {"gallop_pairs": len(range(0, len(frames) - 2, step))}
    for method, rec in methods:
        errs, t0 = [], time.perf_counter()
        for k in range(0, len(frames) - 2, step):
            mid = interpolation(frames[k], frames[k + 2], F, method, rec)(0.5)
            errs.append(np.linalg.norm(mid - frames[k + 1], axis=1) / diag)
        e = np.concatenate(errs)
        out[f"gallop_{method}_{rec}_mean_pct"] = round(100 * float(e.mean()), 4)
        out[f"gallop_{method}_{rec}_max_pct"] = round(100 * float(e.max()), 4)
        out[f"gallop_{method}_{rec}_seconds"] = round(time.perf_counter() - t0, 2)
    return out


def bench_interpolate_accuracy(n: int | None = None) -> dict:
    """All figures; ``n`` > 1 evaluates every n-th gallop pair only."""
    methods = METHODS + SEGMENTED
    return {**analytic_errors(methods), **gallop_errors(methods + BODIES, step=n or 1)}
