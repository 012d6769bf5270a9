"""``lieshape bench bbw [--handles N] [--mesh NAME]``: bounded biharmonic weights with many handles, ours next to
libigl's ``igl.bbw`` with the same handles in the same run.

Ours solves the coupled QP on the dual graph (:mod:`lieshape.deform.bbw`: bounds and the partition of unity, one
weight per element); libigl solves one bound-constrained QP per handle on the vertices (no partition of unity,
rows normalised afterwards), each by its own active set. Both get the same handles: ``N`` patches of the 10 faces
nearest to farthest-point samples of the face centroids (for libigl, those faces' vertices), or Sumner's 107
horse/camel markers (single faces; for libigl, the marker vertices). Meshes (../shared/data): ``dragon``
(20k faces, default), ``armadillo`` (86k faces), ``horse-camel`` (the horse's and the camel's weights, summed).

Figures: CPU seconds (``time.process_time``: fairer than wall time on a loaded machine) and wall seconds of both,
their ratio (libigl / ours, CPU), the 1-minute load average before the run, our result's KKT residuals
(:func:`lieshape.deform.bbw.kkt.kkt_residuals`, each <= ``KKT_TOL`` or the run raises) and its solver's iteration
count. libigl runs in a child process, stopped after ``PEER_LIMIT_S`` (its figure then reads as that limit, with
``peer_timed_out``).
"""

from __future__ import annotations

import os
import time

import numpy as np

from ..errors import LieshapeError

MESHES = ("dragon", "armadillo", "horse-camel")
PATCH_FACES = 10
PEER_LIMIT_S = 600.0


def patch_handles(V, F, k: int, size: int = PATCH_FACES) -> list[np.ndarray]:
    """k patches of the ``size`` faces nearest to farthest-point samples of the face centroids (from face 0)."""
    C = np.asarray(V, dtype=float)[np.asarray(F)].mean(axis=1)
    picks = [0]
    d = np.linalg.norm(C - C[0], axis=1)
    for _ in range(k - 1):
        picks.append(int(np.argmax(d)))
        d = np.minimum(d, np.linalg.norm(C - C[picks[-1]], axis=1))
    return [np.argsort(np.linalg.norm(C - C[i], axis=1), kind="stable")[:size] for i in picks]


def vertex_handles(F, handles) -> tuple[np.ndarray, np.ndarray]:
    """libigl's boundary conditions for face handles: each handle's vertices (b) with its one-hot row (bc)."""
    F = np.asarray(F)
    b = [np.unique(F[h]) for h in handles]
    bc = np.zeros((sum(len(v) for v in b), len(handles)))
    bc[np.arange(len(bc)), np.repeat(np.arange(len(handles)), [len(v) for v in b])] = 1.0
    return np.concatenate(b).astype(np.int64), bc


def cases(mesh: str, handles: int):
    """(name, V, F, face handles, vertex b, vertex bc) for each surface of the case (two for horse-camel)."""
    from ..io.data import data_dir
    from ..io.meshes import read_mesh

    if mesh not in MESHES:
        raise LieshapeError(f"unknown mesh {mesh!r}; choose one of {', '.join(MESHES)}")
    if mesh == "horse-camel":
        from .transfer import horse_camel_case

        case = horse_camel_case()
        if case is None:
            raise LieshapeError(f"{data_dir() / 'sumner'}: the horse/camel data is missing")
        VP, FP, VQ, FQ, markers, _ = case
        fs, ft = markers.faces(VP, FP, VQ, FQ)
        for name, V, F, faces, verts in (
            ("horse", VP, FP, fs, markers.pairs[:, 0]),
            ("camel", VQ, FQ, ft, markers.pairs[:, 1]),
        ):
            yield name, V, F, [np.array([f]) for f in faces], verts.astype(np.int64), np.eye(len(verts))
        return
    path = data_dir() / "meshes" / {"dragon": "dragon-20k.obj", "armadillo": "armadillo-86k.obj"}[mesh]
    if not path.is_file():
        raise LieshapeError(f"{path}: mesh not found")
    V, F = read_mesh(path)
    hs = patch_handles(V, F, handles)
    yield mesh, V, F, hs, *vertex_handles(F, hs)


def _peer(V, F, b, bc, queue) -> None:
    import igl

    c, t = time.process_time(), time.perf_counter()
    W = igl.bbw(np.asarray(V, dtype=np.float64), np.asarray(F, dtype=np.int64), b, bc)
    queue.put((time.process_time() - c, time.perf_counter() - t, W.shape))


def run_peer(V, F, b, bc, limit: float = PEER_LIMIT_S) -> tuple[float, float, bool]:
    """libigl's ``igl.bbw`` in a child process: (CPU s, wall s, timed out), stopped after ``limit`` seconds."""
    import multiprocessing as mp
    import queue

    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    p = ctx.Process(target=_peer, args=(V, F, b, bc, q))
    t = time.perf_counter()
    p.start()
    try:
        while time.perf_counter() - t < limit:
            try:
                cpu, wall, _ = q.get(timeout=1.0)
                return cpu, wall, False
            except queue.Empty:
                if not p.is_alive() and q.empty():
                    raise LieshapeError(f"libigl's bbw failed (exit code {p.exitcode})") from None
        return limit, time.perf_counter() - t, True
    finally:
        if p.is_alive():
            p.kill()
        p.join()


def bench_bbw(n: int | None = None, handles: int | None = None, mesh: str = "dragon", peer: bool = True) -> dict:
    """The figures of one case (see the module docstring); ``n`` is unused (the meshes are fixed)."""
    from ..deform.bbw import solve_stats
    from ..deform.bbw.kkt import kkt_residuals
    from ..deform.weights import bbw_dual

    k = handles or 12
    out: dict = {"mesh": mesh, "handles": 107 if mesh == "horse-camel" else k, "load_avg_1min": os.getloadavg()[0]}
    ours_cpu = ours_wall = peer_cpu = peer_wall = 0.0
    timed_out = False
    for name, V, F, hs, b, bc in cases(mesh, k):
        out[f"{name}_faces"] = len(F)
        out[f"{name}_vertices"] = len(V)
        c, t = time.process_time(), time.perf_counter()
        with solve_stats() as stats:
            bbw_dual(V, F, hs)
        ours_cpu += time.process_time() - c
        ours_wall += time.perf_counter() - t
        out[f"{name}_ours_cpu_s"] = time.process_time() - c
        out[f"{name}_ours_iterations"] = stats.get("iterations", 0)
        out[f"{name}_ours_solver"] = stats.get("solver", "")
        if "kkt" in stats:
            for key, value in kkt_residuals(*stats["kkt"]).items():
                out[f"{name}_kkt_{key.replace(' ', '_')}"] = value
        if peer:
            pc, pw, to = run_peer(V, F, b, bc)
            out[f"{name}_libigl_cpu_s"] = pc
            peer_cpu += pc
            peer_wall += pw
            timed_out |= to
    out["ours_cpu_s"], out["ours_wall_s"] = ours_cpu, ours_wall
    if peer:
        out["libigl_cpu_s"], out["libigl_wall_s"] = peer_cpu, peer_wall
        out["peer_timed_out"] = timed_out
        out["libigl_over_ours_cpu"] = peer_cpu / max(ours_cpu, 1e-12)
    return out
