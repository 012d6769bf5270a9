"""Handle weights on the dual graph (thesis sec. 3.4): bounded biharmonic weights (Jacobson et al. 2011).

Every element gets one weight per handle, the optimum of one coupled QP: the biharmonic energy of the k weight
columns on the dual graph, subject to the handles' 0/1 values, bounds ``0 <= w <= 1`` and the partition of unity
(:mod:`.problem`). :func:`biharmonic_dual` drops the bounds (one sparse solve), :func:`bbw_dual` keeps them.

Solvers (``bbw_dual(..., solver=...)``), all of which return the optimum of that one QP (they differ in speed). All
start from the unconstrained optimum ``X0`` (one sparse Cholesky of ``Q_ff``); if it is feasible it is the answer.

``"active-set"`` (default)
    Picks one of the two below: ``"dual-active-set"`` for at most ``_DUAL_MAX_HANDLES = 8`` handles (handing over
    to ``"primal-active-set"`` if its working set outgrows ``_DUAL_MAX_ENTRIES = 16000`` entries), else
    ``"primal-active-set"``: the dual solver's working set grows with the number of handles, the primal one's
    sparse system does not.
``"dual-active-set"``
    The bound multipliers alone, on the thin band of elements where the weights reach 0, through the Green's
    functions of ``Q_ff`` (:mod:`.dual`). Fast for few handles.
``"primal-active-set"``
    The sparse reduced space of a support pattern, one sparse Cholesky per iteration, no dense matrix anywhere
    (:mod:`.primal`). For many handles.
``"clarabel"``, ``"osqp"``
    The whole QP handed to a generic solver (:mod:`.reference`): the reference the active-set solvers are tested
    against, slow beyond a few thousand elements.

Every active-set result passes a KKT check (:mod:`.kkt`) before it is returned; the weights are then clipped to
[0, 1] only after checking that no constraint was violated by more than ``CLEANUP_TOL``. On large meshes (Q_ff's
condition ~1e11 at 1M faces) the unconstrained optimum and the primal solver's solves are refined through the
factored energy (:meth:`.problem.Problem.refined`: to ~1e-11); the dual solver's Green's functions are not,
so ``"active-set"`` picks the primal solver where plain solves are less accurate than ``_DUAL_MAX_ROW_ERROR``
(the 410k-face bar), and a result of the dual is checked to the plain solves' measured accuracy. The
tolerances follow the solves' measured accuracy (:func:`.problem.tolerance`). With ``cache_dir`` the weights are
stored on disk and reused (:mod:`.cache`).

The modules: ``problem`` (the QP, its handles and its clean-up), ``dual``, ``primal``, ``reference`` (the
solvers), ``kkt`` (their check), ``cache``.
"""

from __future__ import annotations

import contextlib
import contextvars
from collections.abc import Iterator

import numpy as np

from ...errors import LieshapeError
from ...io.progress import status
from ...linalg.cholesky import SparseSolver
from ...meshes.dual_laplacian import dual_laplacian
from .cache import cached
from .dual import WorkingSetTooLarge, green_functions, solve_active_set
from .kkt import KKT_TOL, check_kkt
from .primal import solve_primal
from .problem import CLEANUP_TOL, REFINE_ABOVE, Problem, clean, row_error, tolerance, unit_rows
from .reference import REFERENCE_SOLVERS, solve_reference

__all__ = ["CLEANUP_TOL", "SOLVERS", "bbw_dual", "biharmonic_dual", "biharmonic_energy", "solve_stats"]

SOLVERS = ("active-set", "dual-active-set", "primal-active-set", *REFERENCE_SOLVERS)
_DUAL_MAX_HANDLES = 8  # "active-set": more handles than this go to the primal solver (the crossover of their costs)
_DUAL_MAX_ENTRIES = 16000  # "active-set": a dual working set beyond this (its dense fallback system: 2 GB) hands
# over to the primal solver
_DUAL_MAX_ROW_ERROR = 1e-7  # "active-set": plain solves whose rows sum to 1 only to worse than this (8e-7 on the
# bar of 1000 x 1 x 1 segments, 8e-6 at 410k faces) go to the primal solver, whose solves are refined (the dual's
# Green's functions are not)
_STATS: contextvars.ContextVar[dict | None] = contextvars.ContextVar("bbw_stats", default=None)


@contextlib.contextmanager
def solve_stats() -> Iterator[dict]:
    """A dict that the weights solved inside the block fill (for benchmarks): ``solver`` (the one that ran),
    ``iterations`` (its solves) and ``kkt`` (``Qff, B, X, A``, what :func:`.kkt.check_kkt` checked), of the last
    solve; empty where the unbounded optimum was feasible."""
    stats: dict = {}
    token = _STATS.set(stats)
    try:
        yield stats
    finally:
        _STATS.reset(token)


