"""Segmentation-based interpolation for large deformations (thesis sec. 5.3.2, Alg. 6).

``SegmentedInterpolation(V0, V1, F)`` splits the mesh once into *large-deformation* components and the *base*, and
interpolates each piece on its own; calling it with t returns the stitched vertices (n, 3) at t, for any real t.

Segmentation (``segments``, once in ``__init__``):

1. An element deforms *largely* when it turns by more than 90 degrees from V0 to V1. ``criterion="normal"`` (the
   thesis; triangles only, their default): its unit normal turns by more than 90 degrees, dot(N0, N1) < -``COS_TOL``
   (a tiny tolerance so that a normal turned by exactly 90 degrees, dot = 0 up to round-off, counts as small).
   ``criterion="rotation"`` (triangles and tets; the tets' default, as they have no normal): the rotation of the
   polar decomposition of the element's deformation gradient (for triangles the 3 x 3 map of (e1, e2, unit
   normal)) turns by more than 90 degrees, trace(R) < 1 - 2 ``COS_TOL``. For triangles it also sees turns *about*
   the normal, which the normal test cannot. Either test sees angles modulo 2 pi (a face turned by 2 pi k is
   "small"). Flagged elements are grown by their 1-ring (elements sharing a vertex).
2. Connected components of the large elements over the dual graph (elements sharing an edge / a face); the rest is
   the base mesh, possibly several components (one ``MeshInterpolation`` on all of it: the Poisson reconstruction
   places each component by itself).
3. Each large component j is extended by the ``overlap_rings``-ring (3, as in the thesis) of its boundary into the
   base: E_j = L_j plus every base element within 3 vertex-sharing rings of L_j; the overlap is O_j = E_j minus L_j.
   Islands (``absorb_islands``, on by default; beyond the thesis' 1-ring growth, for the same "very small
   components"): a base component lying wholly inside one O_j, e.g. the inner part of a bar's end cap turned about
   its own normal by pi or more, is merged into the large set (it has no elements of its own outside the overlap,
   and its own Alg. 5 path is wrong there), and step 3 is redone.
4. Rigid alignment: the proper rotation and translation (Kabsch, on the vertices of the *extended* component E_j,
   the piece that is interpolated) g_j = (R, d) with V1 ~ R V0 + d. Alg. 5 interpolates the residual
   V0 -> R^T (V1 - d) on E_j.

Per t (``__call__``): the base by Alg. 5; each E_j as exp(t log g_j) applied to Alg. 5 of its residual at t.
log g_j is SE(3)'s principal log: the screw motion (coordinate-free: it does not depend on the origin, unlike
"rotate about the centroid, translate linearly"), with a rotation angle in [0, pi]. It is a single rotation with no
neighbours to unwrap it against, so a component whose best-fit turn exceeds pi goes the short way round, and one
turned by exactly pi (a band of a 2 pi twist) has no preferred direction (round-off picks one). Stitching
(``stitch="base"``, the thesis): E_j at t is rigidly aligned (Kabsch) to the base at t on the overlap vertices only
(the vertices of O_j, all of the base components it touches together), and the alignment moves the whole of E_j;
base components stay where Alg. 5 puts them. ``stitch="chain"`` (beyond the thesis) propagates alignments instead;
see ``SegmentedInterpolation``. A wrong branch of log g_j is a rigid error at each t, which the overlap alignment
removes whenever the component touches a correctly placed base; it stands only where nothing is stitched.

Limits (tests/meshes/test_segmented.py): a base component turned by about 2 pi k (k != 0) looks still to both tests
and to Alg. 5, so it stays put while the truth turns it by 2 pi k t (twists by 2 pi and 3 pi: 17-24 % of the diagonal),
and a large component between two base components is aligned to both at once. ``stitch="chain"`` anchored at the
still end fixes those (0.4-2.2 % on the triangle meshes, 4.2 % on the coarse tet bar at 2 pi). The normal test
misses faces turned about their own normal (a tube bent by 1.5 pi: 70 %); ``criterion="rotation"`` does not.
Coarse meshes: the 1-ring and 3-ring margins are counted in elements, so on a coarse tet bar twisted by 3 pi an
extended component spans about 2 pi of twist and its residual exceeds pi.

Assembly: every vertex of a base element takes the base's value (overlap vertices, and the vertices on the boundary
between a large component and the base, come from the base: no averaging there); every other vertex lies in large
elements only and takes its aligned component's value, averaged in the rare case where two large components touch
at a vertex without sharing an edge. Vertices in no element follow (1 - t) V0 + t V1.

Setup (segmentation, submeshes, Kabsch, logs, the sub-interpolations with their factorisations, the stitching
order) happens once; each t costs the sub-interpolations' solves, one 3 x 3 SVD per stitch and batched gathers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from ..elements.edge_frames import edge_frames
from ..errors import LieshapeError, UnrepresentableError
from ..groups.se3 import SE3, nearest_rotation
from ..registry import MESH_INTERPOLATION
from .base import check_pair, check_time, finite_result
from .dual_graph import dual_graph
from .encoding import mesh_log
from .interpolate import MeshInterpolation

COS_TOL = 1e-9  # dot(N0, N1) must be below -COS_TOL: a normal turned by 90 degrees up to round-off stays small
CRITERIA = ("normal", "rotation")
SUB_METHODS = MESH_INTERPOLATION.subset("lie", "lie-unwrap")  # what each piece may use
STITCHES = ("base", "chain")


def kabsch(A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Proper rotation R and translation d minimising sum ||R a_i + d - b_i||^2 over point pairs A, B (k, 3).

    >>> R, d = kabsch(np.eye(3), np.eye(3)[[1, 2, 0]] + 1.0)
    >>> bool(np.allclose(np.eye(3) @ R.T + d, np.eye(3)[[1, 2, 0]] + 1.0)), bool(np.isclose(np.linalg.det(R), 1.0))
    (True, True)
    """
    ca, cb = A.mean(axis=0), B.mean(axis=0)
    P, Q = A - ca, B - cb
    # R is invariant to scaling both point sets: a power of 2 brings them to ~1, so that H cannot overflow
    big = max(float(np.abs(P).max(initial=0.0)), float(np.abs(Q).max(initial=0.0)))
    if not np.isfinite(big):
        raise UnrepresentableError("the stitched components' positions overflow float64 (use a smaller |t|)")
    if big > 0.0:
        shift = -np.frexp(big)[1]
        P, Q = np.ldexp(P, shift), np.ldexp(Q, shift)
    U, _, Vt = np.linalg.svd(P.T @ Q)
    s = np.sign(np.linalg.det(Vt.T @ U.T)) or 1.0
    R = Vt.T @ np.diag([1.0, 1.0, s]) @ U.T
    return R, cb - R @ ca


