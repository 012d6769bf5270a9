"""Frame-relative transfer of element maps in M^n: the closed forms behind Alg. 3 and sec. 4.3.1, and a fused kernel.

With M = (E, A, s) the map of an element onto the canonical one (eq. 2.1), source reference P0, source pose P1 and
target reference Q0 of one connectivity:

- deformation transfer:  M_Q1 = exp(D) M_Q0  with the right-trivialised D = log(M_P1 M_P0^-1);
- pose transfer:         M_Q1 = exp(D') M_P1 with D' = log(M_Q0 M_P0^-1) (the reference difference moved onto P1).

Since exp(log g) = g, both are plain group products: M_P1 M_P0^-1 M_Q0 and M_Q0 M_P0^-1 M_P1. (The thesis writes
Alg. 3 with the left-trivialised D = log(M_P0^-1 M_P1) and M_Q1 = M_Q0 exp(D); in this group that applies the
source faces' *world* rigid motions to the target, so a rotated copy of the source would not get the rotated copy
of each pose. The right-trivialised form carries each face's deformation in its own canonical frame, and the
three exactness checks of the transfer hold to rounding; with D' it is exactly the thesis' pose-transfer formula.)

Edges of an element in closed form (R the aligned rotation, V_m the upper-triangular aligned edge matrix of
``elements.frames``, so that edges = R^T V_m):

    deformation transfer:  edges_Q1 = (R_Q0^T R_P0) R_P1^T (V_Q0 V_P0^-1) V_P1
    rotation only:         edges_Q1 = (R_Q0^T R_P0) R_P1^T V_Q0              (shear and scale of Q0 kept)
    pose transfer:         edges_Q1 = R_P1^T (R_P0 R_Q0^T) V_P1 (V_P0^-1 V_Q0)

The bracketed factors depend on the references only and are computed once; per pose the kernel needs the aligned
frame of each P1 element (one Gram-Schmidt) and a few 3x3 products. Element positions: the centroid moves by the
source element's displacement expressed in its own frame, scaled by the elements' size ratio (s_P0 / s_Q0):
c_Q1 = c_Q0 + (s_P0 / s_Q0) R_Q0^T R_P0 (c_P1 - c_P0) (pose transfer: c_P1 + (s_P0 / s_P1) R_P1^T R_P0 (c_Q0 - c_P0)).
``reference_corners`` computes the same with the group operations of ``groups``; the tests hold the two together.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..elements import decode, encode, group_of
from ..elements.frames import aligned_frame
from ..errors import LieshapeError
from ..groups.kernel_cache import guard
from ..groups.kernels import aligned_axes

__all__ = ["MODES", "FrameRelative", "reference_corners"]

MODES = ("transfer", "rotation-only", "pose")


def _frames(corners: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Aligned rotations R (m, 3, 3), aligned edges V_m (m, d, d) and centroids (m, 3) of elements (m, k, 3)."""
    E, Vm, bad = aligned_frame(corners)
    if bad.any():
        raise LieshapeError(f"{int(bad.sum())} degenerate or inverted element(s), first {int(np.flatnonzero(bad)[0])}")
    return E[:, :3, :3], Vm, corners.mean(axis=1)


