"""The primal active-set solver (lieshape.deform.bbw.primal): its start, its iteration limit, and the KKT check its
result passes before it is returned."""

from __future__ import annotations

import numpy as np
import pytest

import lieshape.deform.bbw as bbw
import lieshape.deform.bbw.primal as pmod
from _bbw import MESHES, three_patches
from lieshape.deform.bbw import bbw_dual
from lieshape.errors import LieshapeError


def test_primal_result_is_kkt_checked(monkeypatch):
    V, F = MESHES["bar"]()
    hs = three_patches(V, F)
    real = bbw.solve_primal

    def perturbed(*a, **kw):
        X, A = real(*a, **kw)
        X = X.copy()
        X[:, 0] += 1e-4
        X[:, 1] -= 1e-4  # rows still sum to one, but no longer stationary
        return X, A

    monkeypatch.setattr(bbw, "solve_primal", perturbed)
    with pytest.raises(LieshapeError, match="KKT"):
        bbw_dual(V, F, hs, solver="primal-active-set")


def test_primal_gives_up_after_max_iter(monkeypatch):
    V, F = MESHES["bar"]()
    monkeypatch.setattr(pmod, "MAX_ITER", 1)
    with pytest.raises(LieshapeError, match="did not converge"):
        bbw_dual(V, F, three_patches(V, F), solver="primal-active-set")


def test_primal_start_support_is_bounded():
    rng = np.random.default_rng(0)
    X0 = rng.random((50, 40)) * 0.02  # every entry positive: the support must still be thinned
    S = pmod.start_support(X0)
    assert S.sum() <= pmod.START_MEAN_SUPPORT * 50
    assert S[np.arange(50), X0.argmax(axis=1)].all()


def test_reduced_hessian_is_the_null_space_product():
    """The entry-by-entry assembly equals N^T blockdiag_j(Q_SjSj) N formed by scipy, on a random support."""
    import scipy.sparse as sp

    from _bbw import single_face_markers
    from lieshape.deform.bbw.problem import Problem

    V, F = MESHES["cylinder"]()
    P = Problem(V, F, single_face_markers(F, 7))
    rng = np.random.default_rng(3)
    S = rng.random(P.B.shape) < 0.4
    ref = rng.integers(0, 7, len(S))
    S[np.arange(len(S)), ref] = True
    H, g, N, cS, rows_e, cols_e = pmod.reduced_system(P.Qff, P.B, S, ref)
    starts = np.searchsorted(cols_e, np.arange(8))
    cuts = zip(starts[:-1], starts[1:], strict=True)
    KS = sp.block_diag([P.Qff[rows_e[a:b]][:, rows_e[a:b]] for a, b in cuts], format="csr")
    H_ref = N.T @ KS @ N
    assert abs(sp.tril(H_ref) - H).max() <= 1e-14 * abs(H_ref).max()
    assert sp.triu(H, 1).nnz == 0
    np.testing.assert_allclose(g, N.T @ (KS @ cS + P.B[rows_e, cols_e]), rtol=0, atol=1e-14 * np.abs(g).max())
