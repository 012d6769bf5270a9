"""``lie-carrier`` (experimental, not registered): each element's rotation split into a carrier and a small rest.

Status: with the carrier axis known (``axes``, e.g. the twist axis) the tet bar twisted by 3 pi drops from 17.7 %
(lie-unwrap) to 1.8 % of the diagonal and every twist up to 2 pi is below 0.9 %; the automatic axes (neighbours'
carriers, ``patch_rotations``) are not yet robust (tilts of coarse elements bias them), so this is not a method of
``interpolation()``. Bends do not change (their error is not the rotation branch).

Why (beyond the thesis): on a coarse, strongly twisted tube the frames of its flat elements do not turn about the
tube's axis only. A triangle whose corners lie on neighbouring rings tilts as its diagonal edge spans more of the
circumference (0.28 rad on the default cylinder twisted by 3 pi), so its world rotation is W = Rz(phi) S with S a
small tilt. Near phi = 2 pi k this W is close to the identity with an axis set by the tilt: none of its logs
a (theta + 2 pi k) is close to phi z, so ``lie-unwrap`` cannot continue its neighbours' branch (it falls back to
k = 0 and the band beyond turns the wrong way, 10-24 % of the diagonal), and even where it can, exp(t log W) tilts
the wrong way in between.

Here each element's world rotation W = R_q^T R_p (frames of the least-stretch ordering, as ``MeshInterpolation``)
is split as W = Rot(n, psi) S, with n the direction of its already-placed neighbours' carriers (breadth-first over
the dual graph from the stillest element, like ``unwrap.unwrap_rotations``), psi the angle about n that leaves the
smallest rest S (closed form: tan psi = -tr([n]x W) / (tr W - n^T W n)), unwrapped to the branch psi + 2 pi k
nearest the neighbours'. Elements whose neighbours hardly turn (|carrier| < ``AXIS_MIN``) keep their own axis: their
carrier is their principal rotation (or its branch nearest the neighbours') and their rest the identity.

Path: the carrier H_i(t) = exp(t (omega_i, v_i)), a world screw with omega_i = n psi and v_i taking the element's
centroid to its end position at t = 1 (reliability 0 near psi = 2 pi k, where the screw's translation is
undetermined; such elements do not place the mesh), applied to Alg. 5 of the rest, from the element to
H_i(1)^-1 of its end pose (the Lie geodesic of M: small rotation, shear and scale). For a twist about an axis, the
rest is the element's shear and tilt in the rest frame and the carrier the twist itself (exact in the limit of fine
elements). Reconstruction: Poisson (gradients of the corners at t) with the elements that turn least placing it,
as ``MeshInterpolation``; per frame: the fused corner kernel of the rests, one batched screw per element, one solve.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..elements import encode, group_of
from ..groups.se3 import SE3, so3_exp, so3_log
from .dual_graph import dual_graph
from .fast_frames import FastPoisson, corners_at
from .interpolate import PLACEMENT_ANGLE, _check_pair
from .ordering import least_stretch_ordering
from .reconstruct import PoissonReconstructor
from .unwrap import TWO_PI, bfs_levels, nearest_branch, translation_for_rotation

PATCH_RINGS = 2
AXIS_MIN = 0.5  # radians: below this the neighbours' carrier direction is too vague to impose an axis


def best_angle_about(W: np.ndarray, n: np.ndarray) -> np.ndarray:
    """Angle psi (m,) in (-pi, pi] about unit axes n (m, 3) maximising tr(Rot(n, psi)^T W): the smallest rest."""
    tr = np.trace(W, axis1=1, axis2=2)
    nWn = np.einsum("mi,mij,mj->m", n, W, n)
    # tr([n]x W) = sum_ij [n]x_ij W_ji = n . (W_zy - W_yz, W_xz - W_zx, W_yx - W_xy) with a sign: written out
    skew_part = np.stack([W[:, 2, 1] - W[:, 1, 2], W[:, 0, 2] - W[:, 2, 0], W[:, 1, 0] - W[:, 0, 1]], axis=1)
    return np.arctan2(np.einsum("mi,mi->m", n, skew_part), tr - nWn)


def patch_rotations(V0: np.ndarray, V1: np.ndarray, F: np.ndarray, rings: int = PATCH_RINGS) -> np.ndarray:
    """World rotation vectors (m, 3) of the best rigid fit (Kabsch) of each element's ``rings``-ring vertex patch:
    a turn of many elements together, in which the single elements' shear-induced tilts largely cancel."""
    m, k = F.shape
    n = len(V0)
    inc = sp.csr_matrix((np.ones(m * k), (np.repeat(np.arange(m), k), F.ravel())), shape=(m, n))
    P = inc
    for _ in range(rings):
        P = ((P @ inc.T) @ inc).astype(bool).astype(float)  # vertices of elements sharing a vertex with the patch
    cnt = np.asarray(P.sum(axis=1)).ravel()
    c0, c1 = (P @ V0) / cnt[:, None], (P @ V1) / cnt[:, None]
    outer = (V0[:, :, None] * V1[:, None, :]).reshape(n, 9)
    H = (P @ outer).reshape(m, 3, 3) - cnt[:, None, None] * c0[:, :, None] * c1[:, None, :]
    U, _, Vt = np.linalg.svd(H)
    det = np.sign(np.linalg.det(np.swapaxes(Vt, 1, 2) @ np.swapaxes(U, 1, 2)))
    Dg = np.zeros((m, 3, 3))
    Dg[:, 0, 0] = Dg[:, 1, 1] = 1.0
    Dg[:, 2, 2] = np.where(det == 0, 1.0, det)
    return so3_log(np.swapaxes(Vt, 1, 2) @ Dg @ np.swapaxes(U, 1, 2))


