"""``lieshape bench deform``: setup and per-update times of the Deformer, next to one libigl ARAP iteration.

Cases: the 86k-face armadillo (../shared/data/meshes/armadillo-86k.obj) with 3 handles (both feet fixed, the head
turned 180 degrees about the vertical axis), and a 100k-face bar (bundled) with two end handles, the top twisted by
540 degrees. One thread (threadpoolctl, numba), and the update also at ``threads`` (``*_threads_*``). Setup is
listed in parts: weights, encoding + Poisson factorisation and the fused kernel's tables. ``update_ms`` is the
real-time path (``Deformer.update``), ``update_reference_ms`` the generic one it replaces
(``Deformer.update_reference``: per-element tangents, ``corners_at``, ``PoissonReconstructor``). Weights with 5
handles, on their own: ``five_handle_cases``.
"""

from __future__ import annotations

import time

import numpy as np

from .. import shapes
from ..registry import HANDLE_WEIGHTS
from .affine import _best_at, _best_of, _single_thread


def armadillo_case():
    from .scenarios import armadillo

    case = armadillo()
    return None if case is None else ("armadillo",) + case[1:]


def bar_case():
    from .scenarios import bar_twist

    return ("bar100k",) + bar_twist(540, segments=(500, 25, 25), cap=0.004)[1:]


def five_handle_cases():
    """Weights-only cases with 5 handles: the 102.5k bar with 5 cross-section rings (ends, z = 1, 2, 3) and with 5
    patches of 20 faces along one side (zero regions around each patch in every other weight: the hard case), and the
    86k armadillo with both feet, the head and both hands."""
    V, F = shapes.bar(segments=(500, 25, 25))
    C = V[F].mean(axis=1)
    z = C[:, 2]
    yield "bar100k_5rings", V, F, [np.flatnonzero(np.abs(z - c) < 0.004) for c in (0.002, 1.0, 2.0, 3.0, 3.998)]
    lo, hi = C.min(axis=0), C.max(axis=0)
    centres = [np.array([hi[0], (lo[1] + hi[1]) / 2, lo[2] + t * (hi[2] - lo[2])]) for t in (0.0, 0.25, 0.5, 0.75, 1.0)]
    yield "bar100k_5patches", V, F, [np.argsort(np.linalg.norm(C - c, axis=1))[:20] for c in centres]
    case = armadillo_case()
    if case is not None:
        _, V, F, (left, right, head), _ = case
        x = V[F].mean(axis=1)[:, 0]
        hands = [np.flatnonzero(x < np.quantile(x, 0.003)), np.flatnonzero(x > np.quantile(x, 0.997))]
        yield "armadillo_5handles", V, F, [left, right, head, *hands]


def bench_deform(n: int | None = None, weights: str = "bbw", threads: int = 1) -> dict:
    from ..deform.arap import ArapDeformer
    from ..deform.deformer import Deformer
    from ..deform.handles import handle_targets
    from ..deform.weights import bbw_dual, biharmonic_dual

    solve = bbw_dual if HANDLE_WEIGHTS.check(weights) == "bbw" else biharmonic_dual
    n = n or 10
    out: dict = {"updates_timed": n, "weights": weights}
    with _single_thread():
        for case in (armadillo_case(), bar_case()):
            if case is None:
                out["armadillo_skipped"] = "armadillo-86k.obj not found"
                continue
            name, V, F, handles, motions = case
            out[f"{name}_faces"] = len(F)
            t0 = time.perf_counter()
            W = solve(V, F, handles)
            out[f"{name}_setup_weights_s"] = time.perf_counter() - t0
            t0 = time.perf_counter()
            d = Deformer(V, F, handles, weights=W)
            out[f"{name}_setup_deformer_s"] = time.perf_counter() - t0
            d.update(motions)  # warm (numba cache load)
            one, many = _best_at(lambda d=d, m=motions: d.update(m), n, threads)
            out[f"{name}_update_ms"], out[f"{name}_update_threads_ms"] = 1e3 * one, 1e3 * many
            d.update_reference(motions)
            ref = 1e3 * _best_of(lambda d=d, m=motions: d.update_reference(m), 3)
            out[f"{name}_update_reference_ms"] = ref  # the generic path (corners_at + PoissonReconstructor)
            out[f"{name}_update_refined3_ms"] = 1e3 * _best_of(lambda d=d, m=motions: d.update(m, refine=3), 3)
            verts, P = handle_targets(V, F, handles, motions)
            t0 = time.perf_counter()
            arap = ArapDeformer(V, F, verts, iterations=1)
            out[f"{name}_arap_precompute_s"] = time.perf_counter() - t0
            out[f"{name}_arap_iteration_ms"] = 1e3 * _best_of(lambda a=arap, P=P: a.update(P), 3)
            out[f"{name}_update_vs_arap_iteration"] = out[f"{name}_arap_iteration_ms"] / out[f"{name}_update_ms"]
            out[f"{name}_update_threads_vs_arap_iteration"] = (
                out[f"{name}_arap_iteration_ms"] / out[f"{name}_update_threads_ms"]
            )
        for name, V, F, handles in five_handle_cases():  # the weights on their own
            t0 = time.perf_counter()
            solve(V, F, handles)
            out[f"{name}_weights_s"] = time.perf_counter() - t0
    return out
