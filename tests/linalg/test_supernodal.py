"""The supernodal LDL^T factor (lieshape.linalg.supernodal): its order, its solves and its dense top block."""

import numpy as np
import pytest
import scipy.sparse as sp

import lieshape.linalg.supernodal as sn_mod
from _linalg import biharmonic_matrix
from lieshape.errors import LieshapeError
from lieshape.linalg.green import GreenFunctions
from lieshape.linalg.supernodal import SupernodalLDL


def test_solve_matches_scipy():
    K = biharmonic_matrix()
    rng = np.random.default_rng(1)
    B = rng.normal(size=(K.shape[0], 3))
    g = SupernodalLDL(K)
    sn = g.sn  # supernodes: panels of both kinds (BLAS and loops) occur here, so both are checked
    blas = np.diff(sn[1]) * np.diff(sn[0]) >= sn_mod._MIN_BLAS
    assert blas.any() and (~blas & (np.diff(sn[1]) > 0)).any()
    X = g.solve(B)
    ref = np.linalg.solve(K.toarray(), B)
    assert np.abs(X - ref).max() <= 1e-8 * np.abs(ref).max()
    assert np.allclose(g.solve(B[:, 0]), X[:, 0])
    rows = np.array([40, 3, 17, 90])  # a right-hand side on a few rows only
    Bs = np.zeros_like(B)
    Bs[rows] = B[rows]
    assert np.abs(g.solve_rows(rows, B[rows]) - np.linalg.solve(K.toarray(), Bs)).max() <= 1e-8 * np.abs(ref).max()


@pytest.mark.parametrize("order", ["amd", "reversed"])
def test_ldl_factors_in_the_order_it_returns(order):
    """K[perm][:, perm] = (I + S) D (I + S)^T for the returned perm, also for a perm that fills more than AMD
    (CHOLMOD, left to itself, factors in its own AMD order then, and the given perm is silently wrong)."""
    K = biharmonic_matrix()
    p = None if order == "amd" else np.arange(K.shape[0])[::-1].copy()
    L, d, perm = sn_mod._ldl(K, perm=p)
    if p is not None:
        assert np.array_equal(perm, p)
    U = sp.tril(L, -1) + sp.eye(K.shape[0])
    ref = K[perm][:, perm].toarray()
    assert np.abs((U @ sp.diags(d) @ U.T).toarray() - ref).max() <= 1e-10 * np.abs(ref).max()


def test_indefinite_matrix_is_refused():
    K = sp.csr_matrix(np.array([[1.0, 2.0], [2.0, 1.0]]))
    with pytest.raises(LieshapeError, match="positive definite"):
        GreenFunctions(K)


def test_dense_top_block_by_blas_matches(monkeypatch):
    """The dense top block of the factor (solved by one triangular BLAS call per batch) changes nothing."""
    K = biharmonic_matrix()
    Kinv = np.linalg.inv(K.toarray())
    E = np.random.default_rng(3).choice(K.shape[0], 50, replace=False)
    monkeypatch.setattr(sn_mod, "_MIN_TOP", 1)
    g = GreenFunctions(K)
    assert 1 <= K.shape[0] - g.factor.j0 < K.shape[0]  # a top block, and columns below it
    assert np.abs(g.rows(E) - Kinv[np.ix_(E, E)]).max() <= 1e-9 * np.abs(Kinv).max()
    monkeypatch.setattr(sn_mod, "_MIN_TOP", 10**9)
    g = GreenFunctions(K)
    assert g.factor.j0 == K.shape[0]
    assert np.abs(g.rows(E) - Kinv[np.ix_(E, E)]).max() <= 1e-9 * np.abs(Kinv).max()