class FrameRelative:
    """Per-pose element corners (m, k, 3) of the transferred mesh, from the references set up once.

    ``FrameRelative(P0_corners, Q0_corners, mode)``; ``corners(VP1, F)`` for a source pose (or, for ``mode="pose"``,
    the posed source P1 onto which the reference difference is moved).
    """

    def __init__(self, P0: np.ndarray, Q0: np.ndarray, mode: str = "transfer"):
        if mode not in MODES:
            raise LieshapeError(f"unknown mode {mode!r}; choose one of {', '.join(MODES)}")
        P0 = np.asarray(P0, dtype=float)
        Q0 = np.asarray(Q0, dtype=float)
        if P0.shape != Q0.shape:
            raise LieshapeError(f"source and target references need the same elements: {P0.shape} vs {Q0.shape}")
        self.mode = mode
        self.k = P0.shape[1]
        RP, VP, self.cP0 = _frames(P0)
        RQ, VQ, self.cQ0 = _frames(Q0)
        inv = np.linalg.inv
        if mode == "pose":
            self.K1 = RP @ np.swapaxes(RQ, 1, 2)
            self.K2 = inv(VP) @ VQ
            self.rho = VP[:, 0, 0].copy()  # s_P0 / s_P1 = V_P1[0, 0] / V_P0[0, 0]: per pose, V_P1[0, 0] / rho
            self.offset = np.einsum("mij,mj->mi", RP, self.cQ0 - self.cP0)  # in P0's aligned frame
        else:
            self.K1 = np.swapaxes(RQ, 1, 2) @ RP
            self.K2 = VQ @ inv(VP) if mode == "transfer" else VQ.copy()
            self.rho = VQ[:, 0, 0] / VP[:, 0, 0]  # s_P0 / s_Q0 (s = C_11 / V_m,11)
            self.offset = np.zeros_like(self.cP0)
        self.K1 = np.ascontiguousarray(self.K1)
        self.K2 = np.ascontiguousarray(self.K2)
        self._mode = MODES.index(mode)

    def corners(self, V1: np.ndarray, F: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Corner positions (m, k, 3) of the transferred elements for the pose vertices V1 (n, 3)."""
        V1 = np.ascontiguousarray(V1, dtype=float)
        F = np.ascontiguousarray(F, dtype=np.int64)
        m = len(F)
        if F.shape != (len(self.K1), self.k):
            raise LieshapeError(f"pose has {F.shape} elements, the references {len(self.K1)} x {self.k}")
        if out is None:
            out = np.empty((m, self.k, 3))
        if self.k == 3 and self._mode < 2:  # the hot case, written out in scalars
            _tri_kernel(V1, F, self.K1, self.K2, self.rho, self.cP0, self.cQ0, self._mode, out)
            return out
        _kernel(V1, F, self.K1, self.K2, self.rho, self.cP0, self.cQ0, self.offset, self._mode, out)
        return out

    def _numpy(self, P1: np.ndarray) -> np.ndarray:
        R1, V1m, c1 = _frames(P1)
        R1t = np.swapaxes(R1, 1, 2)
        m, d = len(P1), self.k - 1
        pad = np.zeros((m, 3, d))  # a d x d block of the aligned frame, as 3 x d
        if self._mode == 2:
            pad[:, :d] = V1m @ self.K2
            edges = R1t @ (self.K1 @ pad)
            scale = V1m[:, 0, 0] / self.rho
            c = c1 + scale[:, None] * np.einsum("mij,mj->mi", R1t, self.offset)
        else:
            pad[:, :d] = self.K2 @ V1m if self._mode == 0 else self.K2
            edges = self.K1 @ (R1t @ pad)
            c = self.cQ0 + self.rho[:, None] * np.einsum("mij,mj->mi", self.K1, c1 - self.cP0)
        e = np.swapaxes(edges, 1, 2)  # (m, d, 3)
        u0 = c - e.sum(axis=1) / self.k
        return np.concatenate([u0[:, None], u0[:, None] + e], axis=1)


def reference_corners(P0, P1, Q0, mode: str = "transfer") -> np.ndarray:
    """The same corners by group operations: decode(M_P1 M_P0^-1 M_Q0) etc., centroids as in the module docstring."""
    P0, P1, Q0 = (np.asarray(x, dtype=float) for x in (P0, P1, Q0))
    G = group_of(P0.shape[1])
    mP0, mP1, mQ0 = encode(P0), encode(P1), encode(Q0)
    if mode == "transfer":
        M = G.compose(G.compose(mP1, G.inverse(mP0)), mQ0)
    elif mode == "pose":
        M = G.compose(G.compose(mQ0, G.inverse(mP0)), mP1)
    elif mode == "rotation-only":
        D = G.log(G.compose(mP1, G.inverse(mP0)))
        D[:, 6:] = 0.0
        M = G.compose(G.exp(D), mQ0)
    else:
        raise LieshapeError(f"unknown mode {mode!r}")
    X = decode(M)
    RP, cP = mP0.E[:, :3, :3], P0.mean(axis=1)
    RQ, cQ = mQ0.E[:, :3, :3], Q0.mean(axis=1)
    if mode == "pose":  # s_P0 / s_P1 times the frame change of the reference offset
        R1 = mP1.E[:, :3, :3]
        c = P1.mean(axis=1) + (mP0.s / mP1.s)[:, None] * np.einsum("mji,mjk,mk->mi", R1, RP, cQ - cP)
    else:  # s_P0 / s_Q0 times the source displacement in the target's frame
        c = cQ + (mP0.s / mQ0.s)[:, None] * np.einsum("mji,mjk,mk->mi", RQ, RP, P1.mean(axis=1) - cP)
    return X - X.mean(axis=1, keepdims=True) + c[:, None]


@njit(cache=True, inline="always")
def _axes(V, a, b, c):
    """``aligned_axes`` of the element with corners V[a], V[b], V[c] (first edges b - a, c - a)."""
    return aligned_axes(
        V[b, 0] - V[a, 0], V[b, 1] - V[a, 1], V[b, 2] - V[a, 2], V[c, 0] - V[a, 0], V[c, 1] - V[a, 1], V[c, 2] - V[a, 2]
    )


@njit(cache=True, fastmath=True)
def _kernel(V, F, K1, K2, rho, cP0, cQ0, offset, mode, out):  # pragma: no cover - compiled
    m, k = F.shape
    d = k - 1
    R = np.empty((3, 3))
    Vm = np.zeros((3, 3))
    W = np.zeros((3, 3))
    T = np.zeros((3, 3))
    edges = np.zeros((3, 3))
    c1 = np.empty(3)
    cn = np.empty(3)
    for i in range(m):
        p0 = F[i, 0]
        for a in range(3):
            c1[a] = 0.0
            for q in range(k):
                c1[a] += V[F[i, q], a]
            c1[a] /= k
        # aligned frame of the pose element: rows x, y, z (elements.frames)
        R[0, 0], R[0, 1], R[0, 2], R[1, 0], R[1, 1], R[1, 2], l1, dx, l2 = _axes(V, p0, F[i, 1], F[i, 2])
        R[2, 0] = R[0, 1] * R[1, 2] - R[0, 2] * R[1, 1]
        R[2, 1] = R[0, 2] * R[1, 0] - R[0, 0] * R[1, 2]
        R[2, 2] = R[0, 0] * R[1, 1] - R[0, 1] * R[1, 0]
        Vm[0, 0] = l1
        Vm[0, 1] = dx
        Vm[1, 1] = l2
        if d == 3:
            hx = V[F[i, 3], 0] - V[p0, 0]
            hy = V[F[i, 3], 1] - V[p0, 1]
            hz = V[F[i, 3], 2] - V[p0, 2]
            for r in range(3):
                Vm[r, 2] = R[r, 0] * hx + R[r, 1] * hy + R[r, 2] * hz
        # W (d x d) in the aligned frame, then edges = ... (3 x d)
        if mode == 0:  # K2 V_P1
            for r in range(d):
                for c in range(d):
                    acc = 0.0
                    for q in range(d):
                        acc += K2[i, r, q] * Vm[q, c]
                    W[r, c] = acc
        elif mode == 1:  # V_Q0
            for r in range(d):
                for c in range(d):
                    W[r, c] = K2[i, r, c]
        else:  # pose: K1 (3x3) [V_P1 K2; 0]: first V_P1 K2 into W
            for r in range(d):
                for c in range(d):
                    acc = 0.0
                    for q in range(d):
                        acc += Vm[r, q] * K2[i, q, c]
                    W[r, c] = acc
        if mode == 2:
            for r in range(3):  # T = K1 [W; 0]
                for c in range(d):
                    acc = 0.0
                    for q in range(d):
                        acc += K1[i, r, q] * W[q, c]
                    T[r, c] = acc
            for r in range(3):  # edges = R^T T
                for c in range(d):
                    acc = 0.0
                    for q in range(3):
                        acc += R[q, r] * T[q, c]
                    edges[r, c] = acc
            s = Vm[0, 0] / rho[i]  # s_P0 / s_P1
            for r in range(3):  # c = c1 + s R^T offset
                acc = 0.0
                for q in range(3):
                    acc += R[q, r] * offset[i, q]
                c1[r] = c1[r] + s * acc
        else:
            for r in range(3):  # T = R^T [W; 0]
                for c in range(d):
                    acc = 0.0
                    for q in range(d):
                        acc += R[q, r] * W[q, c]
                    T[r, c] = acc
            for r in range(3):  # edges = K1 T
                for c in range(d):
                    acc = 0.0
                    for q in range(3):
                        acc += K1[i, r, q] * T[q, c]
                    edges[r, c] = acc
            for r in range(3):  # c = cQ0 + rho K1 (c1 - cP0)
                acc = 0.0
                for q in range(3):
                    acc += K1[i, r, q] * (c1[q] - cP0[i, q])
                cn[r] = cQ0[i, r] + rho[i] * acc
            for r in range(3):
                c1[r] = cn[r]
        for a in range(3):
            tot = 0.0
            for c in range(d):
                tot += edges[a, c]
            u0 = c1[a] - tot / k
            out[i, 0, a] = u0
            for c in range(d):
                out[i, c + 1, a] = u0 + edges[a, c]


@njit(cache=True, fastmath=True)
def _tri_kernel(V, F, K1, K2, rho, cP0, cQ0, mode, out):  # pragma: no cover - compiled
    """Triangles, modes 0 (transfer) and 1 (rotation only): ``_kernel`` with every intermediate a scalar."""
    for i in range(F.shape[0]):
        a, b, c = F[i, 0], F[i, 1], F[i, 2]
        xx, xy, xz, yx, yy, yz, l1, dx, l2 = _axes(V, a, b, c)
        if mode == 0:  # W = K2 V_m, V_m = [[l1, dx], [0, l2]]
            w00 = K2[i, 0, 0] * l1
            w01 = K2[i, 0, 0] * dx + K2[i, 0, 1] * l2
            w10 = K2[i, 1, 0] * l1
            w11 = K2[i, 1, 0] * dx + K2[i, 1, 1] * l2
        else:
            w00, w01, w10, w11 = K2[i, 0, 0], K2[i, 0, 1], K2[i, 1, 0], K2[i, 1, 1]
        # K1 x and K1 y: the pose's aligned axes in the target's frame
        ax = K1[i, 0, 0] * xx + K1[i, 0, 1] * xy + K1[i, 0, 2] * xz
        ay = K1[i, 1, 0] * xx + K1[i, 1, 1] * xy + K1[i, 1, 2] * xz
        az = K1[i, 2, 0] * xx + K1[i, 2, 1] * xy + K1[i, 2, 2] * xz
        bx = K1[i, 0, 0] * yx + K1[i, 0, 1] * yy + K1[i, 0, 2] * yz
        by = K1[i, 1, 0] * yx + K1[i, 1, 1] * yy + K1[i, 1, 2] * yz
        bz = K1[i, 2, 0] * yx + K1[i, 2, 1] * yy + K1[i, 2, 2] * yz
        f1x, f1y, f1z = ax * w00 + bx * w10, ay * w00 + by * w10, az * w00 + bz * w10
        f2x, f2y, f2z = ax * w01 + bx * w11, ay * w01 + by * w11, az * w01 + bz * w11
        dcx = (V[a, 0] + V[b, 0] + V[c, 0]) / 3.0 - cP0[i, 0]
        dcy = (V[a, 1] + V[b, 1] + V[c, 1]) / 3.0 - cP0[i, 1]
        dcz = (V[a, 2] + V[b, 2] + V[c, 2]) / 3.0 - cP0[i, 2]
        r = rho[i]
        cx = cQ0[i, 0] + r * (K1[i, 0, 0] * dcx + K1[i, 0, 1] * dcy + K1[i, 0, 2] * dcz)
        cy = cQ0[i, 1] + r * (K1[i, 1, 0] * dcx + K1[i, 1, 1] * dcy + K1[i, 1, 2] * dcz)
        cz = cQ0[i, 2] + r * (K1[i, 2, 0] * dcx + K1[i, 2, 1] * dcy + K1[i, 2, 2] * dcz)
        ux, uy, uz = cx - (f1x + f2x) / 3.0, cy - (f1y + f2y) / 3.0, cz - (f1z + f2z) / 3.0
        out[i, 0, 0], out[i, 0, 1], out[i, 0, 2] = ux, uy, uz
        out[i, 1, 0], out[i, 1, 1], out[i, 1, 2] = ux + f1x, uy + f1y, uz + f1z
        out[i, 2, 0], out[i, 2, 1], out[i, 2, 2] = ux + f2x, uy + f2y, uz + f2z


guard(__name__)
