"""GreenFunctions: entries of K^-1 from the LDL^T factor's elimination-tree paths, against dense inverses; the dense
lower-triangle kernels on their Gram matrices."""

import numpy as np
import pytest
import scipy.sparse as sp

from _linalg import biharmonic_matrix
from lieshape.linalg.dense import lower_symmetric_product, submatrix
from lieshape.linalg.green import GreenFunctions


def test_rows_match_dense_inverse_and_grow_incrementally():
    K = biharmonic_matrix()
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
    K = biharmonic_matrix()
    Kinv = np.linalg.inv(K.toarray())
    g = GreenFunctions(K, max_held=50)
    a, b = np.arange(0, 40), np.arange(30, 75)
    g.rows(a)
    G = g.rows(b)  # 40 held + 35 new > 50: only the requested ones are kept
    assert set(g.ids.tolist()) == set(b.tolist())
    assert np.abs(G - Kinv[np.ix_(b, b)]).max() <= 1e-9 * np.abs(Kinv).max()


def test_forest_and_edge_cases():
    """Two disconnected blocks (an elimination forest): zero Green's functions across them; tiny and empty requests."""
    K1, K2 = biharmonic_matrix((6, 2, 2)), biharmonic_matrix((5, 2, 2))
    K = sp.block_diag([K1, K2], format="csr")
    Kinv = np.linalg.inv(K.toarray())
    g = GreenFunctions(K)
    E = np.array([0, 3, K1.shape[0] + 1, K1.shape[0] + 7, 5])
    assert np.abs(g.rows(E) - Kinv[np.ix_(E, E)]).max() <= 1e-9 * np.abs(Kinv).max()
    assert g.rows(np.zeros(0, dtype=np.int64)).shape == (0, 0)
    one = GreenFunctions(sp.csr_matrix(np.array([[4.0]])))
    assert one.rows(np.array([0, 0])) == pytest.approx(np.full((2, 2), 0.25))
    assert one.solve(np.array([2.0])) == pytest.approx([0.5])


def test_lower_triangle_gram_and_its_product():
    """rows(E, lower=True) is the lower triangle of rows(E); the symmetric product reads nothing else."""
    K = biharmonic_matrix()
    g = GreenFunctions(K)
    E = np.sort(np.random.default_rng(3).choice(K.shape[0], 70, replace=False))
    G = g.rows(E)
    Gl = g.rows(E, lower=True)
    assert np.array_equal(Gl, np.tril(G))
    VT = np.random.default_rng(4).normal(size=(5, len(E)))
    out = np.empty_like(VT)
    lower_symmetric_product(Gl, VT, out)
    assert np.abs(out - VT @ G).max() <= 1e-12 * np.abs(VT @ G).max()
    q = np.array([2, 5, 6, 30])  # ascending: the lower triangle of a block of a lower-only matrix
    assert np.array_equal(submatrix(Gl, q, 2.0, True), np.tril(2.0 * G[np.ix_(q, q)]))
