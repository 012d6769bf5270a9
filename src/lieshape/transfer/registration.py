"""Non-rigid registration of a source triangle mesh onto a target, and the triangle correspondence it gives
(Sumner & Popovic 2004, sec. 5; ``transfer --correspondence closest-point``).

The source reference's vertices x (and one fourth vertex per face, as in Sumner's gradients: ``sumner``) are
deformed onto the target by minimising

    E(x) = w_S E_S + w_I E_I + w_C E_C + w_M E_M,
    E_S = sum_(i ~ j) ||T_i - T_j||_F^2    faces sharing an edge: neighbouring affine maps agree,
    E_I = sum_i ||T_i - I||_F^2            every face's map stays near the identity,
    E_C = sum_v ||x_v - c_v||^2            every vertex near its closest valid point c_v on the target,
    E_M = sum_k ||B_k x - m_k||^2          the markers on their target positions,

T_i = V~_i(x) V~_i(P0)^-1 face i's deformation gradient. Sumner eliminates the marker vertices; here they are a
penalty of weight w_M >> w_C, which takes face markers (B_k: the centroid) as well. Phase 1: w_C = 0 (markers,
smoothness and identity only); phase 2: w_C grows over ``closest_weights`` with ``updates`` closest-point updates
per weight. The quadratic's matrix is the same for x, y and z and fixed for one w_C: factored once per weight
(``SparseSolver``), solved per update. Positions are measured in units of ``diag(target) / SUMNER_DIAGONAL``
(Sumner's horse and camel are 1.4 across), so that his weights w_S = 1, w_I = 0.001, w_C up to 5000 mean the
same on a mesh of any size.

Closest valid point: among the ``candidates`` nearest target vertices (cKDTree), the nearest whose vertex normal
is less than 90 degrees from the source vertex's, projected onto its tangent plane (a point of the surface near
the vertex, so that the target's tessellation does not snap the registration); with none valid the vertex is
left where it is (c_v = x_v).

Correspondence (:func:`triangle_pairs`): a triangle of the registered source and one of the target are compatible
when their centroids are within ``threshold`` (a fraction of the target's diagonal) and their normals less than
90 degrees apart. Every source triangle is paired with its nearest compatible target triangle and every target
triangle with its nearest compatible source triangle: the union of both directions, so one source triangle may
serve several target triangles and a target triangle several source triangles. A target triangle without a
compatible source triangle takes the nearest source triangle (counted in ``fallbacks``).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from ..elements.edge_frames import edge_frames
from ..errors import LieshapeError
from ..io.progress import stage
from ..linalg.cholesky import SparseSolver
from ..meshes.dual_graph import shared_sides
from .markers import Markers

__all__ = [
    "SUMNER_DIAGONAL",
    "closest_valid_points",
    "gradient_operator",
    "register",
    "triangle_pairs",
    "vertex_normals",
]

SUMNER_DIAGONAL = 1.4  # bounding-box diagonal of Sumner's horse and camel, the size his weights were chosen at
CLOSEST_WEIGHTS = (1.0, 500.0, 2000.0, 5000.0)  # w_C over phase 2 (Sumner: from 1 to 5000 in four steps)
_D = np.array([[-1.0, -1.0, -1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])  # x_face (4,) -> edges
_EPS = 1e-9  # a proximal pull of every unknown to its last value: a component without markers stays solvable


def gradient_operator(V0: np.ndarray, F: np.ndarray) -> tuple[sp.csr_matrix, np.ndarray]:
    """Sumner's deformation gradients as a linear map: A (3 m, N) with (A x)[3 i + r] = T_i(x)[c, r] for column c
    of x (N, 3), T_i(x) = V~_i(x) V~_i(V0)^-1; N = n + m for triangles (x's last m rows their fourth vertices), n
    for tets. Also the unknowns of each element, (m, 4)."""
    V0, F = np.asarray(V0, dtype=float), np.asarray(F, dtype=np.int64)
    m, n = len(F), len(V0)
    tri = F.shape[1] == 3
    W = np.linalg.inv(edge_frames(V0[F], normal="sqrt"))  # Sumner's frames V~  # (m, 3, 3)
    coef = _D[None] @ W  # (m, 4, 3): T_i[c, r] = sum_a x[idx_a, c] coef[i, a, r]
    idx = np.concatenate([F, (n + np.arange(m))[:, None]], axis=1) if tri else F
    rows = (3 * np.arange(m)[:, None, None] + np.arange(3)[None, None, :]).repeat(4, axis=1)  # (m, 4, 3)
    cols = np.broadcast_to(idx[:, :, None], (m, 4, 3))
    A = sp.csr_matrix((coef.ravel(), (rows.ravel(), cols.ravel())), shape=(3 * m, n + m if tri else n))
    return A, idx


def face_normals(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Unnormalised face normals (m, 3), twice the area long."""
    return np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])


