"""``lieshape bench transfer``: setup and per-pose times of deformation transfer, Lie (ours) next to Sumner's.

Cases, one thread (threadpoolctl, numba), and per pose also at ``threads`` (``*_threads_ms_per_pose``):

- ``horse_camel``: the horse gallop (48 poses, 16.8k faces) onto the camel (43.8k faces, a different mesh) through
  Sumner's 107 markers (../shared/data/sumner). Setup parts: marker weights on both dual graphs (unconstrained
  biharmonic: the bounded QP with 107 markers is far too slow for our active-set solver), matching in weight space,
  and the transfer's own setup (factorisation). Per pose: the mean over the gallop.
- ``registered100k``: a 100k-face cylinder onto a registered, bulged copy of it (one connectivity, no markers), its
  poses twisted and bent.
"""

from __future__ import annotations

import time

import numpy as np

from .. import shapes
from ..io.data import data_dir
from ..registry import TRANSFER
from .affine import _single_thread, _threads

METHODS = TRANSFER.subset("lie", "sumner")


def _per_pose(tr, poses) -> float:
    tr(poses[0])  # warm (numba cache load)
    t0 = time.perf_counter()
    for P in poses:
        tr(P)
    return (time.perf_counter() - t0) / len(poses)


def _per_pose_at(tr, poses, threads: int, rounds: int = 2) -> tuple[float, float]:
    """``_per_pose`` at 1 thread and at ``threads``, interleaved, the best of ``rounds`` each."""
    one = many = np.inf
    for _ in range(rounds):
        with _threads(1):
            one = min(one, _per_pose(tr, poses))
        with _threads(threads):
            many = min(many, _per_pose(tr, poses))
    return one, many


def horse_camel_case():
    import warnings

    from ..io.meshes import read_mesh
    from ..io.sequences import read_sequence
    from ..transfer import read_markers

    root = data_dir() / "sumner"
    if not (root / "camel_ref.obj").is_file():
        return None
    VP0, FP = read_mesh(root / "horse-gallop" / "horse-gallop-rest.obj")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # 14 duplicate faces dropped
        VQ0, FQ = read_mesh(root / "camel_ref.obj", repair=True)
    paths, poses, _ = read_sequence(sorted((root / "horse-gallop").glob("0*.obj")), progress=False)
    return VP0, FP, VQ0, FQ, read_markers(root / "horse_camel.cons"), poses


def registered_case(n_faces: int):
    sectors = 100
    rings = max(int(round(n_faces / (2 * sectors))) - 1, 2)
    V, F = shapes.cylinder(length=4.0, radius=0.5, rings=rings, sectors=sectors)
    z = V[:, 2]
    Q = V * np.array([1.0, 1.0, 0.0])[None] * (1.0 + 0.3 * np.sin(1.5 * z))[:, None] + V * np.array([0, 0, 1.0])
    poses = [shapes.twist(shapes.bend(V, a), 2 * a) for a in np.linspace(0.2, 1.5, 5)]
    return V, F, Q, F, poses


def bench_transfer(n: int | None = None, threads: int = 1) -> dict:
    from ..deform.weights import biharmonic_dual
    from ..transfer import make_transfer, match_weights
    from ..transfer.correspondence import Correspondence

    out: dict = {}
    with _single_thread():
        case = horse_camel_case()
        if case is None:
            out["horse_camel_skipped"] = "../shared/data/sumner not found"
        else:
            VP0, FP, VQ0, FQ, markers, poses = case
            out["horse_camel_faces"] = f"{len(FP)} -> {len(FQ)}"
            out["horse_camel_poses"] = len(poses)
            fs, ft = markers.faces(VP0, FP, VQ0, FQ)
            t0 = time.perf_counter()
            WP = biharmonic_dual(VP0, FP, [np.array([f]) for f in fs])
            WQ = biharmonic_dual(VQ0, FQ, [np.array([f]) for f in ft])
            out["horse_camel_setup_weights_s"] = time.perf_counter() - t0
            t0 = time.perf_counter()
            corr = Correspondence(match_weights(WP, WQ, 1), fs, ft)
            out["horse_camel_setup_matching_s"] = time.perf_counter() - t0
            for method in METHODS:
                t0 = time.perf_counter()
                tr = make_transfer(method, VP0, FP, VQ0, FQ, correspondence=corr)
                out[f"horse_camel_{method}_setup_s"] = time.perf_counter() - t0
                one, many = _per_pose_at(tr, poses, threads)
                out[f"horse_camel_{method}_ms_per_pose"] = 1e3 * one
                out[f"horse_camel_{method}_threads_ms_per_pose"] = 1e3 * many
            sumner = out["horse_camel_sumner_ms_per_pose"]  # the peer at one thread
            out["horse_camel_sumner_vs_lie_per_pose"] = sumner / out["horse_camel_lie_ms_per_pose"]
            out["horse_camel_sumner_vs_lie_threads_per_pose"] = sumner / out["horse_camel_lie_threads_ms_per_pose"]
        V, F, Q, FQ, poses = registered_case(n or 100_000)
        out["registered_faces"] = len(F)
        for method in METHODS:
            t0 = time.perf_counter()
            tr = make_transfer(method, V, F, Q, FQ)
            out[f"registered_{method}_setup_s"] = time.perf_counter() - t0
            one, many = _per_pose_at(tr, poses, threads)
            out[f"registered_{method}_ms_per_pose"] = 1e3 * one
            out[f"registered_{method}_threads_ms_per_pose"] = 1e3 * many
    return out
