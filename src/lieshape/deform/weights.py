"""Handle weights on the dual graph (thesis sec. 3.4): bounded biharmonic weights (Jacobson et al. 2011).

Every element (triangle or tetrahedron) gets one weight per handle. With ``L, M = dual_laplacian(V, F)`` and the
biharmonic energy matrix ``Q = L M^-1 L`` (``w^T Q w`` ~ ``int (Delta w)^2``), the k weight columns solve ONE coupled
quadratic programme

    minimise    sum_j 1/2 w_j^T Q w_j
    subject to  w_j = 1 on handle j's elements, w_j = 0 on the other handles' elements,
                0 <= w_j <= 1                       (bounds),
                sum_j w_j = 1 at every element      (partition of unity).

The handle elements' variables are fixed, so they are eliminated first: with ``f`` the free elements and ``H`` the
(handles x k) 0/1 block, each free column ``x_j`` enters as ``1/2 x_j^T Q_ff x_j + x_j^T (Q_fH H)_j``. Given the
partition of unity, ``w <= 1`` follows from ``w >= 0``.

Solvers (``bbw_dual(..., solver=...)``), all of which return the optimum of that one QP (they differ in speed).
All start from the unconstrained optimum, the biharmonic solution ``X0 = -Q_ff^-1 Q_fH H`` (one sparse Cholesky
of ``Q_ff``); its rows already sum to one (``Q 1 = 0``), and if it is >= 0 it is the answer.

``"active-set"`` (default)
    Picks one of the two below: ``"dual-active-set"`` for at most ``_DUAL_MAX_HANDLES = 8`` handles (handing over
    to ``"primal-active-set"`` if its dense working set outgrows ``_DUAL_MAX_ENTRIES = 16000`` entries), else
    ``"primal-active-set"``. Crossover measured on a 2.5k-face bar with single-face handles: 8 handles 4.4 s dual
    vs 5.6 s primal, 12 handles 56 s vs 12 s, 16 handles 265 s vs 14 s.
``"dual-active-set"``
    The KKT conditions of the coupled QP,
    ``Q_ff x_j + b_j + lambda - alpha_j = 0``, ``alpha >= 0``, ``x >= 0``, ``alpha * x = 0``, ``sum_j x_j = 1``,
    give (summing over j) ``lambda = mean_j alpha_j``, so ``X = X0 + Q_ff^-1 (alpha - mean_j alpha)``: a
    bound-constrained problem in the bound multipliers alone. They are non-zero only on a thin band of elements along
    the free boundaries (where a weight reaches 0): deep inside a zero region ``alpha = lambda = 0``. The solver
    keeps a working set W of entries where ``x_ij = 0`` is enforced; their multipliers solve
    ``K a = -X0_W`` with ``K = G_WW * (delta_jl - 1/k)`` and the Green's functions ``G = Q_ff^-1`` between
    working-set elements (:class:`lieshape.linalg.green.GreenFunctions`: dot products of elimination-tree paths of
    the LDL^T factor, ~0.4 ms per element at 100k instead of a 5 ms full solve). K is never formed: conjugate
    gradients with its exact per-column blocks ``(1 - 1/k) G_{W_j W_j}`` as the preconditioner (one small Cholesky
    each) and products through the element Gram matrix, ``K a = (G_EE (V - mean_j V))_W``; ~20 iterations reach
    1e-13, to 1e-7 only while the iteration is still deciding what to add and release (an apparent optimum is
    re-solved to 1e-13 before it is accepted; the dense Cholesky of K is the fallback if CG stalls). Each iteration
    adds the violated entries (``x_ij < -1e-7``) that are the lowest of their neighbourhood in the stencil of Q
    (one per dip, not whole regions) and releases the entries whose multiplier came out negative, until there are
    neither. That is a KKT point of the convex coupled QP, hence its optimum. Fast while the band is small (few
    handles, or handles whose weights are feasible almost everywhere); with many handles the band covers
    (elements x handles) and the per-column blocks do not fit.
    The weights are feasible to ``_FEAS_TOL = 1e-7``, the accuracy the solves themselves have at 100k elements (their
    rows sum to 1 only to 1.3e-7 there, see :func:`_unit_rows`). On the bar with 5 patches the last 6 of 27 solves
    at 1e-8 only chased violations between 1.5e-7 and 1e-8 (8.6 s -> 5.3 s at 1e-7, before the speed-ups below);
    the weights moved by at most 1.1e-6 and the biharmonic energy by 1.8e-8 of itself (armadillo, 5 handles:
    3.1e-7 and 3.8e-8). Earlier 1e-10 -> 1e-8 had cut 11 solves and moved no weight by more than 1.5e-7.
    Measured on one core (``lieshape bench deform``): armadillo 86k faces, feet + hands + head 1.30 s (17 solves;
    21.8 s with one full solve per Green's function and a dense Cholesky of K per iteration, then 4.1-4.7 s, 2.1-2.4 s
    at 1e-8); bar 102.5k faces with 5 cross-section rings 0.67 s, with 5 patches of 20 faces 4.0-4.2 s (23 solves,
    band 2.4k elements / 3.7k entries; 82 s, then 18.5-21 s, 8.5-9.4 s at 1e-8). Tetrahedra (5 handles of 0.3 % of
    the tets at the extremes of x, y and +z): armadillo 54.9k tets 2.0 s, hand 30k 1.0-1.1 s, bunny 34k 16-17 s (30
    solves: in 3D the band is a surface, 4.5k elements, and grows by ~300 a solve).
    Where the 4.1 s of the 5-patch bar go: problem + factor 0.8 s, 23 solves for X 1.0 s (memory bound: the factor's
    90 MB read twice), path solves 0.65 s and products 0.5 s for the 3.1k elements ever held, CG products 0.45 s (the
    lower triangle of the Gram only), per-column block Cholesky 0.25 s and their solves 0.2 s, gathers 0.3 s.
    Tried and measured slower: more entries per iteration (whole frontiers, or every entry below half its region's
    minimum: 45-54 iterations, 150-280 s), keeping released entries in the factor, never releasing before the set
    is feasible (66 iterations, 8 refactorisations), a looser deciding tolerance (1e-6: 5.5 s; on the 5-patch bar
    CG to 1e-6 while deciding: 29 solves instead of 23), a coarse-mesh start (BBW on a 24.6k-face bar, its zero
    regions prolonged by nearest centroid: 971 of 8.4k guessed entries right, 24 solves, 40 s), returning a loose
    solve once it hid nothing (the working set's 1e-10 error makes the stationarity residual 1.6e-4: the KKT check
    refuses it), adding every violated entry once the violations are below 3e-7 (at 1e-8: 12-23 s instead of
    8.7 s, the tail releases what it added), and a METIS nested-dissection order (pymetis; 25 % less fill and
    paths 2.4x shorter on the bar, but 0.6 s to compute: no net gain). Even the final working set given at the start
    costs 2.9-3.5 s there (at 1e-8, before the speed-ups).
``"primal-active-set"``
    The sparse reduced space (:mod:`lieshape.deform._bbw_primal`): a support pattern fixes the zero entries, the
    partition of unity eliminates one reference column per element, and the remaining entries solve one sparse
    positive definite system (one Cholesky per iteration, no dense matrix anywhere). Each iteration drops the support
    entries that came out negative and adds, per element, the most negative multiplier on the frontier of its
    column's support. Its cost is ~30-35 iterations of a factorisation whose size is the number of positive
    entries (~6.4 per row with 107 single-face handles on the 16.8k-face horse: 95k unknowns, ~5 s each).
    Measured on one core (107 markers): horse 16.8k faces ~200 s, camel 43.8k faces ~800 s; the dual solver runs
    out of memory on both. That was with cholespy for H; in AMD order (:class:`lieshape.linalg.cholesky.AmdCholesky`)
    it factors ~3x faster: survey cactus (10.5k faces, 12 handles) 43.6 -> 14.7 s, armadillo (86k, 12 handles)
    ~20 -> ~7 s per iteration.
``"clarabel"``
    The same coupled QP, all ``(m - |handles|) k`` variables at once, handed to the Clarabel interior-point solver
    (``pip install clarabel``). Slow beyond a few thousand elements (the partition-of-unity rows couple the k
    copies of ``Q_ff`` in its KKT factorisation); kept as the reference the active-set result is tested against.
``"osqp"``
    The same QP with OSQP (ADMM; ``pip install osqp``); needs thousands of iterations on this ill-conditioned
    problem, for comparison only.

Clean-up: the solvers satisfy the constraints to their tolerance (~1e-9). The returned weights are clipped to
[0, 1] and each row renormalised to sum 1, but only after checking that no constraint was violated by more than
``CLEANUP_TOL = 1e-6``; a larger violation raises instead of being hidden. Handle rows are exact 0/1.

Cache: with ``cache_dir`` the result is stored as ``<method>-<sha256>.npz`` (arrays ``W`` (m, k) float64 and
``key``), where the sha256 covers the method name, ``V`` and ``F`` (dtype, shape and bytes after conversion to
float64 / int64) and each handle's sorted unique element indices; written atomically and reused when present.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numba as nb
import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from ..errors import LieshapeError, NumericalError
from ..io.arrays import atomic_write
from ..io.progress import status
from ..linalg.cholesky import SparseSolver
from ..linalg.green import GreenFunctions, lower_symmetric_product, submatrix
from ..meshes.dual_laplacian import dual_laplacian
from ._bbw_primal import solve_primal

__all__ = ["CLEANUP_TOL", "SOLVERS", "bbw_dual", "biharmonic_dual", "biharmonic_energy"]

SOLVERS = ("active-set", "dual-active-set", "primal-active-set", "clarabel", "osqp")
CLEANUP_TOL = 1e-6
_DUAL_MAX_HANDLES = 8  # "active-set": more handles than this go to the primal solver (crossover measured at ~8)
_DUAL_MAX_ENTRIES = 16000  # "active-set": a dual working set beyond this (dense 2 GB) hands over to the primal solver
_FEAS_TOL = 1e-7  # active-set: x < -_FEAS_TOL is a violated bound (the bounds' accuracy; weights move ~10x that)
_MAX_ADD = 1024  # active-set: at most this many bound entries join the working set per iteration
_MAX_ITER = 2000
_CG_TOL = 1e-13  # active-set: relative residual of the working-set system at the optimum
_CG_TOL_LOOSE = 1e-7  # ... and in the first phase, which only decides what to add and release
_CG_MAX_ITER = 300
_LOOSE_MARGIN = 10.0  # active-set, first phase: act on violations beyond this multiple of the solve's own error
_RELEASE_TOL = 1e-10  # active-set: a multiplier below -_RELEASE_TOL * max|a| leaves the working set
_REFACTOR = 0.25  # active-set: a column block whose entries changed by more than this fraction is factored afresh
_GREEN_CACHE = 6000  # active-set: Green's-function rows kept (elements); 6000^2 float64 = 288 MB at most


# ------------------------------------------------------------------------------------------------- the problem


class _Problem:
    """The coupled QP after eliminating the handle elements: free elements ``free``, ``Qff`` and ``B`` (n_free, k)."""

    def __init__(self, V, F, handles):
        V = np.asarray(V, dtype=float)
        F = np.asarray(F)
        L, M = dual_laplacian(V, F)
        self.m = m = L.shape[0]
        self.handles = _check_handles(handles, m)
        self.k = k = len(self.handles)
        Q = (L @ sp.diags(1.0 / M.diagonal()) @ L).tocsr()
        self.Q = Q
        # only the minimiser matters: scale Q to unit mean diagonal for the solvers' tolerances
        self.scale = float(np.mean(Q.diagonal())) if m else 1.0
        fixed = np.concatenate(self.handles)
        is_free = np.ones(m, dtype=bool)
        is_free[fixed] = False
        self.fixed, self.free = fixed, np.flatnonzero(is_free)
        n_comp, comp = connected_components(L, directed=False)
        orphan = np.setdiff1d(np.arange(n_comp), comp[fixed])
        if len(orphan):
            raise LieshapeError(
                f"{len(orphan)} of {n_comp} connected parts of the mesh contain no handle element "
                f"(e.g. element {int(np.flatnonzero(comp == orphan[0])[0])}): their weights are undetermined"
            )
        Hb = np.zeros((len(fixed), k))
        Hb[np.arange(len(fixed)), np.repeat(np.arange(k), [len(h) for h in self.handles])] = 1.0
        Qs = Q / self.scale
        rows = Qs[self.free]
        self.Qff = rows[:, self.free].tocsr()
        self.B = np.asarray(rows[:, fixed] @ Hb)
        self.Hb = Hb

    def assemble(self, X: np.ndarray) -> np.ndarray:
        W = np.zeros((self.m, self.k))
        W[self.free] = X
        W[self.fixed] = self.Hb
        return W


def _check_handles(handles, m: int) -> list[np.ndarray]:
    if isinstance(handles, np.ndarray) and handles.ndim == 1:
        raise LieshapeError("handles must be a list of arrays of element indices (one array per handle)")
    try:
        hs = [np.asarray(h).reshape(-1) for h in handles]
    except TypeError:
        raise LieshapeError("handles must be a list of arrays of element indices (one array per handle)") from None
    if not hs:
        raise LieshapeError("need at least one handle")
    out = []
    for j, h in enumerate(hs):
        if h.size == 0:
            raise LieshapeError(f"handle {j} has no elements")
        if h.dtype.kind not in "iu" and not (h.dtype.kind == "f" and np.all(h == np.round(h))):
            raise LieshapeError(f"handle {j}: element indices must be integers, got dtype {h.dtype}")
        h = np.unique(h.astype(np.int64))
        if h[0] < 0 or h[-1] >= m:
            raise LieshapeError(f"handle {j}: element indices must lie in [0, {m}), got [{h[0]}, {h[-1]}]")
        out.append(h)
    allh = np.concatenate(out)
    if len(np.unique(allh)) != len(allh):
        u, c = np.unique(allh, return_counts=True)
        raise LieshapeError(f"handles overlap: element {int(u[c > 1][0])} belongs to more than one handle")
    return out


# ------------------------------------------------------------------------------------------------- public API


def biharmonic_dual(V, F, handles, *, cache_dir=None) -> np.ndarray:
    """Unconstrained biharmonic weights (m, k): the same energy and handle values as :func:`bbw_dual`, no bounds.

    One sparse solve ``Q_ff X = -Q_fH H``. Rows sum to 1 by themselves (``Q 1 = 0``), but weights may leave
    [0, 1] (they overshoot and go negative away from their handle); handle rows are exact 0/1.
    """
    return _cached(V, F, handles, "biharmonic_dual", cache_dir, lambda: _biharmonic(V, F, handles))


def bbw_dual(V, F, handles, *, solver: str = "active-set", cache_dir=None) -> np.ndarray:
    """Bounded biharmonic weights (m, k) on the dual graph of (V, F): the optimum of the coupled QP above.

    Parameters
    ----------
    V : (n, 3) vertices
    F : (m, 3) triangles or (m, 4) tetrahedra
    handles : list of k arrays of element indices, pairwise disjoint, each non-empty
    solver : ``"active-set"`` (default: picks ``"dual-active-set"`` or ``"primal-active-set"``), ``"clarabel"`` or
        ``"osqp"`` (see the module docstring); all return the optimum of the same coupled QP
    cache_dir : folder for ``bbw_dual-<sha256>.npz`` files, or None

    Returns
    -------
    W : (m, k) float64 with ``W[handles[j], j] == 1``, ``W[handles[i], j] == 0`` (i != j), ``0 <= W <= 1`` and rows
    summing to 1.

    Examples
    --------
    >>> from lieshape.shapes import bar
    >>> V, F = bar(segments=(8, 2, 2))
    >>> z = V[F].mean(axis=1)[:, 2]
    >>> W = bbw_dual(V, F, [np.flatnonzero(z < 0.01), np.flatnonzero(z > 3.99)])
    >>> W.shape, bool(np.allclose(W.sum(axis=1), 1.0)), bool(W.min() >= 0.0)
    ((144, 2), True, True)
    """
    if solver not in SOLVERS:
        raise LieshapeError(f"unknown solver {solver!r}; choose one of {', '.join(SOLVERS)}")
    return _cached(V, F, handles, "bbw_dual", cache_dir, lambda: _bbw(V, F, handles, solver))


def biharmonic_energy(V, F, W) -> np.ndarray:
    """Per-column biharmonic energy ``1/2 w_j^T L M^-1 L w_j`` of weights W (m, k) on the dual graph: (k,)."""
    L, M = dual_laplacian(V, F)
    W = np.asarray(W, dtype=float)
    if W.ndim != 2 or W.shape[0] != L.shape[0]:
        raise LieshapeError(f"weights must have shape ({L.shape[0]}, k), got {W.shape}")
    LW = L @ W
    return 0.5 * np.einsum("ij,ij->j", LW, LW / M.diagonal()[:, None])


# ------------------------------------------------------------------------------------------------- solvers


def _biharmonic(V, F, handles) -> np.ndarray:
    P = _Problem(V, F, handles)
    if P.k == 1:
        return np.ones((P.m, 1))
    X = SparseSolver(P.Qff).solve(-P.B) if len(P.free) else np.zeros((0, P.k))
    return P.assemble(X)


def _bbw(V, F, handles, solver: str) -> np.ndarray:
    P = _Problem(V, F, handles)
    if P.k == 1 or len(P.free) == 0:
        return P.assemble(np.ones((len(P.free), P.k)))
    if solver in ("clarabel", "osqp"):
        return P.assemble(_clean(_solve_generic(P.Qff, P.B, solver)))
    max_entries = None
    if solver == "active-set":
        solver = "dual-active-set" if P.k <= _DUAL_MAX_HANDLES else "primal-active-set"
        max_entries = _DUAL_MAX_ENTRIES
    green = GreenFunctions(P.Qff, max_held=_GREEN_CACHE) if solver == "dual-active-set" else None
    X0 = (green or SparseSolver(P.Qff)).solve(-P.B)  # one factor serves X0 and the dual's Green's functions
    if X0.min() >= -_FEAS_TOL:
        return P.assemble(_clean(X0))  # the unbounded optimum is feasible, hence optimal
    X = None
    with status(f"BBW weights ({P.m} elements, {P.k} handles)", unit=" solves") as tick:
        if solver == "dual-active-set":
            try:
                X, A = _solve_active_set(P.Qff, P.B, green=green, X0=X0, max_entries=max_entries, log=tick)
            except _WorkingSetTooLarge:
                X = None
        if X is None:
            X, A = solve_primal(P.Qff, P.B, X0, log=tick)
    _check_kkt(P.Qff, P.B, X, A)
    return P.assemble(_clean(X))


def _clean(X: np.ndarray) -> np.ndarray:
    """Clip to [0, 1] and renormalise rows, after checking every constraint held to CLEANUP_TOL."""
    viol = max(-float(X.min()), float(X.max()) - 1.0, float(np.abs(X.sum(axis=1) - 1.0).max()), 0.0)
    if not viol <= CLEANUP_TOL:
        raise NumericalError(f"QP solution violates the weight constraints by {viol:.3g} > {CLEANUP_TOL:g}")
    X = np.clip(X, 0.0, 1.0)
    return X / X.sum(axis=1, keepdims=True)


class _WorkingSetTooLarge(Exception):
    """The dual working set outgrew ``max_entries`` (its dense system would not fit)."""


def _solve_active_set(Qff: sp.csr_matrix, B: np.ndarray, *, green=None, X0=None, max_entries=None, log=None):
    """Dual active set: optimum X of min sum_j 1/2 x_j^T Qff x_j + b_j^T x_j, x >= 0, rows summing to 1, and its
    bound multipliers A (see the module docstring); ``log(text)`` after each solve."""
    n, k = B.shape
    if green is None:
        green = GreenFunctions(Qff, max_held=_GREEN_CACHE)
    if X0 is None:
        X0 = green.solve(-B)
    X0 = _unit_rows(X0)
    if X0.min() >= -_FEAS_TOL:
        return X0, np.zeros_like(X0)  # the unbounded optimum is feasible, hence optimal
    nbr = Qff.tocsr()  # neighbourhoods (the stencil of Q, diagonal included) for the local-minimum test
    nbr.sort_indices()
    Fi = np.zeros(0, dtype=np.int64)  # working set: entries (Fi, Fj) where x = 0 is enforced
    Fj = np.zeros(0, dtype=np.int64)
    X = X0
    A = np.zeros((n, k))
    # Two phases. "loose" solves the working-set system to _CG_TOL_LOOSE and acts only on violations beyond
    # _LOOSE_MARGIN times that solve's own error (its residual: what X shows on the working set before it is set to
    # 0); acting on smaller ones adds spurious entries (217 instead of ~38 solves on the 102.5k bar with 5 patches).
    # Once it has nothing left to do, the same working set is solved to _CG_TOL and the iteration goes on "tight",
    # with full-accuracy solves and _FEAS_TOL; only a tight solve ends it.
    tight = False
    feas_tol = _FEAS_TOL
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
            raise _WorkingSetTooLarge(len(Fi))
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
            feas_tol = _FEAS_TOL if tight else max(_FEAS_TOL, _LOOSE_MARGIN * err)
            neg = a < -_RELEASE_TOL * max(float(np.abs(a).max()), 1e-300)
            if neg.any() or X.min() < -feas_tol:
                break
            if tight:
                return X, A
            tight = True  # the same working set again, to full accuracy
        Fi, Fj = Fi[~neg], Fj[~neg]  # release the entries whose multiplier came out negative
    raise NumericalError(f"bbw active-set solver did not converge in {_MAX_ITER} iterations; try solver='clarabel'")


def _unit_rows(X: np.ndarray) -> np.ndarray:
    """X with each row shifted (equally over its k entries) to sum to exactly 1.

    The solves' rows sum to 1 (or 0) only to the conditioning of Q_ff: on a 100k-face bar their residual is 1e-15
    but the row sums are off by up to 1.3e-7 (iterative refinement does not reduce it), which alone failed the KKT
    check with two handles. The exact solution's rows sum to 1, so the shift moves X towards it."""
    return X + (1.0 - X.sum(axis=1, keepdims=True)) / X.shape[1]