def vertex_normals(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Area-weighted unit vertex normals (n, 3); a vertex in no face gets 0."""
    fn = face_normals(V, F)
    N = np.stack([np.bincount(F.ravel(), np.repeat(fn[:, c], 3), len(V)) for c in range(3)], axis=1)
    return N / np.maximum(np.linalg.norm(N, axis=1, keepdims=True), 1e-300)


def _nearest_valid(tree: cKDTree, points, normals, tree_normals, k: int, bound=np.inf):
    """For each point, the nearest of its k nearest tree points within ``bound`` whose normal has a positive dot
    with its own: (index (q,), found (q,) bool)."""
    k = min(k, tree.n)
    d, j = tree.query(points, k=k, distance_upper_bound=bound)
    d, j = d.reshape(len(points), k), j.reshape(len(points), k)
    jj = np.minimum(j, tree.n - 1)  # missing neighbours come back as index n (distance inf)
    ok = np.isfinite(d) & (np.einsum("qkc,qc->qk", tree_normals[jj], normals) > 0)
    first = ok.argmax(axis=1)
    return jj[np.arange(len(points)), first], ok.any(axis=1)


def closest_valid_points(X, NX, tree: cKDTree, VQ, NQ, candidates: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """Closest valid points c (n, 3) of the vertices X (normals NX) on the target (vertices VQ in ``tree``, normals
    NQ): the nearest compatible vertex's tangent-plane foot; X itself where none is valid. Also ``found`` (n,)."""
    q, found = _nearest_valid(tree, X, NX, NQ, candidates)
    nq = NQ[q]
    c = X - nq * np.einsum("ij,ij->i", X - VQ[q], nq)[:, None]
    c[~found] = X[~found]
    return c, found


def _marker_rows(markers: Markers, FP: np.ndarray, n: int, N: int) -> sp.csr_matrix:
    """B (k, N): the source marker points as rows over the unknowns (a vertex, or a face's centroid)."""
    s = markers.pairs[:, 0]
    k = len(s)
    if markers.kind == "vertex":
        return sp.csr_matrix((np.ones(k), (np.arange(k), s)), shape=(k, N))
    return sp.csr_matrix((np.full(3 * k, 1.0 / 3.0), (np.repeat(np.arange(k), 3), FP[s].ravel())), shape=(k, N))


def register(
    VP,
    FP,
    VQ,
    FQ,
    markers: Markers,
    *,
    w_smooth: float = 1.0,
    w_identity: float = 0.001,
    w_marker: float = 1e6,
    closest_weights=CLOSEST_WEIGHTS,
    updates: int = 3,
    candidates: int = 8,
    name: str = "markers",
) -> np.ndarray:
    """The source vertices VP (n, 3) deformed onto the target (VQ, FQ) by ``markers`` and closest valid points
    (module docstring): (n, 3)."""
    VP, VQ = np.asarray(VP, dtype=float), np.asarray(VQ, dtype=float)
    FP, FQ = np.asarray(FP, dtype=np.int64), np.asarray(FQ, dtype=np.int64)
    if FP.shape[1] != 3 or FQ.shape[1] != 3:
        raise LieshapeError("closest-point correspondence needs triangle meshes (tetrahedra: use weights)")
    markers.faces(VP, FP, VQ, FQ, name)  # checks the ranges
    _, target_points = markers.points(VP, FP, VQ, FQ)
    unit = max(float(np.linalg.norm(VQ.max(axis=0) - VQ.min(axis=0))), 1e-300) / SUMNER_DIAGONAL
    X0, Y = VP / unit, VQ / unit
    n, m = len(VP), len(FP)
    A, _ = gradient_operator(X0, FP)  # (3m, N)
    N = A.shape[1]
    a, b, _ = shared_sides(FP)
    D = sp.csr_matrix((np.r_[np.ones(len(a)), -np.ones(len(a))], (np.r_[np.arange(len(a)), np.arange(len(a))],
                       np.r_[a, b])), shape=(len(a), m))  # fmt: skip
    GS = sp.kron(D, sp.identity(3), format="csr") @ A  # T_i - T_j per shared edge
    B = _marker_rows(markers, FP, n, N)
    base = (w_smooth * (GS.T @ GS) + w_identity * (A.T @ A) + w_marker * (B.T @ B)).tocsr()
    base_rhs = w_identity * (A.T @ np.tile(np.eye(3), (m, 1))) + w_marker * (B.T @ (target_points / unit))
    vertex = sp.diags(np.r_[np.ones(n), np.zeros(N - n)])  # E_C acts on the mesh's vertices, not the fourth ones
    proximal = _EPS * sp.identity(N)
    fourth = X0[FP[:, 0]] + edge_frames(X0[FP], normal="sqrt")[:, :, 2]  # the rest's fourth vertices
    x = np.concatenate([X0, fourth])
    stage(f"registering the source onto the target: markers ({len(B.indptr) - 1})")
    x = SparseSolver(base + proximal).solve(base_rhs + _EPS * x)
    tree = cKDTree(Y)
    NQ = vertex_normals(Y, FQ)
    for wc in closest_weights:
        stage(f"registering the source onto the target: closest points, w_C = {wc:g}")
        solver = SparseSolver(base + wc * vertex + proximal)  # one factorisation per weight
        for _ in range(int(updates)):
            c, _found = closest_valid_points(x[:n], vertex_normals(x[:n], FP), tree, Y, NQ, candidates)
            rhs = base_rhs + _EPS * x
            rhs[:n] += wc * c
            x = solver.solve(rhs)
    return x[:n] * unit


def triangle_pairs(VS, FS, VT, FT, *, threshold: float = 0.05, candidates: int = 16) -> tuple[sp.csr_matrix, int]:
    """Pairs (m_T, m_S) of compatible triangles of a registered source (VS, FS) and a target (VT, FT), both
    directions (module docstring), each pair weight 1; and the number of target triangles that fell back to their
    nearest source triangle."""
    VS, VT = np.asarray(VS, dtype=float), np.asarray(VT, dtype=float)
    FS, FT = np.asarray(FS, dtype=np.int64), np.asarray(FT, dtype=np.int64)
    bound = threshold * float(np.linalg.norm(VT.max(axis=0) - VT.min(axis=0)))
    cs, ct = VS[FS].mean(axis=1), VT[FT].mean(axis=1)
    ns, nt = face_normals(VS, FS), face_normals(VT, FT)
    ts, tt = cKDTree(cs), cKDTree(ct)
    to_t, found_s = _nearest_valid(tt, cs, ns, nt, candidates, bound)  # source -> target
    to_s, found_t = _nearest_valid(ts, ct, nt, ns, candidates, bound)  # target -> source
    lost = np.flatnonzero(~found_t)
    if len(lost):
        to_s[lost] = ts.query(ct[lost], k=1)[1]
    src = np.arange(len(FS))[found_s]
    rows = np.r_[np.arange(len(FT)), to_t[found_s]]
    cols = np.r_[to_s, src]
    P = sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(len(FT), len(FS)))
    P.sum_duplicates()
    P.data[:] = 1.0  # a pair found in both directions counts once
    return P, len(lost)
