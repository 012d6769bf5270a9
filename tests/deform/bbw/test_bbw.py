"""Bounded biharmonic weights on the dual graph (lieshape.deform.bbw, thesis sec. 3.4): the optimum of the coupled
QP whichever solver finds it."""

from __future__ import annotations

import doctest

import numpy as np
import pytest

import lieshape.deform.bbw as bbw
from _bbw import MESHES, kkt_violation, patch, single_face_markers, three_patches
from lieshape.deform.bbw import bbw_dual, biharmonic_dual, biharmonic_energy
from lieshape.deform.bbw.dual import solve_active_set
from lieshape.deform.bbw.kkt import kkt_residuals
from lieshape.deform.bbw.primal import solve_primal
from lieshape.deform.bbw.problem import Problem, clean
from lieshape.linalg.cholesky import SparseSolver
from lieshape.shapes import bar, tet_bar


def test_doctests():
    assert doctest.testmod(bbw, raise_on_error=False).failed == 0


@pytest.mark.parametrize("solver", ["dual-active-set", "primal-active-set"])
@pytest.mark.parametrize("name", list(MESHES))
def test_bbw_constraints(name, solver):
    """The solver's own result, before the clean-up clips it, is a KKT point of the coupled QP (and the check can
    fail); the returned weights are that result, clipped by no more than rounding, with exact 0/1 handle rows."""
    V, F = MESHES[name]()
    hs = three_patches(V, F)
    P = Problem(V, F, hs)
    X0 = SparseSolver(P.Qff).solve(-P.B)
    assert X0.min() < -0.05  # the bounds are active: the solver has work to do
    X, A = solve_active_set(P.Qff, P.B) if solver == "dual-active-set" else solve_primal(P.Qff, P.B, X0)
    res = kkt_residuals(P.Qff, P.B, X, A)
    assert max(res.values()) < 1e-10, res
    assert (A > 0).sum() > 20  # bound multipliers in play
    Xp = X.copy()
    Xp[:, 0] += 1e-4
    Xp[:, 1] -= 1e-4  # rows still sum to one, but no longer stationary
    assert kkt_residuals(P.Qff, P.B, Xp, A)["stationarity"] > 1e-3
    W = bbw_dual(V, F, hs, solver=solver)
    assert W.shape == (len(F), 3) and W.dtype == np.float64
    assert np.array_equal(W[P.free], clean(X))  # the returned weights are this result ...
    assert np.abs(W[P.free] - X).max() < 1e-12  # ... which the clean-up barely moved
    for j, h in enumerate(hs):
        assert (W[h, j] == 1.0).all()
        assert (np.delete(W[h], j, axis=1) == 0.0).all()
    assert W.min() >= 0.0 and W.max() <= 1.0 and np.abs(W.sum(axis=1) - 1.0).max() < 1e-12  # the contract


@pytest.mark.parametrize("name", list(MESHES))
def test_bbw_is_optimal(name):
    """KKT of the coupled QP, and energy <= that of feasible candidates on segments from the optimum."""
    V, F = MESHES[name]()
    hs = three_patches(V, F)
    W = bbw_dual(V, F, hs)
    assert kkt_violation(V, F, hs, W) < 1e-6
    Wb = biharmonic_dual(V, F, hs)
    clipped = np.clip(Wb, 0, 1) / np.clip(Wb, 0, 1).sum(axis=1, keepdims=True)
    assert kkt_violation(V, F, hs, clipped) > 1e-2  # clip-and-renormalise is not the optimum: the check can fail

    def energy(W_):
        return biharmonic_energy(V, F, W_).sum()

    rng = np.random.default_rng(0)
    E0 = energy(W)
    assert energy(clipped) > E0
    rand = rng.random(W.shape) ** 4
    rand /= rand.sum(axis=1, keepdims=True)
    rand[np.concatenate(hs)] = W[np.concatenate(hs)]
    for cand in (clipped, rand, np.roll(W, 1, axis=0)):
        cand = cand.copy()
        cand[np.concatenate(hs)] = W[np.concatenate(hs)]
        for t in (1e-3, 1e-2, 0.1, 1.0):
            Wt = (1 - t) * W + t * cand  # feasible by convexity
            assert energy(Wt) >= E0 - 1e-12 * E0


@pytest.mark.parametrize("solver", ["clarabel", "osqp"])
@pytest.mark.parametrize("active", ["dual-active-set", "primal-active-set"])
def test_bbw_matches_generic_qp_solver(solver, active):
    """Both active-set solvers and a generic QP solver on the whole coupled QP agree (to the latter's accuracy)."""
    pytest.importorskip(solver)
    V, F = bar(segments=(24, 3, 3))  # 612 faces
    hs = three_patches(V, F)
    W = bbw_dual(V, F, hs, solver=active)
    assert biharmonic_dual(V, F, hs).min() < -0.01  # bounds active
    Wg = bbw_dual(V, F, hs, solver=solver)
    assert np.abs(W - Wg).max() < 1e-5
    E, Eg = biharmonic_energy(V, F, W).sum(), biharmonic_energy(V, F, Wg).sum()
    assert E <= Eg * (1 + 1e-9)  # the active-set optimum is no worse
    assert E == pytest.approx(Eg, rel=1e-6)


@pytest.mark.parametrize("name", list(MESHES))
def test_primal_and_dual_active_set_agree(name):
    V, F = MESHES[name]()
    hs = three_patches(V, F)
    Wd = bbw_dual(V, F, hs, solver="dual-active-set")
    Wp = bbw_dual(V, F, hs, solver="primal-active-set")
    assert np.abs(Wd - Wp).max() < 1e-8
    assert np.array_equal(bbw_dual(V, F, hs), Wd)  # few handles: "active-set" is the dual solver
    assert kkt_violation(V, F, hs, Wp) < 1e-6


