"""Deformation transfer and pose transfer in M^n (thesis ch. 4, Alg. 3 and 4): setup once, then one call per pose.

``DeformationTransfer(P0, F_P, Q0, F_Q, correspondence=None, method="lie")``; ``transfer(P1)`` -> target vertices.

Registered meshes (one connectivity, no correspondence given): every element's deformation is carried in its own
canonical frame (``frame_relative``: M_Q1 = exp(log(M_P1 M_P0^-1)) M_Q0, computed as the group product it equals).
``method="rotation-only"`` keeps only the SE(3) part of that tangent (Shabayek et al. 2017: Q0's shear and scale
stay). ``pose=True`` is pose transfer (sec. 4.3.1): the difference between the references moved onto each pose.
Pose transfer is equivariant under similarities of the target reference: with g = argmin_{sigma, R, b} sum_v
|sigma R p0_v + b - q0_v|^2 the similarity that best maps the source reference's vertices onto the target's
(Umeyama, ``fit_similarity``), the result is Q1 = g(T(P0, P1, g^-1 Q0)), T the frame-relative pose transfer
M_Q1 = M_Q0 M_P0^-1 M_P1. So a target that is a turned, scaled, moved copy g P0 of the source reference gets the same
copy g P1 of every pose (T alone carries the whole turn in each element's own frame, which conjugates it by the
element's pose rotation); a pose that is a similarity h P0 of the source gets g h g^-1 Q0.

Different meshes (a ``Correspondence`` from markers: Alg. 4's weight-space matching, or Sumner & Popovic's
closest-point pairs, many-to-one and one-to-many): target face i takes the deformation of its source faces C_i. How
a tangent moves from a source face's frame to a target face's frame, precisely: the source face j deforms by the
linear map G_j = F_P1,j F_P0,j^-1 (edge frames [e1, e2, unit normal]; tets [e1, e2, e3]). It is conjugated by the
rotation R between the meshes (the identity: both stand the same way, as in Sumner's world-space transfer; with
``align=True`` the similarity that best maps the source markers onto the target's, Umeyama, for a target that stands
turned), G~ = R G_j R^T, and applied to the target face: Y_ij = G~ Q0_i. The moved tangent is the right-trivialised
d_ij = log(M_Y M_Q0,i^-1) at the target face, so M_Q1,i = exp(d_ij) M_Q0,i = M_Y when C_i is one face; several faces
are averaged in the Lie algebra, a_i = sum_j w_ij d_ij (rotation parts put on the branch nearest the heaviest one),
M_Q1,i = exp(a_i) M_Q0,i. With Q0 = P0 and C_i = {i} this is exactly the registered transfer. ``rotation-only`` uses
the polar rotation of G~ instead of G~.

Why one R for the whole mesh and not a rotation per face pair (e.g. the smallest one aligning their normals): a
bend or twist is a smooth field of world rotations, and conjugating it by the facet-scale tilt between a coarse
and a fine face tilts each face's rotation axis. Measured (coarse cylinder 504 faces -> fine 1968, 11 markers, bent
by 90 degrees): per-pair normal alignment 3.7 % max error of the bounding-box diagonal, R = identity 0.86 % (Sumner
0.90 %); even R fitted to the marker faces' centroids, a few degrees off, gave 2.6 %.

Positions: every element's centroid moves by its source displacement carried the same way (frame-relative and
scaled by the size ratio for registered meshes; rotated by R and scaled by the similarity's scale otherwise); the
Poisson reconstruction on Q0 (factored once) places the mesh by those centroids, area-weighted.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..elements import decode, encode, group_of
from ..elements.edge_frames import edge_frames
from ..errors import LieshapeError
from ..groups.parallel import LAUNCH
from ..groups.se3 import nearest_rotation
from ..meshes.dual_laplacian import element_measures
from ..meshes.fast_frames import FastPoisson
from ..meshes.reconstruct import PoissonReconstructor
from ..meshes.unwrap import nearest_branch
from ..registry import TRANSFER
from ._marker_kernel import single_face_corners
from .correspondence import Correspondence, references, size_ratio
from .frame_relative import FrameRelative

__all__ = ["METHODS", "DeformationTransfer", "fit_similarity"]


def fit_similarity(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, float, np.ndarray]:
    """The rotation R, scale sigma and shift that best map points a (n, 3) onto b (n, 3) in least squares,
    b ~ sigma R a + shift (Umeyama 1991; R a proper rotation)."""
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    a0, b0 = a - ca, b - cb
    U, S, Vt = np.linalg.svd(b0.T @ a0)
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    R = U @ D @ Vt
    sigma = float(np.trace(np.diag(S) @ D) / max(np.einsum("ij,ij->", a0, a0), 1e-300))
    return R, sigma, cb - sigma * R @ ca


METHODS = TRANSFER.subset("lie", "rotation-only")


class DeformationTransfer:
    """Transfer source poses (deformations of P0) onto the target reference Q0; setup once, then per pose."""

    def __init__(
        self,
        source_ref,
        source_faces,
        target_ref,
        target_faces,
        *,
        correspondence: Correspondence | None = None,
        method: str = "lie",
        pose: bool = False,
        align: bool = False,
    ):
        TRANSFER.check(method, among=METHODS)
        self.method = method
        self.align = bool(align)
        self.VP0, self.FP, self.VQ0, self.FQ, correspondence, same = references(
            source_ref, source_faces, target_ref, target_faces, correspondence
        )
        self.correspondence = correspondence
        self.pose = bool(pose)
        self.registered = same and correspondence.is_identity
        if self.pose and not self.registered:
            raise LieshapeError("pose transfer needs registered meshes (one connectivity, no markers)")
        self.group = group_of(self.FQ.shape[1])
        self._rec = FastPoisson(PoissonReconstructor(self.VQ0, self.FQ), element_measures(self.VQ0, self.FQ))
        P0, Q0 = self.VP0[self.FP], self.VQ0[self.FQ]
        if self.registered:
            mode = "pose" if self.pose else ("transfer" if method == "lie" else "rotation-only")
            if self.pose:  # T on the target reference brought onto the source's, then moved back (module docstring)
                self._similarity = fit_similarity(self.VP0, self.VQ0)
                R, sigma, shift = self._similarity
                Q0 = (((self.VQ0 - shift) @ R) / sigma)[self.FQ]
            self._frame_relative = FrameRelative(P0, Q0, mode)
            self._corners = np.empty(Q0.shape)  # the kernel's output, reused per pose
            return
        self._setup_general(P0, Q0, correspondence.matrix.tocoo())

    # ---------------------------------------------------------------------------------------------- markers

    def _setup_general(self, P0: np.ndarray, Q0: np.ndarray, C: sp.coo_matrix) -> None:
        order = np.lexsort((-C.data, C.row))  # per target face, heaviest match first
        self._i, self._j, self._w = C.row[order], C.col[order], C.data[order]
        self._single = self.correspondence.is_single
        self._cP0 = P0.mean(axis=1)
        self._cQ0 = Q0.mean(axis=1)
        R, self._sigma = self._alignment()
        self._Rg = R
        self._kernel_tables = None  # the fused kernel's, on first use
        self._F0inv = np.linalg.inv(edge_frames(P0))
        EQ = np.swapaxes(Q0[:, 1:] - Q0[:, :1], 1, 2)[self._i]  # (nnz, 3, d) target rest edges
        self._RtE = R.T @ EQ  # R^T E_Q0
        self._B = self._F0inv[self._j] @ self._RtE  # F_P0^-1 R^T E_Q0
        if not self._single:  # for the averaging in the Lie algebra, over the rows of several entries only
            counts = np.bincount(self._i, minlength=len(Q0))
            several = counts[self._i] > 1
            self._one = (np.flatnonzero(~several), self._i[~several])  # (entry, row) of the one-entry rows
            self._many_rows = np.flatnonzero(counts > 1)
            self._many = np.flatnonzero(several)
            self._local = np.searchsorted(self._many_rows, self._i[self._many])  # row among _many_rows
            first = np.r_[0, np.flatnonzero(np.diff(self._local)) + 1]  # the heaviest entry of each row
            self._head = np.repeat(first, np.diff(np.r_[first, len(self._local)]))  # ... for every entry
            self._mQ0 = encode(Q0[self._many_rows])

    def _alignment(self) -> tuple[np.ndarray, float]:
        """The rotation and scale between the meshes. ``align=False``: the identity (both stand the same way, as
        Sumner's world-space gradients assume) and the square (cube) root of the area (volume) ratio; with
        ``align=True``, the similarity fitted to the marker positions (Umeyama)."""
        corr = self.correspondence
        sigma = size_ratio(self.VP0, self.FP, self.VQ0, self.FQ)
        if not self.align:
            return np.eye(3), sigma
        if corr.source_points is None or len(corr.source_points) < 3:
            raise LieshapeError("align=True needs at least 3 marker pairs in the correspondence")
        R, scale, _ = fit_similarity(corr.source_points, corr.target_points)
        return R, scale

    def _general_corners(self, V1: np.ndarray) -> np.ndarray:
        """The transferred corners for a correspondence: one source face per target face and ``lie`` by the fused
        kernel (``_marker_kernel``), the others by ``_general_corners_reference``."""
        if not (self._single and self.method == "lie"):
            return self._general_corners_reference(V1)
        if self._kernel_tables is None:
            self._kernel_tables = (
                np.ascontiguousarray(self.FP, dtype=np.int64),
                np.ascontiguousarray(self._j, dtype=np.int64),
                np.ascontiguousarray(self._B, dtype=float),
                np.ascontiguousarray(self._Rg, dtype=float),
                float(self._sigma),
                np.ascontiguousarray(self._cP0, dtype=float),
                np.ascontiguousarray(self._cQ0[self._i], dtype=float),
            )
            self._general_out = np.empty((len(self.FQ), self.FQ.shape[1], 3))
        V1 = np.ascontiguousarray(V1, dtype=float)
        with LAUNCH:
            return single_face_corners(V1, *self._kernel_tables, self._general_out)

    def _general_corners_reference(self, V1: np.ndarray) -> np.ndarray:
        """The transferred corners in numpy (module docstring), for every correspondence and method."""
        P1 = V1[self.FP]
        F1 = edge_frames(P1)  # (m_P, 3, 3)
        R = self._Rg
        if self.method == "lie":
            edges = R @ (F1[self._j] @ self._B)  # R F_P1 F_P0^-1 R^T E_Q0: (nnz, 3, d)
        else:
            Rj = nearest_rotation(F1 @ self._F0inv)  # polar rotation of G_j
            edges = R @ (Rj[self._j] @ self._RtE)
        disp = self._sigma * ((P1.mean(axis=1)[self._j] - self._cP0[self._j]) @ R.T)
        m, k = len(self.FQ), self.FQ.shape[1]
        if self._single:
            e = np.swapaxes(edges, 1, 2)
            c = self._cQ0 + disp
        else:
            e = self._averaged_edges(edges)
            c = self._cQ0 + np.stack([np.bincount(self._i, self._w * disp[:, a], m) for a in range(3)], axis=1)
        u0 = c - e.sum(axis=1) / k
        return np.concatenate([u0[:, None], u0[:, None] + e], axis=1)

    def _averaged_edges(self, edges: np.ndarray) -> np.ndarray:
        """Average the moved tangents d_ij = log(M_Y M_Q0,i^-1) of each target face in the Lie algebra (faces of
        one entry take its edges as they are: exp(log(M_Y M_Q0^-1)) M_Q0 = M_Y)."""
        G = self.group
        out = np.empty((len(self.FQ), edges.shape[2], 3))
        entry, row = self._one
        out[row] = np.swapaxes(edges[entry], 1, 2)
        sub = edges[self._many]
        Y = np.concatenate([np.zeros((len(sub), 1, 3)), np.swapaxes(sub, 1, 2)], axis=1)
        mQ = self._mQ0.take(self._local)
        d = G.log(G.compose(encode(Y), G.inverse(mQ)))
        d[:, :3] = nearest_branch(d[:, :3], d[self._head, :3])
        w, r = self._w[self._many], len(self._many_rows)
        a = np.stack([np.bincount(self._local, w * d[:, c], r) for c in range(G.dim)], axis=1)
        X = decode(G.compose(G.exp(a), self._mQ0))
        out[self._many_rows] = X[:, 1:] - X[:, :1]
        return out

    # ---------------------------------------------------------------------------------------------- per pose

    def corners(self, source_pose) -> np.ndarray:
        """Corners (m_Q, k, 3) of the transferred target elements, each placed on its own."""
        V1 = np.asarray(source_pose, dtype=float)
        if V1.shape != self.VP0.shape:
            raise LieshapeError(f"source pose has {V1.shape[0]} vertices, the source reference {len(self.VP0)}")
        if self.registered:
            corners = self._frame_relative.corners(V1, self.FP, out=self._corners)
            if self.pose:
                R, sigma, shift = self._similarity
                return sigma * corners @ R.T + shift
            return corners
        return self._general_corners(V1)

    def __call__(self, source_pose) -> np.ndarray:
        """Target vertices (n_Q, 3) for one source pose (n_P, 3) (pose transfer: the posed source)."""
        return self._rec(self.corners(source_pose))
