"""The dual active-set solver of the BBW QP (:mod:`.problem`), for few handles.

The KKT conditions of the coupled QP,
``Q_ff x_j + b_j + lambda - alpha_j = 0``, ``alpha >= 0``, ``x >= 0``, ``alpha * x = 0``, ``sum_j x_j = 1``,
give (summing over j) ``lambda = mean_j alpha_j``, so ``X = X0 + Q_ff^-1 (alpha - mean_j alpha)``: a
bound-constrained problem in the bound multipliers alone. They are non-zero only on a thin band of elements along
the free boundaries (where a weight reaches 0): deep inside a zero region ``alpha = lambda = 0``.

The solver keeps a working set W of entries where ``x_ij = 0`` is enforced; their multipliers solve
``K a = -X0_W`` with ``K = G_WW * (delta_jl - 1/k)`` and the Green's functions ``G = Q_ff^-1`` between working-set
elements (:class:`lieshape.linalg.green.GreenFunctions`: dot products of elimination-tree paths of the LDL^T factor,
far cheaper than a full solve per element). K is never formed: conjugate gradients with its exact per-column blocks
``(1 - 1/k) G_{W_j W_j}`` as the preconditioner (one small Cholesky each, :class:`_ColumnFactors`, updated from one
working set to the next) and products through the element Gram matrix, ``K a = (G_EE (V - mean_j V))_W``; the dense
Cholesky of K is the fallback if CG stalls.

Each iteration adds the violated entries (``x_ij < -FEAS_TOL``) that are the lowest of their neighbourhood in the
stencil of Q (one per dip, not whole regions: adding in bulk takes more iterations, which release much of what it
added) and releases the entries whose multiplier came out negative, until there are neither. That is a KKT point of
the convex coupled QP, hence its optimum. Two phases: while the iteration is still deciding what to add and release,
the working-set system is solved only to ``_CG_TOL_LOOSE`` and violations count only beyond ``_LOOSE_MARGIN`` times
that solve's own error; an apparent optimum is re-solved to ``_CG_TOL`` and checked at ``FEAS_TOL`` before it is
accepted.

The weights are feasible to ``FEAS_TOL``, the accuracy the solves themselves have at 100k elements (their rows sum
to 1 only to ~1e-7 there, see :func:`.problem.unit_rows`): smaller violations cannot be told from the solves' own error.
The solves are not refined (:meth:`.problem.Problem.refined`): on larger meshes, whose plain solves are less
accurate, the result is only as accurate as they are, and ``"active-set"`` picks the primal solver there.
Fast while the band is small (few handles, or handles whose weights are feasible almost everywhere); with many
handles the band covers (elements x handles) and the per-column blocks do not fit: the caller hands over to the
primal solver (:mod:`.primal`) then.
"""

from __future__ import annotations

import numba as nb
import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from ...errors import NumericalError
from ...linalg.dense import lower_symmetric_product, submatrix, symmetric_block
from ...linalg.green import GreenFunctions
from .problem import FEAS_TOL, unit_rows

__all__ = ["WorkingSetTooLarge", "green_functions", "solve_active_set"]

_MAX_ADD = 1024  # at most this many bound entries join the working set per iteration (the rest wait for the next)
_MAX_ITER = 2000
_CG_TOL = 1e-13  # relative residual of the working-set system at the optimum (a looser solve leaves a
# stationarity residual far above what the KKT check accepts)
_CG_TOL_LOOSE = 1e-7  # ... and in the first phase, which only decides what to add and release
_CG_MAX_ITER = 300  # CG beyond this has stalled: the dense fallback
_LOOSE_MARGIN = 10.0  # first phase: act on violations beyond this multiple of the solve's own error (smaller ones
# are the solve's noise, and acting on them adds spurious entries)
_RELEASE_TOL = 1e-10  # a multiplier below -_RELEASE_TOL * max|a| leaves the working set
_REFACTOR = 0.25  # a column block whose entries changed by more than this fraction is factored afresh (updating
# the factor entry by entry costs more beyond it)
_GREEN_CACHE = 6000  # Green's-function rows kept (elements); 6000^2 float64 = 288 MB at most


def green_functions(Qff: sp.csr_matrix) -> GreenFunctions:
    """The Green's functions of Qff as the solver holds them (at most ``_GREEN_CACHE`` elements); its factor also
    serves the unconstrained solve X0."""
    return GreenFunctions(Qff, max_held=_GREEN_CACHE)


