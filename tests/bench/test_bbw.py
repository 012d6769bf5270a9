"""``lieshape bench bbw`` (lieshape.bench.bbw): the handles both solvers get, and the statistics it reports."""

from __future__ import annotations

import numpy as np

from _bbw import MESHES, single_face_markers
from lieshape.bench.bbw import patch_handles, vertex_handles
from lieshape.cli.main import main
from lieshape.deform.bbw import bbw_dual, solve_stats
from lieshape.deform.bbw.kkt import KKT_TOL, kkt_residuals


def test_patch_handles_are_disjoint_nearest_patches():
    V, F = MESHES["bar"]()
    hs = patch_handles(V, F, 4, size=3)
    assert [len(h) for h in hs] == [3] * 4
    assert len(np.unique(np.concatenate(hs))) == 12  # farthest-point samples: the patches do not overlap
    C = V[F].mean(axis=1)
    for h in hs:  # each patch: its sample's nearest faces
        d = np.linalg.norm(C - C[h[0]], axis=1)
        assert d[h].max() <= np.sort(d)[2] + 1e-12


def test_vertex_handles_are_the_patch_vertices_one_hot():
    V, F = MESHES["bar"]()
    hs = patch_handles(V, F, 3, size=2)
    b, bc = vertex_handles(F, hs)
    for j, h in enumerate(hs):
        vs = np.unique(F[h])
        rows = np.isin(b, vs)
        assert rows.sum() == len(vs)
        assert (bc[rows, j] == 1).all() and (bc[rows].sum(axis=1) == 1).all()


def test_solve_stats_hold_what_the_check_passed():
    V, F = MESHES["cylinder"]()
    hs = single_face_markers(F, 12)
    with solve_stats() as stats:
        W = bbw_dual(V, F, hs)
    assert stats["solver"] == "primal-active-set" and stats["iterations"] >= 1
    res = kkt_residuals(*stats["kkt"])
    assert max(res.values()) <= KKT_TOL
    Qff, B, X, A = stats["kkt"]
    assert X.shape == (len(F) - len(hs), len(hs)) and np.abs(W.sum(axis=1) - 1).max() < 1e-12


def test_handles_option_is_refused_by_other_benchmarks(capsys):
    assert main(["bench", "affine", "--handles", "8"]) == 2
    assert "bbw benchmark only" in capsys.readouterr().err


def test_peer_runs_libigl_in_a_child_process():
    from lieshape.bench.bbw import run_peer

    V, F = MESHES["bar"]()
    b, bc = vertex_handles(F, patch_handles(V, F, 2, size=2))
    cpu, wall, timed_out = run_peer(V, F, b, bc)
    assert not timed_out and 0.0 < cpu and 0.0 < wall