def carrier_rotations(W: np.ndarray, adjacency: sp.csr_matrix, anchor=None, patch=None, axes=None) -> np.ndarray:
    """Carrier rotation vectors omega (m, 3), Rot(omega) ~ W up to a small rest, consistent over ``adjacency``.

    ``patch`` (m, 3): rotation vectors whose axes, where they turn by more than ``AXIS_MIN``, give the carriers'
    axes (sign towards the neighbours'); elsewhere (near 2 pi k every local fit looks still) the neighbours' carrier
    direction does. ``axes`` (3,) or (m, 3): fixed carrier axes instead (e.g. a known twist axis)."""
    w = so3_log(W)
    m = len(w)
    theta = np.linalg.norm(w, axis=1)
    level = bfs_levels(theta, adjacency, anchor)
    A = adjacency.tocsr()
    if patch is not None:
        pn = np.linalg.norm(patch, axis=1)
        p_ok = pn > AXIS_MIN
        p_axis = patch / np.maximum(pn, 1e-300)[:, None]
    out = w.copy()
    done = level == 0
    for d in range(1, level.max() + 1 if m else 0):
        front = np.flatnonzero(level == d)
        ref = (A[front] @ (out * done[:, None])) / np.maximum(A[front] @ done.astype(float), 1.0)[:, None]
        rn = np.linalg.norm(ref, axis=1)
        res = nearest_branch(w[front], ref)
        axis = rn >= AXIS_MIN
        if axis.any():
            f = front[axis]
            n = ref[axis] / rn[axis, None]
            if axes is not None:
                n = np.broadcast_to(np.asarray(axes, dtype=float), W.shape[:1] + (3,))[f]
                n = n / np.linalg.norm(n, axis=1, keepdims=True)
                n = n * np.where(np.einsum("mi,mi->m", n, ref[axis]) < 0, -1.0, 1.0)[:, None]
            elif patch is not None:
                use = p_ok[f]
                pa = p_axis[f[use]]
                n[use] = pa * np.where(np.einsum("mi,mi->m", pa, n[use]) < 0, -1.0, 1.0)[:, None]
            psi = best_angle_about(W[f], n)
            psi = psi + TWO_PI * np.round((np.einsum("mi,mi->m", n, ref[axis]) - psi) / TWO_PI)
            res[axis] = n * psi[:, None]
        out[front] = res
        done[front] = True
    return out


class CarrierInterpolation:
    """Vertices at any t along the ``lie-carrier`` path from (V0, F) to (V1, F); see the module docstring."""

    def __init__(self, V0, V1, F, anchor=None, ordering="least-stretch", patch_rings=PATCH_RINGS, axes=None):
        self.V0, self.V1, self.F = _check_pair(V0, V1, F)
        self.F_paths = least_stretch_ordering(self.V0, self.V1, self.F) if ordering == "least-stretch" else self.F
        C0, C1 = self.V0[self.F_paths], self.V1[self.F_paths]
        p, q = encode(C0), encode(C1)
        W = np.swapaxes(q.E[:, :3, :3], 1, 2) @ p.E[:, :3, :3]  # world rotation of each element's frame
        patch = patch_rotations(self.V0, self.V1, self.F, patch_rings) if patch_rings and axes is None else None
        omega = carrier_rotations(W, dual_graph(self.F_paths), anchor, patch, axes)
        Q = so3_exp(omega)
        c = C1.mean(axis=1) - np.einsum("mij,mj->mi", Q, C0.mean(axis=1))
        v, reliability = translation_for_rotation(omega, c)
        self.screw = np.concatenate([omega, v], axis=1)
        rest = np.einsum("mji,mkj->mki", Q, C1 - c[:, None, :])  # H(1)^-1 of the end corners: Q^T (x - c)
        group = group_of(self.F.shape[1])
        r = encode(rest)
        self.base = p
        self.D = np.ascontiguousarray(group.between(p, r))
        turning = np.linalg.norm(omega, axis=1) + np.linalg.norm(self.D[:, :3], axis=1)
        self.weights = reliability * np.exp(-((turning / PLACEMENT_ANGLE) ** 2))
        self.reconstructor = PoissonReconstructor(self.V0, self.F_paths)
        self._solve = FastPoisson(self.reconstructor, self.weights)
        self._corners = np.empty(C0.shape)

    def corners(self, t: float) -> np.ndarray:
        """Corner positions (m, k, 3) of every element at t, each placed on its own."""
        P = corners_at(self.base, self.D, float(t), None, out=self._corners)
        H = SE3.exp(float(t) * self.screw)
        return np.einsum("mij,mkj->mki", H[:, :3, :3], P) + H[:, None, :3, 3]

    def __call__(self, t: float) -> np.ndarray:
        return self._solve(np.ascontiguousarray(self.corners(t)))