class WorkingSetTooLarge(Exception):
    """The dual working set outgrew ``max_entries`` (its dense system would not fit)."""


def solve_active_set(Qff: sp.csr_matrix, B: np.ndarray, *, green=None, X0=None, max_entries=None, log=None):
    """Dual active set: optimum X of min sum_j 1/2 x_j^T Qff x_j + b_j^T x_j, x >= 0, rows summing to 1, and its
    bound multipliers A (see the module docstring); ``log(text)`` after each solve. Raises
    :class:`WorkingSetTooLarge` when the working set outgrows ``max_entries``."""
    n, k = B.shape
    if green is None:
        green = green_functions(Qff)
    if X0 is None:
        X0 = green.solve(-B)
    X0 = unit_rows(X0)
    if X0.min() >= -FEAS_TOL:
        return X0, np.zeros_like(X0)  # the unbounded optimum is feasible, hence optimal
    nbr = Qff.tocsr()  # neighbourhoods (the stencil of Q, diagonal included) for the local-minimum test
    nbr.sort_indices()
    Fi = np.zeros(0, dtype=np.int64)  # working set: entries (Fi, Fj) where x = 0 is enforced
    Fj = np.zeros(0, dtype=np.int64)
    X = X0
    A = np.zeros((n, k))
    # Two phases. "loose" solves the working-set system to _CG_TOL_LOOSE and acts only on violations beyond
    # _LOOSE_MARGIN times that solve's own error (its residual: what X shows on the working set before it is set to
    # 0). Once it has nothing left to do, the same working set is solved to _CG_TOL and the iteration goes on
    # "tight", with full-accuracy solves and FEAS_TOL; only a tight solve ends it.
    tight = False
    feas_tol = FEAS_TOL
    factors = _ColumnFactors(k)  # the preconditioner's block factors, updated from one working set to the next
    for _ in range(_MAX_ITER):
        # add violated entries that are the lowest of their neighbourhood (one per dip, not whole regions)
        viol = _violated_minima(nbr.indptr, nbr.indices, X, feas_tol)
        viol[Fi, Fj] = False
        ci, cj = np.nonzero(viol)
        if len(ci) > _MAX_ADD:
            keep = np.argpartition(X[ci, cj], _MAX_ADD)[:_MAX_ADD]
            ci, cj = ci[keep], cj[keep]
        Fi, Fj = np.concatenate([Fi, ci]), np.concatenate([Fj, cj])
        if max_entries is not None and len(Fi) > max_entries:
            raise WorkingSetTooLarge(len(Fi))
        o = np.lexsort((Fi, Fj))  # by column: the system is G_WW * (delta_jl - 1/k), blockwise
        Fi, Fj = Fi[o], Fj[o]
        a = A[Fi, Fj]
        E, p = np.unique(Fi, return_inverse=True)  # the working set's elements
        while True:
            tol = _CG_TOL if tight else _CG_TOL_LOOSE
            a = _working_set_multipliers(green, Fi, Fj, -X0[Fi, Fj], k, warm=a, tol=tol, factors=factors)
            AE = np.zeros((len(E), k))  # the multipliers' rows (the rest of A is zero)
            AE[p, Fj] = a
            X = _shifted(X0, green.solve_rows(E, AE - AE.mean(axis=1, keepdims=True)))
            A = np.zeros((n, k))
            A[E] = AE
            err = float(np.abs(X[Fi, Fj]).max())
            if log is not None:
                log(f"dual active set: {len(Fi)} entries held at 0")
            X[Fi, Fj] = 0.0  # held at zero (to the solve's tolerance)
            feas_tol = FEAS_TOL if tight else max(FEAS_TOL, _LOOSE_MARGIN * err)
            neg = a < -_RELEASE_TOL * max(float(np.abs(a).max()), 1e-300)
            if neg.any() or X.min() < -feas_tol:
                break
            if tight:
                return X, A
            tight = True  # the same working set again, to full accuracy
        Fi, Fj = Fi[~neg], Fj[~neg]  # release the entries whose multiplier came out negative
    raise NumericalError(f"bbw active-set solver did not converge in {_MAX_ITER} iterations; try solver='clarabel'")