def biharmonic_dual(V, F, handles, *, cache_dir=None) -> np.ndarray:
    """Unconstrained biharmonic weights (m, k): the same energy and handle values as :func:`bbw_dual`, no bounds.

    One sparse solve ``Q_ff X = -Q_fH H``. Rows sum to 1 by themselves (``Q 1 = 0``), but weights may leave
    [0, 1] (they overshoot and go negative away from their handle); handle rows are exact 0/1.
    """
    return cached(V, F, handles, "biharmonic_dual", cache_dir, lambda: _biharmonic(V, F, handles))


def bbw_dual(V, F, handles, *, solver: str = "active-set", cache_dir=None) -> np.ndarray:
    """Bounded biharmonic weights (m, k) on the dual graph of (V, F): the optimum of the coupled QP (:mod:`.problem`).

    Parameters
    ----------
    V : (n, 3) vertices
    F : (m, 3) triangles or (m, 4) tetrahedra
    handles : list of k arrays of element indices, pairwise disjoint, each non-empty
    solver : ``"active-set"`` (default: picks ``"dual-active-set"`` or ``"primal-active-set"``), ``"clarabel"`` or
        ``"osqp"`` (see :mod:`lieshape.deform.bbw`); all return the optimum of the same coupled QP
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
    return cached(V, F, handles, "bbw_dual", cache_dir, lambda: _bbw(V, F, handles, solver))


def biharmonic_energy(V, F, W) -> np.ndarray:
    """Per-column biharmonic energy ``1/2 w_j^T L M^-1 L w_j`` of weights W (m, k) on the dual graph: (k,)."""
    L, M = dual_laplacian(V, F)
    W = np.asarray(W, dtype=float)
    if W.ndim != 2 or W.shape[0] != L.shape[0]:
        raise LieshapeError(f"weights must have shape ({L.shape[0]}, k), got {W.shape}")
    LW = L @ W
    return 0.5 * np.einsum("ij,ij->j", LW, LW / M.diagonal()[:, None])


def _biharmonic(V, F, handles) -> np.ndarray:
    P = Problem(V, F, handles)
    if P.k == 1:
        return np.ones((P.m, 1))
    if not len(P.free):
        return P.assemble(np.zeros((0, P.k)))
    solve = SparseSolver(P.Qff).solve
    return P.assemble(P.refined(solve, solve(-P.B)))


def _bbw(V, F, handles, solver: str) -> np.ndarray:
    P = Problem(V, F, handles)
    if P.k == 1 or len(P.free) == 0:
        return P.assemble(np.ones((len(P.free), P.k)))
    if solver in REFERENCE_SOLVERS:
        return P.assemble(clean(solve_reference(P.Qff, P.B, solver)))
    max_entries = None
    auto = solver == "active-set"
    if auto:
        solver = "dual-active-set" if P.k <= _DUAL_MAX_HANDLES else "primal-active-set"
        max_entries = _DUAL_MAX_ENTRIES
    green = green_functions(P.Qff) if solver == "dual-active-set" else None
    solve = (green or SparseSolver(P.Qff)).solve  # one factor serves X0 and the dual's Green's functions
    X0 = solve(-P.B)
    raw_error = row_error(X0)  # the accuracy of plain solves (the dual's Green's functions)
    refine = raw_error > REFINE_ABOVE  # ill-conditioned (large meshes): refine every solve through P.gradient
    if auto and raw_error > _DUAL_MAX_ROW_ERROR:
        solver = "primal-active-set"
    X0 = P.refined(solve, X0)
    tol = tolerance(row_error(X0))
    Xu = unit_rows(X0)
    if Xu.min() >= -tol:
        return P.assemble(clean(Xu, tol))  # the unbounded optimum is feasible, hence optimal
    X = None
    stats = _STATS.get()
    with status(f"BBW weights ({P.m} elements, {P.k} handles)", unit=" solves") as shown:
        solves = [0]

        def tick(text: str = "") -> None:
            solves[0] += 1
            shown(text)

        if solver == "dual-active-set":
            try:
                X, A = solve_active_set(P.Qff, P.B, green=green, X0=X0, max_entries=max_entries, log=tick)
                tol = max(tol, raw_error)  # only as accurate as its plain solves
            except WorkingSetTooLarge:
                X = None
        if X is None:
            X, A = solve_primal(P.Qff, P.B, X0, log=tick, gradient=P.gradient if refine else None)
            solver = "primal-active-set"
    if stats is not None:
        stats.update(solver=solver, iterations=solves[0], kkt=(P.Qff, P.B, X, A))
    check_kkt(P.Qff, P.B, X, A, tol=max(KKT_TOL, tol))
    return P.assemble(clean(X, tol))
