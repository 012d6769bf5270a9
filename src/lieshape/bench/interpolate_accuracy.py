"""``lieshape bench interpolate-accuracy``: interpolation error against ground truth, per method (thesis ch. 5).

- Analytic: a bar, a cylinder and a tet bar twisted by theta and bent by beta (one end in place in both meshes);
  the in-between at t is the shape twisted by t theta (bent by t beta). Max vertex error over t in {0.25, 0.5, 0.75,
  -0.25, 1.25}, in % of the bounding-box diagonal.
- Real: the horse gallop (../shared/data/sumner/horse-gallop): frames k and k+2 interpolated at t = 0.5 against
  frame k+1, for every k; mean and max vertex error in % of the bbox diagonal.
- Gaps: the gallop and the simulated collapse (``shapes.collapse``: a balloon of 20480 faces falling and losing its
  air, 53 frames, cached on disk after the first run), frames k and k + g interpolated at t = j / g against frame
  k + j (j = 1 .. g - 1) for g in ``GAPS``, every k; mean and max vertex error in % of the first frame's diagonal.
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
    ("lie-adaptive", "poisson"),
)
SEGMENTED = method_pairs(("lie-segmented-thesis", "poisson"), ("lie-segmented", "poisson"))
BODIES = method_pairs(("lie-bodies", "poisson"))  # the gallop only
GAPS = (2, 4, 8, 16)
GAP_METHODS = method_pairs(
    ("linear", "poisson"), ("lie", "poisson"), ("lie-winding", "poisson"), ("lie-adaptive", "poisson")
)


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


def gallop_frames():
    """The gallop's frames and faces, or None where the shared data is not there."""
    from ..io.sequences import read_sequence

    folder = data_dir() / "sumner" / "horse-gallop"
    if not folder.is_dir():
        return None
    _, frames, F = read_sequence(sorted(folder.glob("00*.obj")), progress=False)
    return np.asarray(frames), F


def gap_errors(name: str, frames: np.ndarray, F: np.ndarray, methods=GAP_METHODS, gaps=GAPS, step: int = 1) -> dict:
    """Per gap g and method: frames k, k + g (every ``step``-th k) in-betweened at t = j / g against frame k + j;
    mean and max vertex error in % of the first frame's bbox diagonal."""
    diag = np.linalg.norm(np.ptp(frames[0], axis=0))
    out: dict = {}
    for gap in gaps:
        starts = range(0, len(frames) - gap, step)
        out[f"{name}_gap{gap}_pairs"] = len(starts)
        for method, rec in methods:
            errs = []
            for k in starts:
                path = interpolation(frames[k], frames[k + gap], F, method, rec)
                errs += [np.linalg.norm(path(j / gap) - frames[k + j], axis=1) / diag for j in range(1, gap)]
            e = np.concatenate(errs)
            out[f"{name}_gap{gap}_{method}_mean_pct"] = round(100 * float(e.mean()), 4)
            out[f"{name}_gap{gap}_{method}_max_pct"] = round(100 * float(e.max()), 4)
    return out


def sequence_gap_errors(methods=GAP_METHODS, gaps=GAPS, step: int = 1) -> dict:
    """``gap_errors`` on the gallop (when the shared data is there) and on the simulated collapse."""
    frames, F = shapes.collapse()
    out = {
        "collapse_frames": len(frames),
        "collapse_faces": len(F),
        **gap_errors("collapse", frames, F, methods, gaps, step),
    }
    gallop = gallop_frames()
    if gallop is None:
        return {**out, "gallop_gaps_skipped": "the shared gallop not found"}
    return {**out, **gap_errors("gallop", *gallop, methods, gaps, step)}


def gallop_errors(methods=METHODS + BODIES, step: int = 1) -> dict:
    gallop = gallop_frames()
    if gallop is None:
        return {"gallop_skipped": f"{data_dir() / 'sumner' / 'horse-gallop'} not found"}
    frames, F = gallop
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
    """All figures; ``n`` > 1 evaluates every n-th pair of the real sequences only."""
    methods = METHODS + SEGMENTED
    return {
        **analytic_errors(methods),
        **gallop_errors(methods + BODIES, step=n or 1),
        **sequence_gap_errors(step=n or 1),
    }
