"""Vertices from per-element positions (thesis sec. 3.3.1 and a Poisson alternative).

Input of every reconstruction: the corner positions P (m, k, 3) of the elements placed independently (decoded from
their points of M), as produced by ``MeshTangent.corners``. Hard vertex constraints are optional.

- ``LeastSquaresReconstructor`` is the thesis' sum_i ||T_i X_i - Y||^2. Each residual column involves one vertex
  only, so it separates per vertex: x_v = (sum_{i ∋ v} W_i)^-1 sum_{i ∋ v} W_i p_{i,v}, with W_i = L_i^T L_i and L_i
  the linear part of T_i (the map of element i onto the canonical element). A weighted average of the corners.
- ``PoissonReconstructor`` matches per-element gradients: min_x sum_i w_i ||B_i x_i - B_i P_i||^2 with B_i the rest
  element's gradient operator (3 x k; in-plane for triangles) and w_i its rest area / volume. The normal matrix
  K = sum_i w_i S_i^T B_i^T B_i S_i (the cotangent Laplacian) is factored once per (mesh, constraint set); each frame
  costs one sparse product R @ P (R = sum_i w_i S_i^T B_i^T B_i, precomputed) and one solve. Without constraints the
  translation of each connected component is fixed in the least-squares sense by the corners themselves.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from ..errors import LieshapeError, NumericalError
from ..linalg.cholesky import SparseSolver


def _gradient_blocks(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rest corners X (m, k, 3) -> gradient operators B (m, 3, k) and weights (area / volume) (m,)."""
    k = X.shape[1]
    E = np.swapaxes(X[:, 1:] - X[:, :1], 1, 2)  # (m, 3, k-1) edge columns
    if k == 4:
        Dinv = np.linalg.inv(E)  # rows: gradients of the barycentric coordinates 1..3
        grads = np.swapaxes(Dinv, 1, 2)  # (m, 3, 3) columns
        w = np.abs(np.linalg.det(E)) / 6.0
    else:
        gram = np.swapaxes(E, 1, 2) @ E  # (m, 2, 2)
        grads = E @ np.linalg.inv(gram)  # (m, 3, 2): in-plane gradients of barycentric 1, 2
        w = 0.5 * np.sqrt(np.maximum(np.linalg.det(gram), 0.0))
    B = np.concatenate([-grads.sum(axis=2, keepdims=True), grads], axis=2)
    return B, w


def _components(n: int, F: np.ndarray) -> np.ndarray:
    k = F.shape[1]
    rows = np.repeat(F[:, 0], k - 1)
    cols = F[:, 1:].ravel()
    A = sp.coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))
    return connected_components(A, directed=False)[1]


