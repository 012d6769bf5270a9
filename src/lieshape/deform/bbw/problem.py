"""The bounded biharmonic weights QP on the dual graph (thesis sec. 3.4; Jacobson et al. 2011).

Every element (triangle or tetrahedron) gets one weight per handle. With ``L, M = dual_laplacian(V, F)`` and the
biharmonic energy matrix ``Q = L M^-1 L`` (``w^T Q w`` ~ ``int (Delta w)^2``), the k weight columns solve ONE coupled
quadratic programme

    minimise    sum_j 1/2 w_j^T Q w_j
    subject to  w_j = 1 on handle j's elements, w_j = 0 on the other handles' elements,
                0 <= w_j <= 1                       (bounds),
                sum_j w_j = 1 at every element      (partition of unity).

The handle elements' variables are fixed, so they are eliminated first (:class:`Problem`): with ``f`` the free
elements and ``H`` the (handles x k) 0/1 block, each free column ``x_j`` enters as ``1/2 x_j^T Q_ff x_j + x_j^T
(Q_fH H)_j``. Given the partition of unity, ``w <= 1`` follows from ``w >= 0``. Every solver starts from the
unconstrained optimum, the biharmonic solution ``X0 = -Q_ff^-1 Q_fH H``; its rows already sum to one (``Q 1 = 0``),
and if it is >= 0 it is the answer.

Accuracy at scale: ``Q_ff = A^T A`` with ``A = M^-1/2 L_f`` (the rows of the free elements' columns of L), so the
normal equations square the condition of A: at 410k faces on the bar (cond(Q_ff) ~ 1e11) a backward-stable solve
is off by ~1e-5 in the smooth low modes, and its rows sum to 1 only to 8e-6. :meth:`Problem.refined` corrects a
solve with the gradient computed through A (``A^T (A x + c)``, corrected semi-normal equations): one step takes
that error to 5e-11. :func:`tolerance` turns what is left (the row sums' error, an a-posteriori measure of
the solves' accuracy) into the feasibility tolerance the solvers and the clean-up use: ``FEAS_TOL`` or more where
the solves are less accurate than that, never a violation hidden below the solves' own error.

Clean-up (:func:`clean`): the solvers satisfy the constraints to their tolerance. The returned weights are clipped
to [0, 1] and each row renormalised to sum 1, but only after checking that no constraint was violated by more than
``CLEANUP_TOL``; a larger violation raises instead of being hidden. Handle rows are exact 0/1.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from ...errors import LieshapeError, NumericalError
from ...meshes.dual_laplacian import dual_laplacian

__all__ = [
    "CLEANUP_TOL",
    "FEAS_TOL",
    "Problem",
    "check_handles",
    "clean",
    "handle_arrays",
    "row_error",
    "tolerance",
    "unit_rows",
]

CLEANUP_TOL = 1e-6  # a constraint violated by more than this is a failed solve, not rounding to be clipped away
FEAS_TOL = 1e-7  # x < -FEAS_TOL is a violated bound: the accuracy of the linear solves themselves at 100k elements
TOL_MARGIN = 10.0  # the feasibility tolerance is at least this multiple of the solves' measured error
REFINE_ABOVE = 1e-12  # refine a solve whose rows sum to 1 only to worse than this
REFINE_STEPS = 3  # at most this many refinement steps (one is enough up to ~1M faces)
_NOT_A_LIST = "handles must be a list of arrays of element indices (one array per handle)"


class Problem:
    """The coupled QP after eliminating the handle elements: free elements ``free``, ``Qff`` and ``B`` (n_free, k)."""

    def __init__(self, V, F, handles):
        V = np.asarray(V, dtype=float)
        F = np.asarray(F)
        L, M = dual_laplacian(V, F)
        self.m = m = L.shape[0]
        self.handles = check_handles(handles, m)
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
        # the factor of Qff = A^T A and B = A^T c, for gradients as accurate as L itself (see the module docstring)
        As = (sp.diags(1.0 / np.sqrt(M.diagonal() * self.scale)) @ L).tocsc()
        self.A = As[:, self.free].tocsr()
        self.c = np.asarray(As[:, fixed] @ Hb)

    def gradient(self, X: np.ndarray) -> np.ndarray:
        """``Qff X + B`` computed as ``A^T (A X + c)``: without the rounding of the formed product Q."""
        return np.asarray(self.A.T @ (self.A @ X + self.c))

    def refined(self, solve, X: np.ndarray) -> np.ndarray:
        """X (a solve of ``Qff X = -B`` with ``solve``, Qff's factor) corrected with :meth:`gradient` until its rows
        sum to 1 to ``REFINE_ABOVE`` or stop improving (at most ``REFINE_STEPS`` steps)."""
        err = row_error(X)
        for _ in range(REFINE_STEPS):
            if err <= REFINE_ABOVE:
                break
            Y = X - solve(self.gradient(X))
            new = row_error(Y)
            if not new < err:
                break
            X, err = Y, new
        return X

    def assemble(self, X: np.ndarray) -> np.ndarray:
        """The weights (m, k): X on the free elements, the handles' 0/1 rows on theirs."""
        W = np.zeros((self.m, self.k))
        W[self.free] = X
        W[self.fixed] = self.Hb
        return W


def row_error(X: np.ndarray) -> float:
    """How far the rows of X are from summing to 1 (the exact solves' rows do)."""
    return float(np.abs(X.sum(axis=1) - 1.0).max(initial=0.0))


def tolerance(error: float) -> float:
    """The feasibility tolerance for solves whose rows sum to 1 only to ``error`` (:func:`row_error`, before the
    rows are shifted): ``FEAS_TOL``, or ``TOL_MARGIN`` times the error where the solves are less accurate than that."""
    return max(FEAS_TOL, TOL_MARGIN * error)


def unit_rows(X: np.ndarray) -> np.ndarray:
    """X with each row shifted (equally over its k entries) to sum to exactly 1.

    The solves' rows sum to 1 (or 0) only to the conditioning of Q_ff, not to their residual (see the module
    docstring); the exact solution's rows sum to 1, so the shift moves X towards it."""
    return X + (1.0 - X.sum(axis=1, keepdims=True)) / X.shape[1]


def handle_arrays(handles) -> list[np.ndarray]:
    """Each handle as a flat array (not yet checked); raises unless ``handles`` is a list of arrays."""
    if isinstance(handles, np.ndarray) and handles.ndim == 1:
        raise LieshapeError(_NOT_A_LIST)
    try:
        return [np.asarray(h).reshape(-1) for h in handles]
    except TypeError:
        raise LieshapeError(_NOT_A_LIST) from None


def check_handles(handles, m: int) -> list[np.ndarray]:
    """Each handle's sorted unique element indices, checked: integers in [0, m), non-empty, pairwise disjoint."""
    hs = handle_arrays(handles)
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


def clean(X: np.ndarray, tol: float = FEAS_TOL) -> np.ndarray:
    """Clip to [0, 1] and renormalise rows, after checking every constraint held to CLEANUP_TOL (or ``10 tol``, for
    solves less accurate than that: :func:`tolerance`)."""
    viol = max(-float(X.min()), float(X.max()) - 1.0, float(np.abs(X.sum(axis=1) - 1.0).max()), 0.0)
    limit = max(CLEANUP_TOL, TOL_MARGIN * tol)
    if not viol <= limit:
        raise NumericalError(f"QP solution violates the weight constraints by {viol:.3g} > {limit:g}")
    X = np.clip(X, 0.0, 1.0)
    return X / X.sum(axis=1, keepdims=True)