@nb.njit(cache=True)
def _shifted(X0, Y):
    """X0 + Y - mean_j Y in one pass: Y's rows sum to 0 only to the solves' accuracy (see _unit_rows)."""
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
            U12 = sla.solve_triangular(U[:n_c, :n_c], _symmetric_block(GE, c, a, scale), trans="T", check_finite=False)
            S = _symmetric_block(GE, a, a, scale) - U12.T @ U12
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


@nb.njit(cache=True)
def _symmetric_block(GL, rows, cols, scale):
    """``scale * G[rows][:, cols]`` from the lower triangle GL of a symmetric G."""
    out = np.empty((rows.shape[0], cols.shape[0]))
    for a in range(rows.shape[0]):
        ra = rows[a]
        for b in range(cols.shape[0]):
            cb = cols[b]
            out[a, b] = scale * (GL[ra, cb] if cb <= ra else GL[cb, ra])
    return out


def _working_set_multipliers(green, Fi, Fj, r, k: int, *, warm=None, tol: float = 1e-13, factors=None):
    """Solve ``(G_WW * (delta_jl - 1/k)) a = r`` for the working set (Fi, Fj) (sorted by column Fj).

    Preconditioned CG: the preconditioner is the exact block diagonal by column, ``(1 - 1/k) G_{W_j W_j}`` (one
    Cholesky each, kept in ``factors`` (a :class:`_ColumnFactors`) from one working set to the next), the product
    goes through the element Gram matrix, ``K a = (G_EE (V - mean_j V))_W`` with V the multipliers scattered to
    (elements x columns). On the armadillo's final working set (4.4k entries, 1.6k elements) 19 iterations reach a
    relative residual of 1e-12 (the multipliers to 3e-11 of the direct solve) for ~0.15 s, against 0.66 s for the
    dense Cholesky of the whole system; falls back to that if CG stalls. Updating the factors instead of
    refactoring: bunny 34k tets 17.5 -> 16.6 s (Cholesky 2.7 s -> deletions 0.3 + compaction 0.3 + solves 0.75 s),
    the 5-patch bar unchanged (4.2 s).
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


def _check_kkt(Qff, B, X, A, tol: float = 1e-7) -> None:
    """Stationarity, sign and complementarity of the active-set result (scaled units), else raise."""
    lam = A.mean(axis=1, keepdims=True)
    g = np.asarray(Qff @ X) + B + lam - A
    scale = max(float(np.abs(np.asarray(Qff @ X) + B).max()), 1e-300)
    res = {
        "stationarity": float(np.abs(g).max()) / scale,
        "multiplier sign": max(-float(A.min()), 0.0) / max(float(A.max()), 1e-300),
        "complementarity": float(np.abs(X[A > 0]).max(initial=0.0)),
        "feasibility": max(-float(X.min()), float(np.abs(X.sum(axis=1) - 1).max())),
    }
    bad = {k: v for k, v in res.items() if not v <= tol}
    if bad:
        raise NumericalError(f"bbw active-set result fails its KKT check: {bad}")


def _solve_generic(Qff: sp.csr_matrix, B: np.ndarray, solver: str) -> np.ndarray:
    """The coupled QP with all n k variables (column-major ``x = vec(X)``) handed to Clarabel or OSQP."""
    n, k = B.shape
    P = sp.kron(sp.eye(k), Qff, format="csc")
    q = B.T.ravel()
    E = sp.kron(np.ones((1, k)), sp.eye(n), format="csc")  # partition of unity rows
    I = sp.eye(n * k, format="csc")
    if solver == "clarabel":
        try:
            import clarabel
        except ImportError:
            raise LieshapeError("solver='clarabel' needs the clarabel package (pip install clarabel)") from None
        A = sp.vstack([E, -I, I], format="csc")
        b = np.concatenate([np.ones(n), np.zeros(n * k), np.ones(n * k)])
        st = clarabel.DefaultSettings()
        st.verbose = False
        st.tol_gap_abs = st.tol_gap_rel = st.tol_feas = 1e-12  # the multipliers are small: tighter than default
        st.tol_ktratio = 1e-10
        st.max_iter = 200
        res = clarabel.DefaultSolver(
            sp.triu(P, format="csc"), q, A, b, [clarabel.ZeroConeT(n), clarabel.NonnegativeConeT(2 * n * k)], st
        ).solve()
        if str(res.status) not in ("Solved", "AlmostSolved"):
            raise NumericalError(f"clarabel did not solve the weights QP: {res.status}")
        x = np.asarray(res.x)
    else:
        try:
            import osqp
        except ImportError:
            raise LieshapeError("solver='osqp' needs the osqp package (pip install osqp)") from None
        A = sp.vstack([I, E], format="csc")
        lo = np.concatenate([np.zeros(n * k), np.ones(n)])
        hi = np.ones(n * k + n)
        s = osqp.OSQP()
        s.setup(
            P=sp.triu(P, format="csc"),
            q=q,
            A=A,
            l=lo,
            u=hi,
            eps_abs=1e-9,
            eps_rel=1e-9,
            max_iter=200000,
            polishing=True,
            verbose=False,
        )
        res = s.solve(raise_error=False)
        if res.info.status not in ("solved", "solved inaccurate"):
            raise NumericalError(f"osqp did not solve the weights QP: {res.info.status}")
        x = np.asarray(res.x)
    return x.reshape(k, n).T


# ------------------------------------------------------------------------------------------------- cache


def _cache_key(V, F, handles, method: str) -> str:
    h = hashlib.sha256()
    h.update(f"lieshape-weights-v1:{method}\n".encode())
    for name, arr in (("V", np.ascontiguousarray(V, dtype=np.float64)), ("F", np.ascontiguousarray(F, dtype=np.int64))):
        h.update(f"{name}{arr.shape}\n".encode())
        h.update(arr.tobytes())
    h.update(f"k={len(handles)}\n".encode())
    for hd in handles:
        hd = np.unique(np.asarray(hd).reshape(-1).astype(np.int64))
        h.update(f"h{len(hd)}\n".encode())
        h.update(hd.tobytes())
    return h.hexdigest()


def _cached(V, F, handles, method: str, cache_dir, compute) -> np.ndarray:
    if cache_dir is None:
        return compute()
    try:
        hs = [np.asarray(h).reshape(-1) for h in handles]
    except TypeError:
        raise LieshapeError("handles must be a list of arrays of element indices (one array per handle)") from None
    key = _cache_key(V, F, hs, method)
    path = Path(cache_dir) / f"{method}-{key}.npz"
    m = len(np.asarray(F))
    if path.is_file():
        try:
            with np.load(path, allow_pickle=False) as z:
                W, stored = z["W"], str(z["key"])
            if stored == key and W.shape == (m, len(hs)) and np.isfinite(W).all():
                return W
        except (OSError, ValueError, KeyError):
            pass  # unreadable or stale: recompute and overwrite
    W = compute()

    def write(tmp):
        with open(tmp, "wb") as fh:
            np.savez(fh, W=W, key=np.array(key))

    atomic_write(path, write)
    return W