@nb.njit(cache=True)
def _shifted(X0, Y):
    """X0 + Y - mean_j Y in one pass: Y's rows sum to 0 only to the solves' accuracy (see problem.unit_rows)."""
    n, k = Y.shape
    X = np.empty((n, k))
    for i in range(n):
        m = 0.0
        for j in range(k):
            m += Y[i, j]
        m /= k
        for j in range(k):
            X[i, j] = X0[i, j] + Y[i, j] - m
    return X


@nb.njit(cache=True)
def _violated_minima(indptr, indices, X, tol):
    """Entries with X < -tol that are <= every entry of the same column in their row's stencil."""
    n, k = X.shape
    out = np.zeros((n, k), dtype=np.bool_)
    for i in range(n):
        for j in range(k):
            x = X[i, j]
            if x >= -tol:
                continue
            low = True
            for t in range(indptr[i], indptr[i + 1]):
                if X[indices[t], j] < x:
                    low = False
                    break
            out[i, j] = low
    return out


class _ColumnFactors:
    """Cholesky factors of the per-column blocks ``(1 - 1/k) G_{W_j W_j}``, kept from one working set to the next.

    Entries that left a column are deleted from its factor (one rank-1 update each of the rows after it), entries
    that joined are appended (a triangular solve and the Cholesky of their Schur complement); a column whose
    entries changed by more than ``_REFACTOR`` of their number is factored afresh. Each factor is upper triangular
    (Fortran order, ``U^T U = block``) in its own order of elements, ``ids[j]``.
    """

    def __init__(self, k: int):
        self.k = k
        self.ids = [np.zeros(0, dtype=np.int64) for _ in range(k)]
        self.U = [None] * k

    def factors(self, GE, E, Fi, Fj):
        """For each column with entries: (s, e, order, U) with ``Fi[s:e][order]`` the factor's elements (GE: the
        lower triangle of G_EE, E sorted, Fi ascending within each column's range of Fj)."""
        k, scale = self.k, 1.0 - 1.0 / self.k
        cuts = np.searchsorted(Fj, np.arange(k + 1))
        out = []
        for j in range(k):
            s, e = cuts[j], cuts[j + 1]
            new = Fi[s:e]
            old, U = self.ids[j], self.U[j]
            if e == s:
                self.ids[j], self.U[j] = new, None
                continue
            kept = np.isin(old, new, assume_unique=True)
            added = new[~np.isin(new, old, assume_unique=True)]
            self.U[j] = None  # until this column's factor is consistent again (an update may fail half-way)
            afresh = U is None or (len(old) - kept.sum()) + len(added) > _REFACTOR * len(new)
            if not afresh:
                try:
                    U, ids = self._updated(U, old, kept, added, GE, E, scale)
                except np.linalg.LinAlgError:  # pragma: no cover - a Schur complement lost definiteness to rounding
                    afresh = True
            if afresh:
                q = np.searchsorted(E, new)  # ascending: the lower triangle of the block from GE's
                U = sla.cho_factor(submatrix(GE, q, scale, True).T, overwrite_a=True, check_finite=False)[0]
                ids = new
            self.ids[j], self.U[j] = ids, U
            out.append((s, e, np.searchsorted(new, ids), U))
        return out

    @staticmethod
    def _updated(U, old, kept, added, GE, E, scale):
        """U (factor of the block on ``old``) with the entries not ``kept`` deleted and ``added`` appended."""
        if kept.all() and not len(added):
            return U, old
        gone = np.flatnonzero(~kept)
        if len(gone):
            _delete_from_factor(U, gone)  # in place
        ids = old[kept]
        U = _compacted(U, np.flatnonzero(kept), len(ids) + len(added))
        if len(added):
            c, a = np.searchsorted(E, ids), np.searchsorted(E, added)
            n_c = len(ids)
            U12 = sla.solve_triangular(U[:n_c, :n_c], symmetric_block(GE, c, a, scale), trans="T", check_finite=False)
            S = symmetric_block(GE, a, a, scale) - U12.T @ U12
            U[:n_c, n_c:] = U12
            U[n_c:, n_c:] = sla.cholesky(S, lower=False, overwrite_a=True, check_finite=False)
            ids = np.concatenate([ids, added])
        return U, ids


