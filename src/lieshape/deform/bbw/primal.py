"""The primal active-set solver of the BBW QP (:mod:`.problem`) on the sparse structure, for many handles.

The QP (handle elements already eliminated, ``Q = Qff`` scaled, ``B`` the handle coupling):

    minimise  sum_j 1/2 x_j^T Q x_j + b_j^T x_j   subject to  X >= 0,  X 1 = 1  (rows of X sum to one).

A *support* ``S`` (a boolean (n, k) pattern) fixes ``x_ij = 0`` off ``S``; the rest is an equality-constrained QP.
Each element ``i`` keeps one reference column ``r(i)`` in ``S`` whose entry is eliminated by the partition of unity,
``x_i r(i) = 1 - sum_{j != r(i)} x_ij``, so the free entries ``y`` enter through a sparse null-space basis ``N``
(``x = c + N y``) and the reduced Hessian ``H = N^T blockdiag_j(Q_SjSj) N`` is sparse and positive definite (a
2-ring stencil per column, coupled element-wise through the reference). One sparse Cholesky of ``H`` per
iteration (:class:`lieshape.linalg.cholesky.AmdCholesky`: a matrix factored once and solved once), assembled entry
by entry (:func:`reduced_system`) and factored in one element-level order computed once (:func:`element_rank`);
elements whose support is a single column (``x_i = e_j``) and the zero entries cost nothing. An iteration's cost
is that factorisation, whose size is the number of support entries.

Multipliers: with ``G = Q X + B``, ``lambda_i = -mean_{j in S_i} G_ij`` (stationarity on the support) and
``alpha_ij = G_ij + lambda_i`` off the support. KKT: ``x >= 0`` on S, ``alpha >= 0`` off S.

Iteration (a primal-dual active-set / semismooth Newton step with two safeguards):
  * drop every support entry that came out negative;
  * add, per element, only the single most negative ``alpha`` among the entries on the *frontier* of their
    column's support (off S, within Q's stencil of an entry in S). Far away from column j's support
    ``alpha_ij = lambda_i`` for *every* such column, so adding all negative multipliers at once adds dozens of
    columns per element and the reduced system explodes (with 107 handles from 6 to 35 entries per row in one
    step).
until no entry is negative and no multiplier is negative: a KKT point of the convex QP, hence its optimum. The
caller runs the same KKT check (:mod:`.kkt`) as for the dual solver before returning.

Start: the support of the unconstrained optimum ``X0`` (entries above a small threshold, chosen so that rows keep
at most ~8 entries on average: with 107 single-face handles the biharmonic ``X0`` is positive in half of all
entries) plus each row's largest entry.
"""

from __future__ import annotations

import hashlib

import numba as nb
import numpy as np
import scipy.sparse as sp

from ...errors import NumericalError
from ...linalg.cholesky import AmdCholesky, amd_order

__all__ = ["solve_primal"]

DROP_TOL = 1e-10  # a support entry with x < -DROP_TOL is dropped. Tighter than problem.FEAS_TOL: entries left in
# the support just below 0 make the iteration take about twice as many steps
MULT_TOL = 1e-9  # an off-support entry with alpha < -MULT_TOL * max|alpha| is a candidate to add
MAX_ITER = 500
START_THRESHOLDS = (0.0, 1e-4, 1e-3, 1e-2, 3e-2, 0.1)
START_MEAN_SUPPORT = 8.0  # the start keeps at most this many entries per row on average (factor size)


def start_support(X0: np.ndarray) -> np.ndarray:
    """Support of X0 above the smallest threshold that keeps <= START_MEAN_SUPPORT entries per row, plus argmax."""
    n, k = X0.shape
    for thr in START_THRESHOLDS:
        S = X0 > thr
        if S.sum() <= START_MEAN_SUPPORT * n:
            break
    S[np.arange(n), np.argmax(X0, axis=1)] = True
    return S


