"""Sparse SPD factorisation, factored once and solved many times.

:class:`SparseSolver` is for a matrix solved many times (the Poisson reconstructions and deformation transfer,
solved every frame): cholespy (nested dissection, fast solves) when installed, else SuperLU with COLAMD, several
times slower to solve; SuperLU's MMD_AT_PLUS_A order is not an option, it fills far more at mesh sizes.
:class:`AmdCholesky` is for a matrix solved only once or twice (the primal BBW solver's reduced Hessian, refactored
every iteration): CHOLMOD's supernodal Cholesky in AMD order factors such denser matrices faster than cholespy's
nested dissection. :func:`cholmod_factor` is the CHOLMOD call both it and :mod:`lieshape.linalg.supernodal` use.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..errors import LieshapeError, NumericalError


class SparseSolver:
    """Factor K (n x n, symmetric positive definite) once (cholespy); ``solve(B)`` for B (n,) or (n, r).

    Picklable, so that setup objects holding one (reconstructions, transfers, deformers) can be sent to other
    processes (Dask workers, multiprocessing): cholespy's factor cannot be pickled, so the state keeps K's triplets
    and drops the factor, which is rebuilt on the first solve after unpickling (one factorisation, the cost of the
    original one; the solves give the same numbers, the factorisation being deterministic)."""

    def __init__(self, K: sp.spmatrix):
        K = sp.coo_matrix(K)
        self.n = K.shape[0]
        self._K = (K.row.astype(np.int32), K.col.astype(np.int32), K.data.astype(np.float64))
        self._chol = self._factor()

    def _factor(self):
        from cholespy import CholeskySolverD, MatrixType

        return CholeskySolverD(self.n, *self._K, MatrixType.COO)

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_chol"] = None
        return state

    @property
    def factor(self):
        """cholespy's factor, built here on first use after unpickling."""
        if self._chol is None:
            self._chol = self._factor()
        return self._chol

    def solve(self, B: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """K^-1 B. ``out`` (n, r), C-contiguous float64 and distinct from B, receives it without a new array when
        B is (n, r) C-contiguous float64 too (a per-frame solve allocates nothing)."""
        B = np.asarray(B, dtype=np.float64)
        if out is not None and B.ndim == 2 and B.flags.c_contiguous:
            self.factor.solve(B, out)
            return out
        b = np.ascontiguousarray(B if B.ndim == 2 else B[:, None])
        x = np.zeros_like(b)
        self.factor.solve(b, x)
        x = x if B.ndim == 2 else x[:, 0]
        if out is not None:
            out[...] = x
            return out
        return x


def _cvxopt():
    try:
        import cvxopt
        import cvxopt.amd
        import cvxopt.cholmod
    except ImportError:  # pragma: no cover - cvxopt is a dependency
        raise LieshapeError("sparse Cholesky in AMD order needs cvxopt (pip install cvxopt)") from None
    return cvxopt


def _lower(K: sp.spmatrix, cvxopt):
    """K's lower triangle as cvxopt takes it fastest: column-sorted triplets of that triangle alone."""
    L = sp.tril(K, format="csc")
    L.sort_indices()
    T = L.tocoo()  # column-major, rows sorted
    return cvxopt.spmatrix(
        cvxopt.matrix(np.asarray(T.data, dtype=np.float64)),
        cvxopt.matrix(np.asarray(T.row, dtype=np.int64)),
        cvxopt.matrix(np.asarray(T.col, dtype=np.int64)),
        T.shape,
    )


def amd_order(K: sp.spmatrix) -> np.ndarray:
    """The AMD order (int64) of symmetric K's pattern (cvxopt's AMD, the one :func:`cholmod_factor` uses)."""
    cvxopt = _cvxopt()
    return np.asarray(cvxopt.amd.order(_lower(K, cvxopt)), dtype=np.int64).ravel()


def cholmod_factor(K: sp.spmatrix, perm=None, *, postorder: bool = True):
    """CHOLMOD's supernodal Cholesky (cvxopt) of symmetric positive definite K in the order ``perm`` (AMD's when
    None), used exactly as given: by default CHOLMOD also tries its own AMD and keeps whichever fills less, which
    silently breaks perm (a given order that fills more than AMD comes back factored in AMD's). ``postorder=False``
    keeps perm's column order in the factor. Returns (the factor, perm, cvxopt).

    CHOLMOD reads K's lower triangle; it is handed over as column-sorted triplets of that triangle alone (cvxopt
    takes those in several times faster than unsorted triplets of both triangles)."""
    cvxopt = _cvxopt()
    A = _lower(K, cvxopt)
    saved = dict(cvxopt.cholmod.options)
    cvxopt.cholmod.options.update({"supernodal": 2, "postorder": postorder, "nmethods": 1})
    try:
        if perm is None:
            perm = np.asarray(cvxopt.amd.order(A), dtype=np.int64).ravel()
        perm = np.asarray(perm, dtype="l")  # the C long buffer cvxopt.matrix takes
        F = cvxopt.cholmod.symbolic(A, p=cvxopt.matrix(perm))
        cvxopt.cholmod.numeric(A, F)
    except ArithmeticError:
        raise NumericalError("sparse Cholesky (CHOLMOD): the matrix is not positive definite") from None
    finally:
        cvxopt.cholmod.options.clear()
        cvxopt.cholmod.options.update(saved)
    return F, perm, cvxopt


class AmdCholesky:
    """Factor K (n x n, symmetric positive definite) by CHOLMOD's supernodal Cholesky in AMD order (cvxopt), or in
    the order ``perm`` where given; ``solve(B)``. For a matrix solved once or twice (see the module docstring)."""

    def __init__(self, K: sp.spmatrix, perm=None):
        self.n = K.shape[0]
        self._F, _, self._cvxopt = cholmod_factor(K, perm)

    def solve(self, B: np.ndarray) -> np.ndarray:
        B = np.asarray(B, dtype=np.float64)
        X = self._cvxopt.matrix(np.asfortranarray(B.reshape(self.n, -1)))
        self._cvxopt.cholmod.solve(self._F, X)
        X = np.array(X)
        return X if B.ndim == 2 else X[:, 0]
