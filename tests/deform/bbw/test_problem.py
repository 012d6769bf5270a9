"""The BBW QP (lieshape.deform.bbw.problem): the handles it accepts and the clean-up that refuses to hide a failed
solve."""

from __future__ import annotations

import os

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from _bbw import MESHES, kkt_violation, patch
from lieshape.deform.bbw import bbw_dual, biharmonic_dual
from lieshape.deform.bbw.problem import Problem, clean, row_error, tolerance
from lieshape.errors import LieshapeError
from lieshape.linalg.cholesky import SparseSolver
from lieshape.shapes import bar


def test_bad_handles():
    V, F = MESHES["bar"]()
    for hs in ([], [np.array([], dtype=int)], [np.array([0, 1]), np.array([1, 2])], [np.array([len(F)])]):
        with pytest.raises(LieshapeError):
            bbw_dual(V, F, hs)
    with pytest.raises(LieshapeError):
        bbw_dual(V, F, [np.array([0]), np.array([5])], solver="magic")
    # a second, disjoint copy of the bar has no handle: its weights are undetermined
    V2 = np.concatenate([V, V + [5.0, 0, 0]])
    F2 = np.concatenate([F, F + len(V)])
    with pytest.raises(LieshapeError, match="no handle"):
        bbw_dual(V2, F2, [np.array([0]), np.array([5])])


def test_cleanup_refuses_large_violations():
    X = np.array([[0.5, 0.5], [1.0 + 1e-3, -1e-3]])
    with pytest.raises(LieshapeError, match="violates"):
        clean(X)
    Y = clean(np.array([[0.5 + 1e-9, 0.5], [1.0, -1e-9]]))
    assert Y.min() == 0.0 and np.abs(Y.sum(axis=1) - 1).max() < 1e-15


def _rings(V, F, *zs, cap=0.004):
    z = V[F].mean(axis=1)[:, 2]
    return [np.flatnonzero(np.abs(z - c) < cap) for c in zs]


def _least_squares_reference(P):
    """The unconstrained optimum from the augmented system ``[[s I, A], [A^T, 0]]`` (SuperLU, s = sigma_min(A)):
    accurate to cond(A) eps, where the normal equations ``Qff = A^T A`` lose cond(A)^2 eps."""
    lmin = spla.eigsh(P.Qff, k=1, sigma=0, which="LM")[0][0]
    m, n = P.A.shape
    K = sp.bmat([[np.sqrt(lmin) * sp.eye(m), P.A], [P.A.T, None]], format="csc")
    rhs = np.vstack([-P.c, np.zeros((n, P.k))])
    return spla.splu(K, permc_spec="COLAMD", diag_pivot_thresh=1.0).solve(rhs)[m:]


def test_factored_energy_is_the_qp():
    V, F = MESHES["bar"]()
    P = Problem(V, F, _rings(V, F, 0.1, 3.9, cap=0.2))
    assert np.abs(P.A.T @ P.A - P.Qff).max() < 1e-14 and np.abs(P.A.T @ P.c - P.B).max() < 1e-14
    X = np.random.default_rng(0).random((len(P.free), P.k))
    assert np.abs(P.gradient(X) - (P.Qff @ X + P.B)).max() < 1e-12


def test_long_bar_is_solved_beyond_the_normal_equations_accuracy():
    """The failure at 410k / 1M faces (2 ring handles: "violates the weight constraints by 5.4e-06 > 1e-06"), on 8k
    faces: 1000 segments along the bar give Qff a condition of 2e11 as on the 1M-face bar, so the plain solve's rows
    sum to 1 only to ~1e-5 and the unbounded optimum, feasible, failed the clean-up. Refined through the factored
    energy it matches an independent solve that never forms Qff."""
    V, F = bar(segments=(1000, 1, 1))
    hs = _rings(V, F, 0.002, 3.998)
    P = Problem(V, F, hs)
    X0 = SparseSolver(P.Qff).solve(-P.B)
    assert row_error(X0) > 1e-6  # the mechanism: the normal equations' own accuracy
    ref = _least_squares_reference(P)
    assert row_error(ref) < 1e-10 and ref.min() > 0
    for solver in ("active-set", "primal-active-set"):
        W = bbw_dual(V, F, hs, solver=solver)
        assert np.abs(W[P.free] - ref).max() < 1e-9
    assert np.abs(biharmonic_dual(V, F, hs)[P.free] - ref).max() < 1e-9


def test_long_bar_with_active_bounds():
    """The same ill-conditioned bar with a side patch in the middle: the end weights reach 0 around it (active
    bounds). The primal solver, refined through the factored energy, reaches the optimum (KKT to 1e-7); the dual
    one, whose Green's functions are plain solves, agrees to their measured accuracy (its own tolerance)."""
    V, F = bar(segments=(1000, 1, 1))
    C = V[F].mean(axis=1)
    hs = [*_rings(V, F, 0.002, 3.998), patch(C, [0.25, 0, 2.0], 2)]
    P = Problem(V, F, hs)
    raw_tol = tolerance(row_error(SparseSolver(P.Qff).solve(-P.B)))
    assert raw_tol > 1e-6
    Wp = bbw_dual(V, F, hs, solver="primal-active-set")
    assert np.abs(bbw_dual(V, F, hs) - Wp).max() < 1e-12  # "active-set" picks the primal solver here
    assert (Wp[P.free] == 0).sum() > 1000
    assert kkt_violation(V, F, hs, Wp) < 1e-7
    Wd = bbw_dual(V, F, hs, solver="dual-active-set")
    assert np.abs(Wd - Wp).max() < raw_tol  # 4.5e-6


@pytest.mark.slow
@pytest.mark.skipif(os.environ.get("LIESHAPE_LARGE") != "1", reason="410k faces (~35 s, 2.2 GB): LIESHAPE_LARGE=1")
def test_bar_410k_two_rings():
    """The size where it failed (410k faces, 2 ring handles: "violates the weight constraints by 5.4e-06"): the
    weights are the unbounded optimum, stationary through the factored energy, within the bounds, rows summing to
    1; the weight of the bottom ring falls from 1 to 0 along the bar."""
    V, F = bar(segments=(1000, 50, 50))
    hs = _rings(V, F, 0.002, 3.998)
    W = bbw_dual(V, F, hs)
    assert W.min() >= 0 and np.abs(W.sum(axis=1) - 1).max() < 1e-14
    P = Problem(V, F, hs)
    assert np.abs(P.gradient(W[P.free])).max() < 1e-9 * np.abs(P.B).max()
    z = V[F].mean(axis=1)[:, 2]
    means = [W[(z >= a) & (z < a + 0.5), 0].mean() for a in np.arange(0, 4, 0.5)]
    assert means[0] > 0.9 and means[-1] < 0.1 and np.all(np.diff(means) < 0)
