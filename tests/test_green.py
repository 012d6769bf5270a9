"""GreenFunctions: entries of K^-1 from the LDL^T factor's elimination-tree paths, against dense inverses."""

import numpy as np
import pytest
import scipy.sparse as sp

import lieshape.linalg.green as gm
from lieshape.errors import LieshapeError
from lieshape.linalg.green import GreenFunctions
from lieshape.meshes.dual_laplacian import dual_laplacian
from lieshape.shapes import bar


def _biharmonic(segments=(12, 3, 3)):
    V, F = bar(segments=segments)
    L, M = dual_laplacian(V, F)
    Q = (L @ sp.diags(1.0 / M.diagonal()) @ L).tocsr()
    free = np.arange(5, Q.shape[0])  # pin a few elements: Q restricted is positive definite
    return Q[free][:, free].tocsr()


def test_rows_match_dense_inverse_and_grow_incrementally():
    K = _biharmonic()
    Kinv = np.linalg.inv(K.toarray())
    g = GreenFunctions(K)
    rng = np.random.default_rng(0)
    E1 = rng.choice(K.shape[0], 40, replace=False)
    E2 = np.concatenate([E1[:10], rng.choice(K.shape[0], 60, replace=False)])  # overlaps the first request
    scale = np.abs(Kinv).max()
    for E in (E1, E2, np.concatenate([E2, E2[:7]]), np.concatenate([E1, E2[-5:]])):  # repeats; E1 comes back
        G = g.rows(E)
        assert G.shape == (len(E), len(E))
        assert np.abs(G - Kinv[np.ix_(E, E)]).max() <= 1e-9 * scale
    assert len(g.ids) == len(np.unique(np.concatenate([E1, E2])))  # nothing computed twice


def test_max_held_forgets_old_elements_but_stays_exact():
    K = _biharmonic()
    Kinv = np.linalg.inv(K.toarray())
    g = GreenFunctions(K, max_held=50)
    a, b = np.arange(0, 40), np.arange(30, 75)
    g.rows(a)
    G = g.rows(b)  # 40 held + 35 new > 50: only the requested ones are kept
    assert set(g.ids.tolist()) == set(b.tolist())
    assert np.abs(G - Kinv[np.ix_(b, b)]).max() <= 1e-9 * np.abs(Kinv).max()


def test_solve_matches_scipy():
    K = _biharmonic()
    rng = np.random.default_rng(1)
    B = rng.normal(size=(K.shape[0], 3))
    g = GreenFunctions(K)
    sn = g._sn  # supernodes: panels of both kinds (BLAS and loops) occur here, so both are checked
    blas = np.diff(sn[1]) * np.diff(sn[0]) >= gm._MIN_BLAS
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
    K = _biharmonic()
    p = None if order == "amd" else np.arange(K.shape[0])[::-1].copy()
    L, d, perm = gm._ldl(K, perm=p)
    if p is not None:
        assert np.array_equal(perm, p)
    U = sp.tril(L, -1) + sp.eye(K.shape[0])
    ref = K[perm][:, perm].toarray()
    assert np.abs((U @ sp.diags(d) @ U.T).toarray() - ref).max() <= 1e-10 * np.abs(ref).max()


def test_indefinite_matrix_is_refused():
    K = sp.csr_matrix(np.array([[1.0, 2.0], [2.0, 1.0]]))
    with pytest.raises(LieshapeError, match="positive definite"):
        GreenFunctions(K)


def test_forest_and_edge_cases():
    """Two disconnected blocks (an elimination forest): zero Green's functions across them; tiny and empty requests."""
    K1, K2 = _biharmonic((6, 2, 2)), _biharmonic((5, 2, 2))
    K = sp.block_diag([K1, K2], format="csr")
    Kinv = np.linalg.inv(K.toarray())
    g = GreenFunctions(K)
    E = np.array([0, 3, K1.shape[0] + 1, K1.shape[0] + 7, 5])
    assert np.abs(g.rows(E) - Kinv[np.ix_(E, E)]).max() <= 1e-9 * np.abs(Kinv).max()
    assert g.rows(np.zeros(0, dtype=np.int64)).shape == (0, 0)
    one = GreenFunctions(sp.csr_matrix(np.array([[4.0]])))
    assert one.rows(np.array([0, 0])) == pytest.approx(np.full((2, 2), 0.25))
    assert one.solve(np.array([2.0])) == pytest.approx([0.5])


def test_dense_top_block_by_blas_matches(monkeypatch):
    """The dense top block of the factor (solved by one triangular BLAS call per batch) changes nothing."""
    K = _biharmonic()
    Kinv = np.linalg.inv(K.toarray())
    E = np.random.default_rng(3).choice(K.shape[0], 50, replace=False)
    monkeypatch.setattr(gm, "_MIN_TOP", 1)
    g = GreenFunctions(K)
    assert 1 <= K.shape[0] - g._j0 < K.shape[0]  # a top block, and columns below it
    assert np.abs(g.rows(E) - Kinv[np.ix_(E, E)]).max() <= 1e-9 * np.abs(Kinv).max()
    monkeypatch.setattr(gm, "_MIN_TOP", 10**9)
    g = GreenFunctions(K)
    assert g._j0 == K.shape[0]
    assert np.abs(g.rows(E) - Kinv[np.ix_(E, E)]).max() <= 1e-9 * np.abs(Kinv).max()


def test_lower_triangle_gram_and_its_product():
    """rows(E, lower=True) is the lower triangle of rows(E); the symmetric product reads nothing else."""
    K = _biharmonic()
    g = GreenFunctions(K)
    E = np.sort(np.random.default_rng(3).choice(K.shape[0], 70, replace=False))
    G = g.rows(E)
    Gl = g.rows(E, lower=True)
    assert np.array_equal(Gl, np.tril(G))
    VT = np.random.default_rng(4).normal(size=(5, len(E)))
    out = np.empty_like(VT)
    gm.lower_symmetric_product(Gl, VT, out)
    assert np.abs(out - VT @ G).max() <= 1e-12 * np.abs(VT @ G).max()
    q = np.array([2, 5, 6, 30])  # ascending: the lower triangle of a block of a lower-only matrix
    assert np.array_equal(gm.submatrix(Gl, q, 2.0, True), np.tril(2.0 * G[np.ix_(q, q)]))