def _unit_normals(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)


def _frames(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Edge frames (m, 3, 3), columns e1, e2 and e3 (tets) or the unit normal (triangles)."""
    return edge_frames(np.asarray(V, dtype=float)[F])


def rotation_cosines(V0: np.ndarray, V1: np.ndarray, F: np.ndarray) -> np.ndarray:
    """cos of each element's rotation angle (polar part of its deformation gradient V0 -> V1), batched: (m,)."""
    G = _frames(V1, F) @ np.linalg.inv(_frames(V0, F))
    R = nearest_rotation(G)  # inverted element: nearest proper rotation
    return 0.5 * (np.trace(R, axis1=1, axis2=2) - 1.0)


def _incidence(F: np.ndarray, n: int) -> sp.csr_matrix:
    m, k = F.shape
    return sp.csr_matrix((np.ones(m * k), (np.repeat(np.arange(m), k), F.ravel())), shape=(m, n))


def _grow(A: sp.csr_matrix, elements: np.ndarray, allowed: np.ndarray, rings: int) -> np.ndarray:
    """Boolean element mask: ``elements`` plus the ``allowed`` elements within ``rings`` vertex-sharing rings."""
    out = elements.copy()
    for _ in range(rings):
        touched = np.asarray(A.T @ out.astype(float)).ravel() > 0
        out |= allowed & (np.asarray(A @ touched.astype(float)).ravel() > 0)
    return out


@dataclass
class Segments:
    """The segmentation: ``flagged`` (turned > 90 degrees), ``large`` (flagged + 1-ring), component labels of the
    large elements (``-1`` on the base), of the base elements (``-1`` on large ones), and per large component its
    extended element set and its overlap with the base (boolean (m,) masks)."""

    flagged: np.ndarray
    large: np.ndarray
    large_labels: np.ndarray
    base_labels: np.ndarray
    extended: list[np.ndarray]
    overlap: list[np.ndarray]

    @property
    def n_large(self) -> int:
        return len(self.extended)

    @property
    def n_base(self) -> int:
        return int(self.base_labels.max()) + 1 if self.base_labels.size else 0


def segments(V0, V1, F, criterion=None, overlap_rings: int = 3, absorb_islands: bool = True) -> Segments:
    """Segment (V0 -> V1, F) into large-deformation components and the base (module docstring, steps 1-3).

    The normal test sees only turns that tilt the normal: a face turned about its own normal (the sides of a tube
    bent in their own plane, the end caps of a twisted bar) stays "small" however far it turns.
    """
    V0, V1, F = check_pair(V0, V1, F)
    m, k = F.shape
    criterion = criterion or ("normal" if k == 3 else "rotation")
    if criterion not in CRITERIA:
        raise LieshapeError(f"unknown criterion {criterion!r}; choose one of {', '.join(CRITERIA)}")
    if criterion == "normal":
        if k != 3:
            raise LieshapeError("the normal criterion needs triangles; use criterion='rotation' for tetrahedra")
        flagged = np.einsum("ij,ij->i", _unit_normals(V0, F), _unit_normals(V1, F)) < -COS_TOL
    else:
        flagged = rotation_cosines(V0, V1, F) < -COS_TOL
    A = _incidence(F, len(V0))
    everything = np.ones(m, dtype=bool)
    large = _grow(A, flagged, everything, 1)
    dual = dual_graph(F)
    large_labels, base_labels, extended = _split(A, dual, large, overlap_rings)
    if absorb_islands and extended:
        # a base component lying wholly inside one large component's overlap has nothing of its own to stitch to
        islands = [
            b
            for b in range(base_labels.max() + 1)
            if extended[_owner(extended, base_labels == b)][base_labels == b].all()
        ]
        if islands:
            large = large | np.isin(base_labels, islands)
            large_labels, base_labels, extended = _split(A, dual, large, overlap_rings)
    return Segments(flagged, large, large_labels, base_labels, extended, [Ej & ~large for Ej in extended])


def _owner(extended: list[np.ndarray], mask: np.ndarray) -> int:
    """The extended large component holding the most of the masked elements."""
    return int(np.argmax([np.count_nonzero(Ej & mask) for Ej in extended]))


def _split(A, dual, large, rings):
    large_labels = _labels(dual, large)
    base_labels = _labels(dual, ~large)
    n_large = int(large_labels.max()) + 1 if large.any() else 0
    extended = [_grow(A, large_labels == j, ~large, rings) for j in range(n_large)]
    return large_labels, base_labels, extended


def _labels(dual: sp.csr_matrix, mask: np.ndarray) -> np.ndarray:
    """Connected components of the masked elements over the dual graph: labels 0.. on them, -1 elsewhere."""
    idx = np.flatnonzero(mask)
    out = np.full(len(mask), -1)
    if idx.size:
        out[idx] = connected_components(dual[idx][:, idx], directed=False)[1]
    return out


def _submesh(F: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertex ids (sorted) of the masked elements and the elements re-indexed onto them."""
    verts, local = np.unique(F[mask], return_inverse=True)
    return verts, local.reshape(-1, F.shape[1])


@dataclass
class _Component:
    verts: np.ndarray  # global ids of E_j's vertices
    interp: MeshInterpolation  # Alg. 5 of V0 -> R^T (V1 - d) on E_j
    xi: np.ndarray  # (6,) principal log of the rigid alignment g_j
    overlaps: dict[int, tuple[np.ndarray, np.ndarray]]  # base component -> overlap vertices (in verts, in base)
    own_local: np.ndarray  # positions in ``verts`` of the vertices this component gives (in no base element)
    own: np.ndarray  # their global ids


def _apply(R: np.ndarray, d: np.ndarray, Y: np.ndarray) -> np.ndarray:
    return Y @ R.T + d


def still_element(V0, V1, F) -> np.ndarray:
    """The anchor used when none is given: the element that turns least between the meshes (principal angle), the
    first in element order among equally still ones (within 1e-9 rad), the same convention as ``unwrap``."""
    angle = np.linalg.norm(mesh_log(V0, V1, F).D[:, :3], axis=1)
    return np.array([int(np.argmin(np.round(angle / 1e-9)))])


def recommended(V0, V1, F, reconstruct="poisson") -> SegmentedInterpolation:
    """``lie-segmented`` as the CLI runs it: Alg. 6 with the rotation test, lie-unwrap on each piece and chained
    stitching from the stillest element (beyond the thesis; ``SegmentedInterpolation()`` defaults are the thesis')."""
    return SegmentedInterpolation(V0, V1, F, reconstruct, criterion="rotation", method="lie-unwrap", stitch="chain")


class SegmentedInterpolation:
    """Vertices at any t along Alg. 6's path from (V0, F) to (V1, F); see the module docstring.

    ``criterion``: "normal" (default for triangles, the thesis) or "rotation" (default for tets). ``method``: the
    Alg. 5 variant used on every piece ("lie", the thesis, or "lie-unwrap"). ``reconstruct``: "poisson" or "ls".
    ``stitch``: "base" (the thesis: every base component stays where Alg. 5 puts it, each large component is aligned
    to all the base it overlaps) or "chain" (beyond the thesis: only the base component holding ``anchor`` (element
    ids; default the largest base component) stays put; breadth-first over the component graph each large
    component is aligned to the already placed base it overlaps, and each further base component is then aligned to
    that large component on their overlap, so rotations add up along the chain). The anchor matters: a band turned
    by 2 pi k looks as still as the truly fixed end, and anchoring on it gives the truth up to a spin by 2 pi k t.
    """

    def __init__(
        self,
        V0,
        V1,
        F,
        reconstruct="poisson",
        criterion=None,
        overlap_rings: int = 3,
        method="lie",
        stitch="base",
        anchor=None,
        absorb_islands: bool = True,
    ):
        MESH_INTERPOLATION.check(method, among=SUB_METHODS)
        if stitch not in STITCHES:
            raise LieshapeError(f"unknown stitch {stitch!r}; choose one of {', '.join(STITCHES)}")
        self.V0, self.V1, self.F = check_pair(V0, V1, F)
        if stitch == "chain" and anchor is None:
            anchor = still_element(self.V0, self.V1, self.F)
        n = len(self.V0)
        self.segments = seg = segments(self.V0, self.V1, self.F, criterion, overlap_rings, absorb_islands)
        used = np.zeros(n, dtype=bool)
        used[self.F.ravel()] = True
        self.unused = np.flatnonzero(~used)
        self.base_verts, Fb = _submesh(self.F, ~seg.large)
        self.base = None
        if len(Fb):
            self.base = MeshInterpolation(self.V0[self.base_verts], self.V1[self.base_verts], Fb, method, reconstruct)
        base_pos = np.full(n, -1)
        base_pos[self.base_verts] = np.arange(len(self.base_verts))
        # vertices of each base component, as positions in the base's vertex list
        self._base_parts = [base_pos[np.unique(self.F[seg.base_labels == b])] for b in range(seg.n_base)]
        self.components: list[_Component] = []
        share = np.zeros(n)
        for Ej, Oj in zip(seg.extended, seg.overlap, strict=True):
            verts, Fj = _submesh(self.F, Ej)
            R, d = kabsch(self.V0[verts], self.V1[verts])
            g = np.eye(4)
            g[:3, :3], g[:3, 3] = R, d
            residual = (self.V1[verts] - d) @ R  # R^T (V1 - d), row-wise
            interp = MeshInterpolation(self.V0[verts], residual, Fj, method, reconstruct)
            overlaps = {}
            for b in np.unique(seg.base_labels[Oj]):
                ov = np.unique(self.F[Oj & (seg.base_labels == b)])
                overlaps[int(b)] = (np.searchsorted(verts, ov), base_pos[ov])
            own_local = np.flatnonzero(base_pos[verts] < 0)
            self.components.append(_Component(verts, interp, SE3.log(g), overlaps, own_local, verts[own_local]))
            share[verts[own_local]] += 1.0
        self._share = share
        self._schedule = self._plan(stitch, anchor)

    def _plan(self, stitch: str, anchor) -> list[tuple]:
        """The stitching order, fixed at setup: ("large", j, placed base components it aligns to; none: it stays
        as it is) and ("base", b, j): align base component b to the already aligned large component j."""
        seg, n_large = self.segments, self.n_large
        if stitch == "base":
            return [("large", j, sorted(c.overlaps)) for j, c in enumerate(self.components)]
        # chain: breadth-first over the bipartite component graph from the roots
        sizes = np.bincount(seg.base_labels[seg.base_labels >= 0], minlength=seg.n_base)
        roots = []
        if anchor is not None:
            a = np.asarray(anchor, dtype=np.int64)
            roots += [("base", int(b)) for b in np.unique(seg.base_labels[a]) if b >= 0]
            roots += [("large", int(j)) for j in np.unique(seg.large_labels[a]) if j >= 0]
        roots += [("base", int(b)) for b in np.argsort(-sizes, kind="stable")]  # then the unreached, largest first
        roots += [("large", j) for j in range(n_large)]  # large components touching no base at all
        neighbours = {("base", b): [] for b in range(seg.n_base)}
        for j, c in enumerate(self.components):
            for b in c.overlaps:
                neighbours[("base", b)].append(("large", j))
        placed, plan = set(), []
        for root in roots:
            if root in placed:
                continue
            placed.add(root)
            if root[0] == "large":
                plan.append(("large", root[1], []))
            queue = [root]
            while queue:
                kind, i = queue.pop(0)
                for node in (
                    neighbours[(kind, i)] if kind == "base" else [("base", b) for b in self.components[i].overlaps]
                ):
                    if node in placed:
                        continue
                    placed.add(node)
                    queue.append(node)
                    if node[0] == "large":
                        j = node[1]
                        plan.append(
                            ("large", j, sorted(b for b in self.components[j].overlaps if ("base", b) in placed))
                        )
                    else:
                        plan.append(("base", node[1], i))
        return plan

    @property
    def n_large(self) -> int:
        return self.segments.n_large

    def component_at(self, j: int, t: float) -> np.ndarray:
        """Extended large component j at t before stitching: exp(t log g_j) applied to Alg. 5 of the residual."""
        c = self.components[j]
        g = SE3.exp(float(t) * c.xi)
        return _apply(g[:3, :3], g[:3, 3], c.interp(t))

    def __call__(self, t: float) -> np.ndarray:
        """Vertices (n, 3) at t; NonFiniteError / UnrepresentableError as ``MeshInterpolation``."""
        t = check_time(t)
        out = np.zeros_like(self.V0)
        if self.unused.size:
            out[self.unused] = (1.0 - t) * self.V0[self.unused] + t * self.V1[self.unused]
        Yb = self.base(t) if self.base is not None else np.zeros((0, 3))
        aligned = {}
        for kind, i, other in self._schedule:
            if kind == "large":
                c = self.components[i]
                Y = self.component_at(i, t)
                if other:
                    src = np.concatenate([c.overlaps[b][0] for b in other])
                    dst = np.concatenate([c.overlaps[b][1] for b in other])
                    Y = _apply(*kabsch(Y[src], Yb[dst]), Y)
                aligned[i] = Y
            else:  # base component i follows the aligned large component ``other``
                src_local, dst_base = self.components[other].overlaps[i]
                part = self._base_parts[i]
                Yb[part] = _apply(*kabsch(Yb[dst_base], aligned[other][src_local]), Yb[part])
        out[self.base_verts] = Yb
        acc = np.zeros_like(self.V0)
        for j, c in enumerate(self.components):
            acc[c.own] += aligned[j][c.own_local]
        own = self._share > 0
        out[own] = acc[own] / self._share[own, None]
        return finite_result(out, t)
