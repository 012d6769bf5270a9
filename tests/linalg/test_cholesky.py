"""Sparse SPD solvers (lieshape.linalg.cholesky) against dense solves."""

import numpy as np
import pytest
import scipy.sparse as sp

from lieshape.errors import LieshapeError
from lieshape.linalg.cholesky import AmdCholesky, SparseSolver
from lieshape.meshes.dual_laplacian import dual_laplacian
from lieshape.shapes import bar


def _spd():
    V, F = bar(segments=(10, 3, 3))
    L, M = dual_laplacian(V, F)
    return (L @ sp.diags(1.0 / M.diagonal()) @ L + 1e-3 * sp.eye(L.shape[0])).tocsr()


@pytest.mark.parametrize("solver", [SparseSolver, AmdCholesky])
def test_solvers_match_dense(solver):
    K = _spd()
    B = np.random.default_rng(0).normal(size=(K.shape[0], 3))
    ref = np.linalg.solve(K.toarray(), B)
    s = solver(K)
    assert np.abs(s.solve(B) - ref).max() <= 1e-9 * np.abs(ref).max()
    assert np.abs(s.solve(B[:, 1]) - ref[:, 1]).max() <= 1e-9 * np.abs(ref).max()  # one right-hand side: (n,)
    assert s.solve(B[:, 1]).shape == (K.shape[0],)


def test_amd_cholesky_refuses_indefinite():
    with pytest.raises(LieshapeError, match="positive definite"):
        AmdCholesky(sp.csr_matrix(np.array([[1.0, 2.0], [2.0, 1.0]])))