def reduced_system(Qff: sp.csr_matrix, B: np.ndarray, S: np.ndarray, ref: np.ndarray):
    """Reduced Hessian H (its lower triangle, CSC), right-hand side, and the map back: x_S = c_S + N y on the
    support entries (rows_e, cols_e).

    With ``r = ref(i)``, ``H_{(i,j),(i',j')} = Q_ii' (d_jj' - d_jr' - d_rj' + d_rr')`` (``N^T blockdiag_j(Q_SjSj) N``
    entry by entry: each of y's entries moves its own x and, negated, its row's reference), assembled in one pass
    over Q's stencil (:func:`_lower_hessian`); ``g = N^T (K_S c_S + b_S)``, where ``K_S c_S`` is ``Qff R`` on the
    support (R: each row's reference column, 1)."""
    n, k = B.shape
    cols_e, rows_e = np.nonzero(S.T)  # support entries, column-major
    ns = len(rows_e)
    eidx = np.full((n, k), -1, dtype=np.int64)
    eidx[rows_e, cols_e] = np.arange(ns)
    isvar = cols_e != ref[rows_e]
    ve = np.flatnonzero(isvar)
    nv = len(ve)
    refe = eidx[rows_e[ve], ref[rows_e[ve]]]
    vids = np.arange(nv)
    N = sp.csr_matrix(
        (np.concatenate([np.ones(nv), -np.ones(nv)]), (np.concatenate([ve, refe]), np.concatenate([vids, vids]))),
        shape=(ns, nv),
    )
    vrow = rows_e[ve]
    by_elem = np.argsort(vrow, kind="stable")  # each element's variables
    vptr = np.searchsorted(vrow[by_elem], np.arange(n + 1))
    Q = Qff.tocsr()
    indptr, indices, data = _lower_hessian(
        Q.indptr.astype(np.int64), Q.indices.astype(np.int64), Q.data, vptr, by_elem, ref.astype(np.int64), cols_e[ve]
    )
    H = sp.csc_matrix((data, indices, indptr), shape=(nv, nv))
    R = np.zeros((n, k))
    R[np.arange(n), ref] = 1.0
    Wg = np.asarray(Q @ R) + B  # K_S c_S + b_S on every support entry
    g = Wg[rows_e[ve], cols_e[ve]] - Wg[rows_e[ve], ref[rows_e[ve]]]
    cS = (~isvar).astype(float)
    return H, g, N, cS, rows_e, cols_e


@nb.njit(cache=True)
def _lower_hessian(indptr, indices, data, vptr, vars_, ref, vcol):
    """The lower triangle of the reduced Hessian (see :func:`reduced_system`) as CSC arrays (rows unsorted): column
    ``c`` (a variable of element ``i'`` in column ``vcol[c]``) holds the variables ``v >= c`` of the elements in Q's
    stencil of ``i'``; ``vars_[vptr[i]:vptr[i + 1]]`` are element i's variables."""
    n = vptr.shape[0] - 1
    nv = vcol.shape[0]
    counts = np.zeros(nv + 1, dtype=np.int64)
    for ip in range(n):
        rp = ref[ip]
        for a in range(vptr[ip], vptr[ip + 1]):
            c = vars_[a]
            jp = vcol[c]
            m = 0
            for t in range(indptr[ip], indptr[ip + 1]):
                i = indices[t]
                r = ref[i]
                for b in range(vptr[i], vptr[i + 1]):
                    v = vars_[b]
                    j = vcol[v]
                    if v >= c and (j == jp) - (j == rp) - (r == jp) + (r == rp) != 0:
                        m += 1
            counts[c + 1] = m
    ptr = np.cumsum(counts)
    rows = np.empty(ptr[-1], dtype=np.int64)
    vals = np.empty(ptr[-1])
    for ip in range(n):
        rp = ref[ip]
        for a in range(vptr[ip], vptr[ip + 1]):
            c = vars_[a]
            jp = vcol[c]
            p = ptr[c]
            for t in range(indptr[ip], indptr[ip + 1]):
                i = indices[t]
                r = ref[i]
                for b in range(vptr[i], vptr[i + 1]):
                    v = vars_[b]
                    j = vcol[v]
                    coef = (j == jp) - (j == rp) - (r == jp) + (r == rp)
                    if v >= c and coef != 0:
                        rows[p] = v
                        vals[p] = data[t] * coef
                        p += 1
    return ptr, rows, vals


def element_rank(Qff: sp.csr_matrix) -> np.ndarray:
    """Each element's position in an AMD order of Q's stencil: the reduced Hessians' variables are factored in this
    order, element by element (one ordering for every iteration, where AMD of each H costs as much as its symbolic
    analysis and fills more)."""
    perm = amd_order(Qff)
    rank = np.empty_like(perm)
    rank[perm] = np.arange(len(perm))
    return rank


