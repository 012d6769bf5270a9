"""Sumner & Popovic 2004 deformation transfer, the classic baseline (``--method sumner``).

Source deformation gradients S_j = V~_P1,j V~_P0,j^-1 with V~ = [v2 - v1, v3 - v1, v4 - v1] and the fourth
vertex v4 = v1 + n / sqrt(|n|) (n the unnormalised normal; tets use their own fourth vertex). The target's vertices
and, for triangles, one fourth vertex per face are the unknowns x; its gradients T_i(x) = V~_Q1,i V~_Q0,i^-1 are
linear in x, and

    min_x  sum_i n_i || T_i(x) - S_i~ ||_F^2 ,   S_i~ = sum_j c_ij S_j  (the correspondence's rows; S_i for registered)

(n_i the correspondence's ``row_weights``, 1 when it has none: with pairs (i, j) of equal weight this is Sumner's
least squares over the correspondence pairs, sum_(i,j) ||T_i - S_j||^2, up to a constant)

has the normal equations A^T A x = A^T s, the same matrix for x, y and z, factored once (one vertex per connected
component pinned for the translation). Translation: as for the Lie transfer, the area-weighted mean of the target
centroids follows the source displacement, here in world coordinates (as Sumner's gradients are).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..elements.edge_frames import edge_frames
from ..errors import LieshapeError
from ..linalg.cholesky import SparseSolver
from ..meshes.dual_laplacian import element_measures
from ..meshes.reconstruct import _components
from .correspondence import references, size_ratio
from .registration import gradient_operator

__all__ = ["SumnerTransfer", "sumner_frames"]


def sumner_frames(corners: np.ndarray) -> np.ndarray:
    """V~ (m, 3, 3): columns v2 - v1, v3 - v1, v4 - v1 with Sumner's fourth vertex for triangles."""
    return edge_frames(corners, normal="sqrt")


class SumnerTransfer:
    """``SumnerTransfer(P0, F_P, Q0, F_Q, correspondence=None)``; ``transfer(P1)`` -> target vertices (n_Q, 3)."""

    method = "sumner"

    def __init__(self, source_ref, source_faces, target_ref, target_faces, *, correspondence=None):
        self.VP0, self.FP, self.VQ0, self.FQ, correspondence, _ = references(
            source_ref, source_faces, target_ref, target_faces, correspondence
        )
        self.C = correspondence.matrix.tocsr()
        m, k = self.FQ.shape
        n = len(self.VQ0)
        tri = k == 3
        self._P0inv = np.linalg.inv(sumner_frames(self.VP0[self.FP]))
        A, idx = gradient_operator(self.VQ0, self.FQ)
        N = A.shape[1]
        self.AT = A.T.tocsr()
        if correspondence.row_weights is not None:  # least squares over the pairs: face i counted once per pair
            self.AT = (self.AT @ sp.diags(np.repeat(correspondence.row_weights, 3))).tocsr()
        K = (self.AT @ A).tocsr()
        used = np.zeros(N, dtype=bool)
        used[idx.ravel()] = True
        labels = _components(n, self.FQ)
        pinned = ~used  # unreferenced vertices keep their rest position
        anchors = []
        self._groups = []
        for c in np.unique(labels[self.FQ[:, 0]]):
            members = np.flatnonzero(labels == c)
            members = members[used[members]]
            pinned[members[0]] = True
            anchors.append(members[0])
            faces = np.flatnonzero(labels[self.FQ[:, 0]] == c)
            extra = n + faces if tri else np.zeros(0, dtype=np.int64)
            self._groups.append((np.concatenate([members, extra]), faces))
        self._anchors = np.array(anchors, dtype=np.int64)
        self._free = np.flatnonzero(~pinned)
        self._solver = SparseSolver(K[self._free][:, self._free])
        self.N, self.n, self.m = N, n, m
        self._area = element_measures(self.VQ0, self.FQ)
        self._cQ0 = self.VQ0[self.FQ].mean(axis=1)
        self._cP0 = self.VP0[self.FP].mean(axis=1)
        self._sigma = size_ratio(self.VP0, self.FP, self.VQ0, self.FQ)
        self._x0 = np.zeros((N, 3))
        self._x0[:n] = self.VQ0

    def gradients(self, source_pose) -> np.ndarray:
        """Source deformation gradients S_j (m_P, 3, 3) of a pose."""
        return sumner_frames(np.asarray(source_pose, dtype=float)[self.FP]) @ self._P0inv

    def __call__(self, source_pose) -> np.ndarray:
        V1 = np.asarray(source_pose, dtype=float)
        if V1.shape != self.VP0.shape:
            raise LieshapeError(f"source pose has {V1.shape[0]} vertices, the source reference {len(self.VP0)}")
        S = (self.C @ self.gradients(V1).reshape(-1, 9)).reshape(-1, 3, 3)  # S~_i
        s = np.swapaxes(S, 1, 2).reshape(-1, 3)  # row (i, r), column c: S~_i[c, r]
        rhs = self.AT @ s
        x = self._x0.copy()
        x[self._anchors] = 0.0  # one vertex per component at 0 in the reduced system, shifted below
        x[self._free] = self._solver.solve(rhs[self._free])
        disp = self._sigma * (self.C @ (V1[self.FP].mean(axis=1) - self._cP0))
        for members, faces in self._groups:
            a = self._area[faces]
            want = a @ (self._cQ0[faces] + disp[faces]) / a.sum()
            have = a @ x[self.FQ[faces]].mean(axis=1) / a.sum()
            x[members] += want - have
        return x[: self.n]
