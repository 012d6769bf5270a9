"""The dual active-set solver (lieshape.deform.bbw.dual): its working-set system, its preconditioner's factors and
its tolerances change the path to the optimum, not the optimum."""

from __future__ import annotations

import numpy as np
import pytest

import lieshape.deform.bbw.dual as dual
from _bbw import MESHES, patch, three_patches
from lieshape.deform.bbw import bbw_dual
from lieshape.deform.bbw.kkt import check_kkt
from lieshape.deform.bbw.problem import Problem
from lieshape.linalg.green import GreenFunctions
from lieshape.shapes import bar


def test_active_set_with_tiny_green_cache(monkeypatch):
    """Evicting Green's functions and adding one entry at a time changes the path, not the optimum."""
    V, F = MESHES["cylinder"]()
    hs = three_patches(V, F)
    W = bbw_dual(V, F, hs)
    monkeypatch.setattr(dual, "_GREEN_CACHE", 8)
    monkeypatch.setattr(dual, "_MAX_ADD", 1)
    assert np.abs(bbw_dual(V, F, hs) - W).max() < 1e-9


def test_working_set_system_by_cg_matches_the_dense_solve(monkeypatch):
    """The preconditioned CG of the dual working-set system gives the dense Cholesky's multipliers."""
    V, F = MESHES["cylinder"]()
    P = Problem(V, F, three_patches(V, F))
    X, A = dual.solve_active_set(P.Qff, P.B)
    Fi, Fj = np.nonzero(A.T > 0)[::-1]  # the final working set, sorted by column
    assert len(Fi) > 50 and len(np.unique(Fj)) > 1
    green = GreenFunctions(P.Qff)
    X0 = green.solve(-P.B)
    r = -X0[Fi, Fj]
    a_cg = dual._working_set_multipliers(green, Fi, Fj, r, P.k)
    K = green.rows(Fi) * ((Fj[:, None] == Fj[None, :]) - 1.0 / P.k)
    a_ref = np.linalg.solve(K, r)
    assert np.abs(a_cg - a_ref).max() <= 1e-8 * np.abs(a_ref).max()
    monkeypatch.setattr(dual, "_CG_MAX_ITER", 0)  # CG "stalls": the dense fallback
    assert np.abs(dual._working_set_multipliers(green, Fi, Fj, r, P.k) - a_ref).max() <= 1e-8 * np.abs(a_ref).max()


def test_dual_active_set_with_dense_solves_reaches_the_same_optimum(monkeypatch):
    V, F = MESHES["cylinder"]()
    hs = three_patches(V, F)
    W = bbw_dual(V, F, hs, solver="dual-active-set")
    monkeypatch.setattr(dual, "_CG_MAX_ITER", 0)
    monkeypatch.setattr(dual, "_CG_TOL_LOOSE", 1e-13)
    assert np.abs(bbw_dual(V, F, hs, solver="dual-active-set") - W).max() < 1e-9


def test_dual_active_set_rows_sum_to_one_beyond_the_solves_accuracy():
    """The solves' rows sum to 1 only to the conditioning of Q_ff (1e-9 here, 1.3e-7 on a 100k-face bar, which failed
    the KKT check with two patch handles); the dual solver's X sums to 1 to rounding."""
    V, F = bar(segments=(60, 6, 6))
    C = V[F].mean(axis=1)
    hi = C.max(axis=0)
    P = Problem(V, F, [patch(C, [hi[0], 0.5, 0.0], 3), patch(C, [hi[0], 0.5, 1.0], 3)])
    X0 = GreenFunctions(P.Qff).solve(-P.B)
    assert np.abs(X0.sum(axis=1) - 1).max() > 1e-11  # what the solves give
    X, A = dual.solve_active_set(P.Qff, P.B)
    assert (A > 0).sum() > 20
    assert np.abs(X.sum(axis=1) - 1).max() < 1e-13
    check_kkt(P.Qff, P.B, X, A)


@pytest.mark.parametrize("refactor", [10.0, 0.0])
def test_column_factors_follow_the_working_set(monkeypatch, refactor):
    """The preconditioner's per-column Cholesky factors, updated (entries deleted by rank-1 updates, appended by a
    Schur complement) or refactored as the working set changes, factor (1 - 1/k) G_{W_j W_j} in their own order."""
    monkeypatch.setattr(dual, "_REFACTOR", refactor)  # 10: always updated in place; 0: always afresh
    V, F = MESHES["bar"]()
    P = Problem(V, F, three_patches(V, F))
    g = GreenFunctions(P.Qff)
    Ginv = np.linalg.inv(P.Qff.toarray())
    n, k = P.Qff.shape[0], P.k
    rng = np.random.default_rng(5)
    cf = dual._ColumnFactors(k)
    W = set()
    for it in range(5):
        W = {w for w in W if rng.random() > 0.15}  # some leave ...
        while len(W) < 30 + 8 * it:  # ... and more join
            W.add((int(rng.integers(n)), int(rng.integers(k))))
        Fi, Fj = np.array(sorted(W, key=lambda w: (w[1], w[0]))).T
        E = np.unique(Fi)
        blocks = cf.factors(g.rows(E, lower=True), E, Fi, Fj)
        assert sum(e - s for s, e, _, _ in blocks) == len(Fi)
        for s, e, order, U in blocks:
            ids = Fi[s:e][order]
            assert sorted(ids) == sorted(Fi[s:e])
            B = (1 - 1 / k) * Ginv[np.ix_(ids, ids)]
            R = np.triu(U)
            assert np.abs(R.T @ R - B).max() <= 1e-10 * np.abs(B).max()