class PoissonReconstructor:
    """Gradient-domain reconstruction on the rest mesh (V, F); factor once, call per frame."""

    name = "poisson"

    def __init__(self, V, F, constrained=None):
        V = np.asarray(V, dtype=float)
        F = np.asarray(F, dtype=np.int64)
        n, (m, k) = len(V), F.shape
        B, w = _gradient_blocks(V[F])
        blocks = w[:, None, None] * (np.swapaxes(B, 1, 2) @ B)  # (m, k, k)
        rows = np.repeat(F, k, axis=1).ravel()
        corners = np.arange(m * k).reshape(m, k)
        K = sp.coo_matrix((blocks.ravel(), (rows, np.tile(F, (1, k)).ravel())), shape=(n, n)).tocsr()
        self.R = sp.coo_matrix((blocks.ravel(), (rows, np.tile(corners, (1, k)).ravel())), shape=(n, m * k)).tocsr()
        self.F, self.n, self.weights = F, n, w
        used = np.zeros(n, dtype=bool)
        used[F.ravel()] = True
        self.constrained = np.unique(np.asarray([] if constrained is None else constrained, dtype=np.int64))
        if self.constrained.size and (self.constrained.min() < 0 or self.constrained.max() >= n):
            raise LieshapeError("constrained vertex index out of range")
        labels = _components(n, F)
        self._labels = labels
        pinned = np.zeros(n, dtype=bool)
        pinned[self.constrained] = True
        pinned[~used] = True  # unreferenced vertices keep the value given for them
        self._free_components = []
        for c in np.unique(labels[used]):
            members = np.flatnonzero((labels == c) & used)
            if not pinned[members].any():  # fix the translation kernel: pin one vertex, shift afterwards
                pinned[members[0]] = True
                self._free_components.append(members)
        self.pinned = np.flatnonzero(pinned)
        self.free = np.flatnonzero(~pinned)
        self._K_fp = K[self.free][:, self.pinned]
        self._R_free = self.R[self.free]  # the free rows only: one product per frame, no gather
        self._solver = SparseSolver(K[self.free][:, self.free])

    # ---- the fast path: the pieces of __call__, for kernels that form the right-hand side themselves -------------

    @property
    def free_components(self) -> list[np.ndarray]:
        """Vertex ids of each connected component without a constrained vertex: one of its vertices is pinned
        (at 0) to fix the translation, and the component is placed afterwards (``placement``)."""
        return self._free_components

    @property
    def coupling(self) -> sp.csr_matrix:
        """K_fp (n_free x n_pinned, columns in ``pinned`` order): rhs = R_free @ P - K_fp @ x[pinned]."""
        return self._K_fp

    def solve_free(self, rhs: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """x_free = K_ff^-1 rhs for rhs (n_free, 3), with the factorisation made once. ``out`` (n_free, 3),
        C-contiguous float64, receives the solution without a new array when given (both must be distinct)."""
        return self._solver.solve(rhs, out)

    def placement(self, translation_weights=None) -> list[tuple]:
        """How each free component is placed: (members, corner weights (m k,), vertex weights (n,), total), so that
        its shift is (cw @ P - vw @ x) / total, the weighted mean of corner minus vertex over its corners with
        positive weight (all its corners, and from then on unit weights, if none has)."""
        F = self.F
        k = F.shape[1]
        wc = (
            np.ones(F.shape)
            if translation_weights is None
            else np.repeat(np.asarray(translation_weights, dtype=float)[:, None], k, axis=1)
        )
        plan = []
        for members in self._free_components:
            inside = np.isin(F, members)
            sel = inside & (wc > 0)
            if not sel.any():
                sel = inside
                wc = np.ones(F.shape)
            cw = np.where(sel, wc, 0.0).ravel()
            plan.append((members, cw, np.bincount(F.ravel(), weights=cw, minlength=self.n), float(wc[sel].sum())))
        return plan

    def __call__(self, corners: np.ndarray, values=None, previous=None, translation_weights=None) -> np.ndarray:
        """Corners (m, k, 3) -> vertices (n, 3). ``values`` (len(constrained), 3) are the constrained positions;
        ``translation_weights`` (m,) say how much each element's position counts when placing a free component."""
        P = np.asarray(corners, dtype=float).reshape(-1, 3)
        x = np.zeros((self.n, 3)) if previous is None else np.array(previous, dtype=float)
        if self.constrained.size:
            if values is None:
                raise LieshapeError("this reconstructor has constrained vertices: pass their positions")
            x[self.constrained] = values
        rhs = self._R_free @ P - self._K_fp @ x[self.pinned]
        x[self.free] = self._solver.solve(rhs)
        for members, cw, vw, total in self.placement(translation_weights):
            x[members] += (cw @ P - vw @ x) / total
        return x


class LeastSquaresReconstructor:
    """The thesis' least squares (sec. 3.3.1): a per-vertex weighted average of the element corners."""

    name = "ls"

    def __init__(self, V, F, constrained=None):
        self.F = np.asarray(F, dtype=np.int64)
        self.n = len(V)
        self.constrained = np.unique(np.asarray([] if constrained is None else constrained, dtype=np.int64))

    def __call__(self, corners: np.ndarray, values=None, previous=None, linear=None) -> np.ndarray:
        """Corners (m, k, 3) and the elements' linear parts ``linear`` (m, 3, 3) of T_i -> vertices (n, 3)."""
        P = np.asarray(corners, dtype=float)
        m, k = self.F.shape
        if linear is None:
            raise LieshapeError("least-squares reconstruction needs the elements' linear parts")
        W = np.swapaxes(linear, 1, 2) @ linear  # (m, 3, 3)
        idx = self.F.ravel()
        count = np.bincount(idx, minlength=self.n).astype(float)
        used = count > 0
        # Solve in residual form around the plain mean of each vertex's corner copies: sum_i W_i is badly
        # conditioned next to sliver elements (W_i = L_i^T L_i is nearly rank one), and the solve then only
        # perturbs a tiny correction instead of the position itself.
        mean = np.zeros((self.n, 3))
        np.add.at(mean, idx, P.reshape(-1, 3))
        mean[used] /= count[used, None]
        acc_W = np.zeros((self.n, 3, 3))
        acc_b = np.zeros((self.n, 3))
        np.add.at(acc_W, idx, np.repeat(W, k, axis=0))
        np.add.at(acc_b, idx, np.einsum("mij,mkj->mki", W, P - mean[self.F]).reshape(-1, 3))
        x = np.zeros((self.n, 3)) if previous is None else np.array(previous, dtype=float)
        try:
            x[used] = mean[used] + np.linalg.solve(acc_W[used], acc_b[used][..., None])[..., 0]
        except np.linalg.LinAlgError:
            raise NumericalError(
                "least-squares reconstruction: a vertex's weighted system is singular (its elements are so "
                "stretched that their metrics are rank-deficient in float64); try the poisson reconstruction"
            ) from None
        if self.constrained.size:
            if values is None:
                raise LieshapeError("this reconstructor has constrained vertices: pass their positions")
            x[self.constrained] = values
        return x


RECONSTRUCTORS = {"poisson": PoissonReconstructor, "ls": LeastSquaresReconstructor}


def make_reconstructor(name: str, V, F, constrained=None):
    if name not in RECONSTRUCTORS:
        raise LieshapeError(f"unknown reconstruction {name!r}; choose one of {', '.join(RECONSTRUCTORS)}")
    return RECONSTRUCTORS[name](V, F, constrained)