@nb.njit(cache=True)
def _delete_from_factor(U, gone):
    """Delete the rows and columns ``gone`` (ascending) from the upper factor U (U^T U = A, Fortran order) in place:
    the rows after each one take its row by a rank-1 update (LINPACK dchud's column-oriented Givens rotations). The
    deleted rows and columns are left behind, to be dropped by :func:`_compacted`."""
    n = U.shape[0]
    cs = np.empty(n)
    sn = np.empty(n)
    for d in gone:
        x = U[d, d + 1 :].copy()
        for jj in range(d + 1, n):
            xj = x[jj - d - 1]
            col = U[:, jj]
            for i in range(d + 1, jj):
                t = cs[i] * col[i] + sn[i] * xj
                xj = cs[i] * xj - sn[i] * col[i]
                col[i] = t
            r = np.hypot(col[jj], xj)
            cs[jj] = col[jj] / r
            sn[jj] = xj / r
            col[jj] = r


@nb.njit(cache=True)
def _compacted(U, keep, size):
    """A (size, size) Fortran-ordered array whose leading block is U's upper triangle on rows/columns ``keep``."""
    out = np.zeros((size, size)).T  # Fortran order
    m = keep.shape[0]
    for b in range(m):
        src = U[:, keep[b]]
        dst = out[:, b]
        for a in range(b + 1):
            dst[a] = src[keep[a]]
    return out


def _working_set_multipliers(green, Fi, Fj, r, k: int, *, warm=None, tol: float = 1e-13, factors=None):
    """Solve ``(G_WW * (delta_jl - 1/k)) a = r`` for the working set (Fi, Fj) (sorted by column Fj).

    Preconditioned CG: the preconditioner is the exact block diagonal by column, ``(1 - 1/k) G_{W_j W_j}`` (one
    Cholesky each, kept in ``factors`` (a :class:`_ColumnFactors`) from one working set to the next), the product
    goes through the element Gram matrix, ``K a = (G_EE (V - mean_j V))_W`` with V the multipliers scattered to
    (elements x columns). Some twenty iterations reach 1e-13; if CG stalls (``_CG_MAX_ITER``), the dense Cholesky
    of the whole system.
    """
    E, p = np.unique(Fi, return_inverse=True)
    GE = green.rows(E, lower=True)  # the products and the block factors read its lower triangle only
    try:
        blocks = (factors or _ColumnFactors(k)).factors(GE, E, Fi, Fj)
    except np.linalg.LinAlgError:  # pragma: no cover - a block of a positive definite matrix
        blocks = None
    VT = np.zeros((k, len(E)))  # multipliers by (column, element)
    YT = np.empty((k, len(E)))

    def matvec(v):
        VT[Fj, p] = v
        lower_symmetric_product(GE, VT - VT.mean(axis=0), YT)
        VT[Fj, p] = 0.0
        return YT[Fj, p]

    def precond(v):
        out = np.empty_like(v)
        for s, e, order, U in blocks:
            out[s:e][order] = sla.cho_solve((U, False), v[s:e][order], check_finite=False)
        return out

    if blocks is not None:
        a = np.zeros_like(r) if warm is None else np.array(warm, dtype=float)
        res = r - matvec(a) if a.any() else r.copy()
        rn = float(np.linalg.norm(r))
        z = precond(res)
        d = z.copy()
        rz = float(res @ z)
        for _ in range(_CG_MAX_ITER):
            if float(np.linalg.norm(res)) <= tol * rn:
                return a
            Kd = matvec(d)
            step = rz / float(d @ Kd)
            a += step * d
            res -= step * Kd
            z = precond(res)
            rz_new = float(res @ z)
            d = z + (rz_new / rz) * d
            rz = rz_new
    GE += np.tril(GE, -1).T  # CG stalled: the dense system, directly
    K = submatrix(GE, p) * ((Fj[:, None] == Fj[None, :]) - 1.0 / k)
    return _spd_solve(K, r)


def _spd_solve(G: np.ndarray, r: np.ndarray) -> np.ndarray:
    try:
        return sla.cho_solve(sla.cho_factor(G, overwrite_a=True, check_finite=False), r, check_finite=False)
    except np.linalg.LinAlgError:  # pragma: no cover - G is positive definite unless a row is entirely fixed
        return np.linalg.lstsq(G, r, rcond=None)[0]