def test_many_single_face_handles_match_clarabel():
    """Beyond _DUAL_MAX_HANDLES handles "active-set" runs the primal solver: still the coupled QP's optimum."""
    pytest.importorskip("clarabel")
    V, F = bar(segments=(12, 2, 2))  # 208 faces
    hs = single_face_markers(F, 16)
    assert len(hs) > bbw._DUAL_MAX_HANDLES
    Wb = biharmonic_dual(V, F, hs)
    assert Wb.min() < -0.05  # single-face handles overshoot a lot: the bounds matter
    W = bbw_dual(V, F, hs)
    Wg = bbw_dual(V, F, hs, solver="clarabel")
    assert np.abs(W - Wg).max() < 1e-5
    E, Eg = biharmonic_energy(V, F, W).sum(), biharmonic_energy(V, F, Wg).sum()
    assert E <= Eg * (1 + 1e-9)
    assert kkt_violation(V, F, hs, W) < 1e-6
    assert np.abs(bbw_dual(V, F, hs, solver="dual-active-set") - W).max() < 1e-8
    for j, h in enumerate(hs):
        assert W[h[0], j] == 1.0 and (np.delete(W[h[0]], j) == 0.0).all()
    assert W.min() >= 0.0 and np.abs(W.sum(axis=1) - 1.0).max() < 1e-12


def test_many_handles_on_tets():
    V, T = tet_bar(segments=(6, 2, 2))
    hs = single_face_markers(T, 16, seed=1)
    W = bbw_dual(V, T, hs, solver="primal-active-set")
    assert kkt_violation(V, T, hs, W) < 1e-6
    assert np.abs(bbw_dual(V, T, hs, solver="dual-active-set") - W).max() < 1e-8


def test_dual_hands_over_to_primal_when_working_set_grows(monkeypatch):
    V, F = MESHES["cylinder"]()
    hs = three_patches(V, F)
    W = bbw_dual(V, F, hs)
    calls = []
    real = bbw.solve_primal
    monkeypatch.setattr(bbw, "solve_primal", lambda *a, **kw: calls.append(1) or real(*a, **kw))
    monkeypatch.setattr(bbw, "_DUAL_MAX_ENTRIES", 3)
    assert np.abs(bbw_dual(V, F, hs) - W).max() < 1e-8
    assert calls  # the primal solver finished the job
    calls.clear()
    bbw_dual(V, F, hs, solver="dual-active-set")  # named explicitly: no cap, no hand-over
    assert not calls


def test_bbw_versus_biharmonic():
    V, F = MESHES["bar"]()
    hs = three_patches(V, F)
    W, Wb = bbw_dual(V, F, hs), biharmonic_dual(V, F, hs)
    assert Wb.min() < -0.01  # the unconstrained weights leave [0, 1] ...
    assert W.min() >= 0.0  # ... the bounded ones do not
    assert np.abs(Wb.sum(axis=1) - 1).max() < 1e-9  # partition of unity holds without being imposed
    for j, h in enumerate(hs):
        assert (Wb[h, j] == 1.0).all()
    E, Eb = biharmonic_energy(V, F, W).sum(), biharmonic_energy(V, F, Wb).sum()
    assert Eb < E  # the bounds cost energy: biharmonic is the minimiser without them
    # where the biharmonic weights are feasible already, both coincide
    V2, F2 = bar(segments=(12, 2, 2))
    z = V2[F2].mean(axis=1)[:, 2]
    ends = [np.flatnonzero(z < 0.01), np.flatnonzero(z > 3.99)]
    assert np.abs(bbw_dual(V2, F2, ends) - biharmonic_dual(V2, F2, ends)).max() < 1e-12


def test_bbw_monotone_along_bar():
    V, F = bar(segments=(16, 2, 2))
    z = V[F].mean(axis=1)[:, 2]
    C = V[F].mean(axis=1)
    hs = [patch(C, [0, 0, 0], 1), patch(C, [0, 0, 4], 1)]  # two single faces at the end centres
    W = bbw_dual(V, F, hs)
    side = (z > 0.01) & (z < 3.99)
    zs = np.round(z[side] * 4) / 4  # slices of one segment
    means = np.array([W[side, 0][zs == s].mean() for s in np.unique(zs)])
    assert (np.diff(means) < 0).all()  # w_1 decreases along z ...
    assert np.corrcoef(z, W[:, 0])[0, 1] < -0.95  # ... monotone-ish face by face
    assert np.allclose(W[:, 0] + W[:, 1], 1.0)


def test_k1_is_one():
    V, F = MESHES["bar"]()
    W = bbw_dual(V, F, [np.array([3, 4])])
    assert W.shape == (len(F), 1) and (W == 1.0).all()
    assert (biharmonic_dual(V, F, [np.array([3])]) == 1.0).all()


def test_tets():
    V, T = tet_bar(segments=(8, 2, 2))
    z = V[T].mean(axis=1)[:, 2]
    hs = [np.flatnonzero(z < 0.25), patch(V[T].mean(axis=1), [0.25, 0, 2], 3), np.flatnonzero(z > 3.75)]
    W = bbw_dual(V, T, hs)
    assert W.shape == (len(T), 3)
    assert W.min() >= 0 and np.abs(W.sum(axis=1) - 1).max() < 1e-12
    for j, h in enumerate(hs):
        assert (W[h, j] == 1).all()
    assert biharmonic_dual(V, T, hs).min() < 0  # the bounds are active here, so this exercised the QP
