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

__all__ = ["CLEANUP_TOL", "FEAS_TOL", "Problem", "check_handles", "clean", "handle_arrays"]

CLEANUP_TOL = 1e-6  # a constraint violated by more than this is a failed solve, not rounding to be clipped away
FEAS_TOL = 1e-7  # x < -FEAS_TOL is a violated bound: the accuracy of the linear solves themselves at 100k elements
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

    def assemble(self, X: np.ndarray) -> np.ndarray:
        """The weights (m, k): X on the free elements, the handles' 0/1 rows on theirs."""
        W = np.zeros((self.m, self.k))
        W[self.free] = X
        W[self.fixed] = self.Hb
        return W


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


def clean(X: np.ndarray) -> np.ndarray:
    """Clip to [0, 1] and renormalise rows, after checking every constraint held to CLEANUP_TOL."""
    viol = max(-float(X.min()), float(X.max()) - 1.0, float(np.abs(X.sum(axis=1) - 1.0).max()), 0.0)
    if not viol <= CLEANUP_TOL:
        raise NumericalError(f"QP solution violates the weight constraints by {viol:.3g} > {CLEANUP_TOL:g}")
    X = np.clip(X, 0.0, 1.0)
    return X / X.sum(axis=1, keepdims=True)