def face_optimum(Qff, B, S, ref, gradient=None, rank=None) -> np.ndarray:
    """The minimiser with x = 0 off S and rows summing to one; with ``gradient`` (X -> ``Qff X + B`` computed more
    accurately: :meth:`.problem.Problem.gradient`) refined by one step of it. ``rank``: :func:`element_rank` (the
    factor's order; AMD of H where None)."""
    n, k = B.shape
    H, g, N, cS, rows_e, cols_e = reduced_system(Qff, B, S, ref)
    X = np.zeros((n, k))
    if not H.shape[0]:
        X[rows_e, cols_e] = cS
        return X
    perm = None
    if rank is not None:
        var = cols_e != ref[rows_e]
        perm = np.lexsort((cols_e[var], rank[rows_e[var]]))
    factor = AmdCholesky(H, perm)  # factored once
    y = factor.solve(-g)
    X[rows_e, cols_e] = cS + N @ y
    if gradient is not None:
        y -= factor.solve(N.T @ gradient(X)[rows_e, cols_e])
        X[rows_e, cols_e] = cS + N @ y
    return X


def multipliers(Qff, B, S, X, gradient=None) -> np.ndarray:
    """alpha (n, k): ``G + lambda`` off the support, 0 on it (so lambda = mean_j alpha_ij, as the check expects)."""
    G = np.asarray(Qff @ X) + B if gradient is None else gradient(X)
    lam = -np.where(S, G, 0.0).sum(axis=1) / S.sum(axis=1)
    return np.where(S, 0.0, G + lam[:, None])


def solve_primal(
    Qff: sp.csr_matrix, B: np.ndarray, X0: np.ndarray, *, log=None, gradient=None
) -> tuple[np.ndarray, np.ndarray]:
    """Optimum X (n, k) of the coupled QP and its bound multipliers A (zero on the support); see the module doc.
    ``gradient``: X -> ``Qff X + B`` more accurately than the formed Qff gives it (refines each solve; for large,
    ill-conditioned problems: :meth:`.problem.Problem.gradient`)."""
    n, k = B.shape
    pattern = Qff.copy().tocsr()
    pattern.data = np.ones_like(pattern.data)
    S = start_support(X0)
    X = X0
    ref = np.argmax(np.where(S, X, -np.inf), axis=1)
    seen: set[bytes] = set()
    rows = np.arange(n)
    rank = element_rank(Qff)
    for it in range(MAX_ITER):
        key = hashlib.sha1(np.packbits(S).tobytes()).digest()
        if key in seen:
            raise NumericalError("bbw primal active-set solver cycled; try solver='dual-active-set' or 'clarabel'")
        seen.add(key)
        X = face_optimum(Qff, B, S, ref, gradient, rank)
        A = multipliers(Qff, B, S, X, gradient)
        neg_x = S & (X < -DROP_TOL)
        scale = max(float(np.abs(A).max()), 1e-300)
        neg_a = A < -MULT_TOL * scale
        if log is not None:
            log(f"primal it {it}: support {S.sum() / n:.2f}/row, drop {neg_x.sum()}, candidates {neg_a.sum()}")
        if not neg_x.any() and not neg_a.any():
            return X, A
        # add: per element, the most negative multiplier on the frontier of its column's support
        frontier = neg_a & (np.asarray(pattern @ S.astype(np.float64)) > 0)
        lone = neg_a.any(axis=1) & ~frontier.any(axis=1)  # no frontier candidate: take the most negative anyway
        frontier[lone] = neg_a[lone]
        cand_rows = np.flatnonzero(frontier.any(axis=1))
        best = np.argmin(np.where(frontier[cand_rows], A[cand_rows], np.inf), axis=1)
        S = S & ~neg_x
        S[cand_rows, best] = True
        # keep each element's reference column while it stays in the support with x > 0
        keep = S[rows, ref] & (X[rows, ref] > 0)
        ref = np.where(keep, ref, np.argmax(np.where(S, X, -np.inf), axis=1))
    raise NumericalError(f"bbw primal active-set solver did not converge in {MAX_ITER} iterations")
