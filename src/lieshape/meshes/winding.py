"""``lie-winding``: interpolation through multi-turn twists and large bends (beyond the thesis, cf. sec. 5.3.2).

The thesis' path (Alg. 5) moves each element along a one-parameter subgroup of SE(3) x G_A x G_S, with the rotation
fixed by the element's first edge and face (sec. 2.5.2). On a twisted bar the faces tilt (the twist shears them),
so each face's rotation is the turn of the cross-section times a tilt; past pi no log branch of that product
matches its neighbours, and the tilt scales wrongly along the path. Per element i, with J_i the linear map from
rest to target (edge frames, triangles with the unit normal), this method instead uses:

1. Rotation. Q_i takes a rest direction b onto the direction of J_i b and, among the rotations that do, turns
   most purely about its component's dominant axis a: the swing of its swing-twist decomposition about a is
   smallest (a great circle of unit quaternions, so a 2x2 eigenproblem). b is perpendicular to a wherever it can
   be, the only directions a twist's shear leaves alone: for triangles the in-plane direction a x n; for
   tetrahedra the least-stretched direction across a (``_first_direction``).
   Where b is parallel to a (a face perpendicular to the axis) the swing stops deciding and Horn's trace form of
   J_i (the rotation closest to J_i) takes over, weighted by 1 - |b x a|^2. a is the principal direction of the
   quaternions' vector parts (weights sin^2(angle / 2)), starting from the polar rotations and refined
   ``AXIS_REFINEMENTS`` times with the Q_i on a sample of ``AXIS_SAMPLE`` elements (over-relaxed: the plain fixed
   point converges slowly, and on a 3 pi twist an axis off by 3e-3 rad doubles the error).
2. Windings. Q_i = R_a(phi_i) S_i. The twist angles phi_i are unwrapped over the dual graph (``unwrap``, a scalar
   phase unwrapping along a): Phi_i = phi_i + 2 pi k_i, and the path is R_a(t Phi_i) exp(t log S_i). Whole turns
   per component are fixed so that the stillest element of the stiller end keeps its principal angle, the ends
   taken along the direction in which the angle grows (a twist's axis, a bend's length; ``_stillest``), or at
   ``anchor``. Where neighbours differ by more than
   pi / 2 (garbage elements, turns about other axes) the unwrapping is redone around them and they are filled in
   from their neighbours (``_unwrap_around``). A component that still has neighbours more than pi apart winds
   around a point, with no consistent twist (a galloping horse): it keeps the principal twist angles (``wound``
   False) and no second-order term.
3. The angle is referred to the element's centroid. Directions measured over the whole element give it there;
   the edge used by a face perpendicular to a gives it at the edge's midpoint, and the least-squares gradient kappa
   of the angle field over the 2-ring (also the twist rate of step 5) moves it to the centroid.
4. Stretch. U_i = Q_i^T J_i (triangles: normal column Q_i n, the out-of-plane part becomes a shear) follows the
   straight line (1 - t) I + t U_i, like the stretch of Alexa et al. (2000): fibres of a bend stretch, and the shear
   of a twist grows, linearly with the angle, which exp(t log U) does not reproduce.
5. Second order along a: where the angle varies along a (kappa . a != 0, a twist) corner v turns by
   delta_v = (kappa . a) (e_v . a) about the twist axis relative to the centroid; the straight stretch path gets
   chord(t delta_v) - t chord(delta_v), chord(d) = sin(d) a x r_v + (cos(d) - 1) r_v, with r_v the corner's offset
   from the axis (read off the element's own shear), a correction that vanishes at t = 0 and 1.
6. Corners R_i(t) (U_i(t) (x - c_i) + chord terms) + c_i(t), c_i(t) the centroid's screw path (principal SE(3) log
   of (Q_i, c_i' - Q_i c_i)); Poisson reconstruction placed by the least-turning elements (``base.placement_weights``).

Exact for rigid motions; measured against analytic twists (any number of turns) and bends in ``lieshape bench
interpolate-accuracy`` (README table). Triangle and tet meshes; Poisson reconstruction only.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from ..elements.edge_frames import edge_frames
from ..elements.frames import degenerate_kind
from ..errors import DegenerateElementError, LieshapeError
from ..groups import SE3
from ..groups.parallel import LAUNCH
from ..groups.quaternions import quaternion_multiply, shortest_arc, trace_form
from ..groups.se3 import polar_decomposition, so3_exp, so3_log
from ..groups.vectors import cross
from ._winding_kernel import least_swing, ring_moments, winding_corners, winding_frames
from .base import check_pair, check_time, finite_result, placement_weights
from .dual_graph import dual_graph
from .fast_frames import FastPoisson
from .reconstruct import PoissonReconstructor
from .unwrap import fill_branches, unwrap_rotations

AXIS_REFINEMENTS = 8  # dominant axis re-estimated from the least-swing rotations this many times
TIE_WEIGHT = 1e-3  # weight of Horn's trace form (closeness to J) next to the swing criterion
STILL_TOLERANCE = 1e-3  # radians: elements turning within this of the least are equally still (first one anchors)
END_SHARE = 0.02  # the ends of a component: this share of its extent along the axis at either end
END_STILL = 0.5  # radians: an end whose stillest element turns more than this is not held
SMOOTH_JUMP = 0.5 * np.pi  # neighbours whose unwrapped twist differs by more than this: unwrap around them
WINDING_JUMP = np.pi + 1e-9  # ... and if some still differ by more than this afterwards: no windings
CHORD_MIN = 1e-6  # elements whose second-order term stays below this share of the diagonal go without it
CHORD_TURN = 1.0  # radians: elements whose corners turn more than this relative to the centroid go without it
CHORD_SIZE = 0.15  # ... and those whose term would exceed this share of their size
PLACED = 1e-2  # elements with a smaller share of the largest placement weight are left out of the placement
AXIS_SAMPLE = 20000  # elements the axis is refined on (every m / AXIS_SAMPLE-th, and each component's first)
OVERRELAX = 2.0  # each refinement moves the axis twice as far as the fixed-point step (which converges slowly)


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 0, n, 1.0)


def dominant_axes(w: np.ndarray, labels: np.ndarray, n: int) -> np.ndarray:
    """Per component, the principal direction (n, 3) of the rotation vectors w (m, 3) (sign-free: of sum w w^T)."""
    M = np.zeros((n, 3, 3))
    np.add.at(M, labels, w[:, :, None] * w[:, None, :])
    axes = np.linalg.eigh(M)[1][:, :, -1]
    return np.where(axes[:, 2:3] < 0, -axes, axes)  # a sign convention only


def least_swing_rotations(basis: np.ndarray, tie: np.ndarray, axis: np.ndarray, weight=1.0) -> np.ndarray:
    """Unit quaternions (m, 4) on the great circles q = basis (m, 4, 2) @ x, |x| = 1, with the smallest swing about
    ``axis`` (m, 3): maximise ``weight`` (q_w^2 + (q_v . a)^2) = weight cos^2(swing / 2), plus ``tie`` (m, 2, 2), a
    quadratic form in x."""
    a = basis[:, 3, :]  # q_w as a linear form in x
    b = np.einsum("mij,mi->mj", basis[:, :3, :], axis)  # q_v . a
    K = np.asarray(weight)[..., None, None] * (a[:, :, None] * a[:, None, :] + b[:, :, None] * b[:, None, :]) + tie
    x = np.linalg.eigh(K)[1][:, :, -1]
    q = _unit(np.einsum("mij,mj->mi", basis, x))
    return np.where(q[:, 3:4] < 0, -q, q)


def _edge_candidates(F: np.ndarray) -> np.ndarray:
    """All edges (m, e, 2) of each element as vertex-id pairs (3 for triangles, 6 for tets)."""
    k = F.shape[1]
    pairs = [(i, j) for i in range(k) for j in range(i + 1, k)]
    return np.stack([F[:, [i, j]] for i, j in pairs], axis=1)


def _first_direction(V0, X0, E0, J, edges, a):
    """Per element the rest direction b (m, 3) whose image direction fixes the rotation, and the point (m, 3) at
    which the rotation it gives is exact. b is perpendicular to the axis a: on a twist about a, J = R (I + u a^T),
    such directions are the only ones the shear u leaves alone (an edge tilted by 15 degrees off the cross-section
    of a steep twist turns by a radian more than the cross-section). Triangles: the in-plane direction a x n; for a
    face exactly perpendicular to a, the least-stretched edge, exact at its midpoint. Tetrahedra: the least-stretched
    direction in the plane perpendicular to a (closer to the twist on coarse tets than a cross-section edge with its
    angle moved to the centroid). Both measure the whole element: the centroid."""
    c0 = X0.mean(axis=1)
    rows = np.arange(len(X0))
    if X0.shape[1] == 3:
        side = cross(a, E0[:, :, 2])
        b, mid = _unit(side), c0.copy()
        flat = np.flatnonzero(np.linalg.norm(side, axis=1) <= 1e-9)
        if len(flat):  # faces perpendicular to a: their least-stretched edge
            P, Q = V0[edges[flat, :, 0]], V0[edges[flat, :, 1]]
            rest = Q - P
            l0 = np.linalg.norm(rest, axis=-1)
            l1 = np.linalg.norm(np.einsum("mij,mej->mei", J[flat], rest), axis=-1)
            best = np.argmin(np.abs(np.log(np.maximum(l1, 1e-300) / np.maximum(l0, 1e-300))), axis=1)
            r = np.arange(len(flat))
            b[flat], mid[flat] = _unit(rest[r, best]), 0.5 * (P[r, best] + Q[r, best])
        return b, mid
    # the eigenvector of the 2x2 (J p)^T (J p) with the eigenvalue nearest 1 in log, p a basis of the plane
    p1 = _unit(cross(a, np.where(np.abs(a[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])))
    p2 = cross(a, p1)
    Jp = np.einsum("mij,mjk->mik", J, np.stack([p1, p2], axis=2))  # (m, 3, 2)
    lam, vec = np.linalg.eigh(np.swapaxes(Jp, 1, 2) @ Jp)
    pick = np.argmin(np.abs(np.log(np.maximum(lam, 1e-300))), axis=1)
    v = vec[rows, :, pick]
    return v[:, :1] * p1 + v[:, 1:] * p2, c0


def _least_swing(V0, X0, E0, J, edges, a):
    """Rotations (unit quaternions (m, 4)) taking b onto the direction of J b with the least swing about a, blended
    towards the closest to J (Horn's trace form) as b turns parallel to a, where the swing no longer decides; with
    b and the point where the rotation is exact. One compiled pass (``_winding_kernel.least_swing``)."""
    b, mid = _first_direction(V0, X0, E0, J, edges, a)
    q = least_swing(np.ascontiguousarray(b), np.ascontiguousarray(J), np.ascontiguousarray(a), TIE_WEIGHT,
                    np.empty((len(b), 4)))  # fmt: skip
    return q, b, mid


def least_swing_reference(b: np.ndarray, J: np.ndarray, a: np.ndarray) -> np.ndarray:
    """The quaternions of :func:`_least_swing` for given directions b (m, 3) in numpy (shortest arc, great circle,
    Horn's trace form, 2 x 2 eigh): the reference of its kernel ``_winding_kernel.least_swing``."""
    c = _unit(np.einsum("mij,mj->mi", J, b))
    q0 = shortest_arc(b, c)
    basis = np.stack([q0, quaternion_multiply(np.concatenate([c, np.zeros((len(b), 1))], axis=1), q0)], axis=-1)
    horn = np.einsum("mki,mkl,mlj->mij", basis, trace_form(J), basis)
    perp = np.sum(cross(b, a) ** 2, axis=1)
    tie = (TIE_WEIGHT + (1.0 - perp) / 3.0)[:, None, None] * horn
    return least_swing_rotations(basis, tie, a, weight=perp)


def _angle_direction(Phi: np.ndarray, points: np.ndarray, labels: np.ndarray, n: int) -> np.ndarray:
    """Per component the unit direction (n, 3) along which the angle grows: sum (x - mean x)(Phi - mean Phi)."""
    count = np.maximum(np.bincount(labels, minlength=n), 1).astype(float)
    mean_x = np.zeros((n, 3))
    np.add.at(mean_x, labels, points)
    mean_p = np.bincount(labels, weights=Phi, minlength=n) / count
    cov = np.zeros((n, 3))
    np.add.at(cov, labels, (points - (mean_x / count[:, None])[labels]) * (Phi - mean_p[labels])[:, None])
    return _unit(cov)


def _unwrapped_twist(phi, a, adjacency, anchor) -> np.ndarray:
    return np.sum(unwrap_rotations(phi[:, None] * a, adjacency, anchor) * a, axis=1)


def _largest_jumps(Phi: np.ndarray, adjacency: sp.csr_matrix, labels: np.ndarray, n: int) -> np.ndarray:
    """Per component the largest difference (n,) of the unwrapped angle between neighbours."""
    rows, cols = adjacency.nonzero()
    jumps = np.zeros(n)
    np.maximum.at(jumps, labels[rows], np.abs(Phi[rows] - Phi[cols]))
    return jumps


def _unwrap_around(phi, a, Phi, adjacency, anchor) -> np.ndarray:
    """The unwrapping without the elements at jumps (their twist angle is not the cross-section's: garbage
    elements, a turn about another axis) and their 1-ring: breadth-first over the rest of the dual graph from the
    anchors, then those elements and whatever only they connected take the branch nearest to their neighbours'
    (``unwrap.fill_branches``). A field that still jumps afterwards winds around a point (no consistent twist)."""
    rows, cols = adjacency.nonzero()
    bad = np.zeros(len(phi), dtype=bool)
    at = np.abs(Phi[rows] - Phi[cols]) > SMOOTH_JUMP
    bad[rows[at]] = bad[cols[at]] = True
    bad |= np.asarray(adjacency @ bad.astype(float)).ravel() > 0
    anchor = [int(i) for i in np.atleast_1d(anchor) if not bad[int(i)]]
    if not anchor:
        return Phi
    keep = sp.diags((~bad).astype(float))
    pruned = (keep @ adjacency @ keep).tocsr()
    pruned.eliminate_zeros()
    _, labels = connected_components(pruned, directed=False)
    reached = np.isin(labels, labels[anchor]) & ~bad
    values = unwrap_rotations(phi[:, None] * a, pruned, anchor)
    return np.sum(fill_branches(phi[:, None] * a, values, reached, adjacency) * a, axis=1)


def angle_gradient(values: np.ndarray, points: np.ndarray, adjacency: sp.csr_matrix) -> np.ndarray:
    """Least-squares gradients (m, 3) of per-element values sampled at ``points`` (m, 3), over each element's 2-ring
    in ``adjacency``, with a tiny Tikhonov term for directions the ring does not span (a surface's normal). The
    moments are summed in one compiled pass over the 2-ring (``ring_moments``)."""
    m = len(values)
    ring = adjacency + sp.eye(m, format="csr")
    ring = (ring @ ring).tocsr()
    G, g, d2 = ring_moments(
        ring.indptr, ring.indices, np.ascontiguousarray(points, dtype=float), np.ascontiguousarray(values, dtype=float)
    )
    scale = float(np.mean(d2)) if len(d2) else 0.0
    scale = scale if scale > 0 else 1.0  # a lone element: no neighbours, gradient 0
    G += 1e-6 * scale * np.eye(3)
    return np.linalg.solve(G, g[..., None])[..., 0]


def angle_gradient_reference(values: np.ndarray, points: np.ndarray, adjacency: sp.csr_matrix) -> np.ndarray:
    """:func:`angle_gradient` with numpy scatter-adds over the 2-ring's entries: the reference of its kernel."""
    m = len(values)
    ring = adjacency + sp.eye(m, format="csr")
    ring = (ring @ ring).tocoo()
    i, j = ring.row, ring.col
    dp = points[j] - points[i]
    dv = values[j] - values[i]
    G = np.zeros((m, 3, 3))
    np.add.at(G, i, dp[:, :, None] * dp[:, None, :])
    g = np.zeros((m, 3))
    np.add.at(g, i, dp * dv[:, None])
    scale = float(np.mean(np.sum(dp * dp, axis=1))) if len(dp) else 0.0
    scale = scale if scale > 0 else 1.0  # a lone element: no neighbours, gradient 0
    return np.linalg.solve(G + 1e-6 * scale * np.eye(3), g[..., None])[..., 0]


def _chord(delta: np.ndarray, a_cross_r: np.ndarray, r: np.ndarray) -> np.ndarray:
    return np.sin(delta)[..., None] * a_cross_r + (np.cos(delta) - 1.0)[..., None] * r


class WindingInterpolation:
    """Vertices at any t along the ``lie-winding`` path from (V0, F) to (V1, F); see the module docstring.

    ``anchor``: element ids whose twist keeps its principal branch (default: per component, the stillest element
    of its stiller end along the direction in which the angle grows; see ``_stillest``).
    """

    method = "lie-winding"

    def __init__(self, V0, V1, F, reconstruct="poisson", anchor=None):
        if reconstruct != "poisson":
            raise LieshapeError("lie-winding reconstructs with poisson only (--reconstruct ls is not available for it)")
        V0, V1, F = check_pair(V0, V1, F)
        self.V0, self.V1, self.F = V0, V1, F
        m = len(F)
        X0, X1 = V0[F], V1[F]
        E0, E1 = edge_frames(X0), edge_frames(X1)
        for X, E in ((X0, E0), (X1, E1)):  # as the Lie encoding: orientation-preserving elements only
            bad = ~(np.linalg.det(E) > 1e-300 * np.abs(E).max(axis=(1, 2), initial=1.0) ** 3)
            if bad.any():
                raise DegenerateElementError(degenerate_kind(X, bad), np.flatnonzero(bad), m)
        J = E1 @ np.linalg.inv(E0)
        c0, c1 = X0.mean(axis=1), X1.mean(axis=1)
        adjacency = dual_graph(F)
        n_comp, labels = connected_components(adjacency, directed=False)
        edges = _edge_candidates(F)

        # 1. rotations: of those taking b to the direction of J b, the least swing about the dominant axis
        # the axis is a statistic of the whole component: refined on a fixed sample of AXIS_SAMPLE elements
        stride = max(1, -(-m // AXIS_SAMPLE))
        sample = np.union1d(np.arange(0, m, stride), np.unique(labels, return_index=True)[1])
        Js, ls = J[sample], labels[sample]
        axes = dominant_axes(so3_log(polar_decomposition(Js)[0]), ls, n_comp)
        for _ in range(AXIS_REFINEMENTS):
            q, *_ = _least_swing(V0, X0[sample], E0[sample], Js, edges[sample], axes[ls])
            new = dominant_axes(q[:, :3], ls, n_comp)
            new = np.where(np.sum(new * axes, axis=1, keepdims=True) < 0, -new, new)
            axes = _unit(axes + OVERRELAX * (new - axes))
        a = axes[labels]
        q, b, mid = _least_swing(V0, X0, E0, J, edges, a)

        # 2. windings: twist angles about a, unwrapped over the dual graph
        phi = 2.0 * np.arctan2(np.sum(q[:, :3] * a, axis=1), q[:, 3])
        phi = np.where(phi > np.pi, phi - 2.0 * np.pi, phi)
        turning = 2.0 * np.arctan2(np.linalg.norm(q[:, :3], axis=1), q[:, 3])  # |log R(q)|, q_w >= 0
        given = anchor is not None
        if not given:  # provisional: the branch offset per component is fixed below, once the field is known
            anchor = self._stillest(turning, labels, n_comp, np.zeros(m))
        Phi = _unwrapped_twist(phi, a, adjacency, anchor)
        jumps = _largest_jumps(Phi, adjacency, labels, n_comp)
        if (jumps > SMOOTH_JUMP).any():  # unwrap again around the elements at the jumps, then fill them in
            Phi = _unwrap_around(phi, a, Phi, adjacency, anchor)
            jumps = _largest_jumps(Phi, adjacency, labels, n_comp)
        # filled-in elements differ from their neighbours by at most pi (nearest branch): more is a winding that
        # does not close, and the component keeps its principal angles
        self.wound = jumps[labels] <= WINDING_JUMP  # elements following their windings (else the principal twist)
        Phi = np.where(self.wound, Phi, phi)
        perp = np.sum(cross(b, a) ** 2, axis=1)  # the angle is exact at mid only when b is perpendicular to a
        kappa = angle_gradient(Phi, c0 + perp[:, None] * (mid - c0), adjacency)
        if not given:
            # the held end: the stiller end along the direction in which the angle changes (the axis of a twist,
            # the length of a bend: the angle's covariance with position, per component, robust to local noise);
            # whole turns so that its element keeps its principal angle (a constant 2 pi k per component leaves the
            # field's smoothness as it is)
            along = np.sum(c0 * _angle_direction(Phi, c0, labels, n_comp)[labels], axis=1)
            held = np.asarray(self._stillest(turning, labels, n_comp, along))
            turns = np.round((phi[held] - Phi[held]) / (2.0 * np.pi))
            Phi = Phi + 2.0 * np.pi * np.where(self.wound, turns[labels], 0.0)

        # 3. refer the angle to the centroid (Q = R_a(shift) R(q)); 4. stretch, straight; 6. the centroid's motion:
        # one compiled pass (``_winding_kernel.winding_frames``)
        shift = np.sum(kappa * (c0 - mid) * perp[:, None], axis=1)
        normals = np.ascontiguousarray(E0[:, :, 2]) if F.shape[1] == 3 else np.empty((0, 3))
        self.w_swing, self.U, self.xi = winding_frames(
            q, np.ascontiguousarray(a), phi, shift, np.ascontiguousarray(J), normals, c0, c1,
            np.empty((m, 3)), np.empty((m, 3, 3)), np.empty((m, 6)),
        )  # fmt: skip
        Phi = Phi + shift
        self.axis, self.Phi = a, Phi

        # 5. second order along the axis (twists)
        rate = np.where(self.wound, np.sum(kappa * a, axis=1), 0.0)
        shear = np.einsum("mij,mj->mi", self.U, a) - a
        shear -= np.sum(shear * a, axis=1, keepdims=True) * a
        eps = 1e-12 * max(float(np.max(rate**2)) if m else 0.0, 1e-300)
        r_centre = cross(shear, a) * (rate / (rate**2 + eps))[:, None]  # centroid's offset from the twist axis
        self.offsets, self.r_centre = X0 - c0[:, None], r_centre
        along, r = self._along(), self._radii()
        # the correction is at most |r| delta^2 / 8 over t in [0, 1]: dropped where that is below CHORD_MIN of the
        # bounding-box diagonal (fine meshes, slow twists), so that the kernel skips it where it is negligible
        diag = float(np.linalg.norm(np.ptp(V0, axis=0))) if len(V0) else 1.0
        turn = np.abs(rate) * np.abs(along).max(axis=1)  # the largest corner turn relative to the centroid
        size = np.maximum(np.linalg.norm(self.offsets, axis=2).max(axis=1), 1e-300)
        chord = np.linalg.norm(r, axis=2).max(axis=1) * turn**2 / 8
        tiny = chord < CHORD_MIN * diag
        # where the angle is not a twist about a line (general motion: the "radius" read off the shear is then
        # meaningless), the term would not be second order: elements whose corners turn by more than CHORD_TURN or
        # whose correction exceeds CHORD_SIZE of their size go without it (on a twist, even the coarse tet bar at
        # 3 pi, both stay well inside these bounds; on general motions such as horse poses they do not, and the
        # term folds faces)
        wild = (turn > CHORD_TURN) | (chord > CHORD_SIZE * size)
        self.rate = rate = np.where(tiny | wild, 0.0, rate)  # angle change per unit length along the axis
        del X0, X1, E0, E1, J, edges, q, b, mid, along, r, shear, kappa, chord  # per-element temporaries (the peak)

        # 6. placement: centroid screw paths (xi above), least-turning elements
        self.c0 = c0
        turn = np.abs(Phi) + np.linalg.norm(self.w_swing, axis=1)
        weights = placement_weights(turn)
        largest = np.zeros(n_comp)
        np.maximum.at(largest, labels, weights)
        self.placed = weights >= PLACED * largest[labels]
        self.translation_weights = np.where(self.placed, weights, 0.0)
        self.reconstructor = PoissonReconstructor(V0, F)
        self._solve = FastPoisson(self.reconstructor, self.translation_weights)
        self._kernel_args = tuple(
            np.ascontiguousarray(x, dtype=float)
            for x in (
                self.Phi,
                self.axis,
                self.w_swing,
                np.einsum("mij,mkj->mki", self.U, self.offsets[:, :-1]),
                self.offsets[:, :-1],
                rate,
                r_centre,
                self.xi,
                c0,
            )
        ) + (self.placed,)
        self._out = np.empty(self.offsets.shape)
        self._fused = self._fused_tables()

    def _fused_tables(self) -> bool:
        """Tables of the fused placement (``_winding_kernel.winding_corners`` sums the weighted corners per
        component); False where the placement plan is not the weighted one it sums (a component without a
        positive weight)."""
        rec, F = self.reconstructor, self.F
        plan = self._solve.placement
        vertex_plan = np.full(rec.n, -1)
        for j, (members, cw, _, _) in enumerate(plan):
            vertex_plan[members] = j
            inside = np.isin(F, members)
            if not np.allclose(cw.reshape(F.shape), np.where(inside, self.translation_weights[:, None], 0.0)):
                return False
        self._labels = np.ascontiguousarray(np.maximum(vertex_plan[F[:, 0]], 0), dtype=np.int64)
        self._sums = np.empty((max(len(plan), 1), 3))
        return True

    def _kernel(self, t: float, out: np.ndarray) -> np.ndarray:
        args = (*self._kernel_args, out, self.translation_weights, self._labels, self._sums)
        with LAUNCH:
            return winding_corners(float(t), *args)

    @staticmethod
    def _stillest(turning: np.ndarray, labels: np.ndarray, n: int, along: np.ndarray) -> list[int]:
        """Per component the element whose twist keeps its principal branch: the stillest element of the
        component's two ends along the coordinate ``along`` (the END_SHARE of its extent at either end; "one end
        held" is how a twist or bend is made, and a band turned by exactly 2 pi k in between is as still as the held
        end), when the stiller end turns less than END_STILL; else the stillest element anywhere. Ties within
        STILL_TOLERANCE: the first in element order."""
        lo, hi = np.full(n, np.inf), np.full(n, -np.inf)
        np.minimum.at(lo, labels, along)
        np.maximum.at(hi, labels, along)
        span = np.maximum(hi - lo, 1e-300)[labels]
        end = (along - lo[labels] <= END_SHARE * span) | (hi[labels] - along <= END_SHARE * span)
        least_end = np.full(n, np.inf)
        np.minimum.at(least_end, labels[end], turning[end])
        least = np.full(n, np.inf)
        np.minimum.at(least, labels, turning)
        use_end = (least_end <= END_STILL)[labels]
        pool = np.where(use_end, end, True)
        best = np.where(use_end, least_end[labels], least[labels])
        still = pool & (turning <= best + STILL_TOLERANCE)
        first = np.full(n, len(turning))
        np.minimum.at(first, labels[still], np.flatnonzero(still))
        return first.tolist()

    def rotations(self, t: float) -> np.ndarray:
        """Rotation part (m, 3, 3) of every element at t."""
        return so3_exp((t * self.Phi)[:, None] * self.axis) @ so3_exp(t * self.w_swing)

    def corners(self, t: float) -> np.ndarray:
        """Element corners (m, k, 3) at t, each element placed on its own (the fused kernel where the placement
        allows it)."""
        if self._fused:
            return self._kernel(t, np.empty(self._out.shape))
        return self.corners_reference(t)

    def _along(self) -> np.ndarray:
        """Each corner's offset from its centroid along the axis (m, k)."""
        return np.einsum("mkj,mj->mk", self.offsets, self.axis)

    def _radii(self) -> np.ndarray:
        """Each corner's offset from the twist axis, perpendicular to it (m, k, 3)."""
        return self.r_centre[:, None] + self.offsets - self._along()[..., None] * self.axis[:, None]

    @property
    def delta(self) -> np.ndarray:
        """Each corner's turn relative to its centroid (m, k): the rate times its offset along the axis."""
        return self.rate[:, None] * self._along()

    def corners_reference(self, t: float) -> np.ndarray:
        """``corners`` in numpy, operation by operation as the module docstring states."""
        t = float(t)
        U = (1.0 - t) * np.eye(3) + t * self.U
        off = np.einsum("mij,mkj->mki", U, self.offsets)
        r, delta = self._radii(), self.delta
        a_cross_r = cross(np.broadcast_to(self.axis[:, None], r.shape), r)
        off += _chord(t * delta, a_cross_r, r) - t * _chord(delta, a_cross_r, r)
        g = SE3.exp(t * self.xi)
        centre = np.where(self.placed[:, None], np.einsum("mij,mj->mi", g[:, :3, :3], self.c0) + g[:, :3, 3], self.c0)
        return np.einsum("mij,mkj->mki", self.rotations(t), off) + centre[:, None]

    def __call__(self, t: float) -> np.ndarray:
        """Vertices (n, 3) at t; NonFiniteError / UnrepresentableError as ``MeshInterpolation``."""
        t = check_time(t)
        with np.errstate(over="ignore", invalid="ignore"):
            if self._fused:
                corners = finite_result(self._kernel(t, self._out), t, "element corners")
                return finite_result(self._solve(corners, corner_sums=self._sums), t)
            return finite_result(self._solve(finite_result(self.corners_reference(t), t, "element corners")), t)
