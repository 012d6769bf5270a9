"""Dense face correspondence from sparse markers by matching in weight space (thesis sec. 4.3.2, Alg. 4).

Both meshes get one weight per marker on their dual graphs (bounded biharmonic weights, the markers' faces as
handles: ``deform.weights.bbw_dual``). Target face i corresponds to the source faces C_i whose weight vectors are
nearest to its own: the thesis takes C_i = argmin_j ||w^P_j - w^Q_i|| (all ties); ``neighbours = K > 1`` (beyond
the thesis) takes the K nearest, weighted by a Gaussian of their distance, which smooths the map where
nearest-neighbour matching is noisy.

:func:`closest_point_correspondence` is Sumner & Popovic 2004's (sec. 5, ``registration``): the source registered
onto the target by the markers and closest valid points, then compatible triangles paired by centroid in both
directions (many-to-one and one-to-many; ``row_weights`` count each target face's pairs).

The result is a :class:`Correspondence`: a sparse (target faces x source faces) matrix whose rows are the
non-negative weights of C_i, summing to 1. Registered meshes (same faces) use :meth:`Correspondence.identity`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..errors import LieshapeError
from ..io.progress import stage
from ..meshes.dual_laplacian import element_measures
from ..registry import CORRESPONDENCE, HANDLE_WEIGHTS
from .markers import Markers

__all__ = [
    "Correspondence",
    "closest_point_correspondence",
    "dense_correspondence",
    "match_weights",
    "marker_correspondence",
]

_TIE = 1e-9  # relative: source faces within (1 + _TIE) of the nearest distance are ties (the thesis' C_i)


@dataclass
class Correspondence:
    """``matrix`` (m_target, m_source) CSR, rows non-negative and summing to 1."""

    matrix: sp.csr_matrix
    source_markers: np.ndarray | None = None  # marker faces (k,)
    target_markers: np.ndarray | None = None
    source_points: np.ndarray | None = None  # marker positions (k, 3): the vertices, or the faces' centroids
    target_points: np.ndarray | None = None
    row_weights: np.ndarray | None = None  # (m_target,) how much each target face counts (its pairs); None: 1
    source_registered: np.ndarray | None = None  # (n_source, 3) the source reference registered onto the target

    @classmethod
    def from_pairs(cls, pairs: sp.spmatrix, **fields) -> Correspondence:
        """From (target face, source face) pairs with weights (m_target, m_source), every row non-empty: the rows
        normalised, their sums kept as ``row_weights`` (Sumner's least squares over pairs)."""
        P = sp.csr_matrix(pairs, dtype=float)
        P.sum_duplicates()
        P.sort_indices()
        sums = np.asarray(P.sum(axis=1)).ravel()
        if (sums <= 0).any():
            raise LieshapeError(f"correspondence: target face {int(np.flatnonzero(sums <= 0)[0])} has no source face")
        return cls((sp.diags(1.0 / sums) @ P).tocsr(), row_weights=sums, **fields)

    @classmethod
    def identity(cls, m: int) -> Correspondence:
        return cls(sp.identity(m, format="csr"))

    @property
    def is_identity(self) -> bool:
        M = self.matrix
        return M.shape[0] == M.shape[1] and M.nnz == M.shape[0] and bool((M.indices == np.arange(M.shape[0])).all())

    @property
    def is_single(self) -> bool:
        """Every target face has exactly one source face."""
        return bool((np.diff(self.matrix.indptr) == 1).all())

    def nearest(self) -> np.ndarray:
        """For each target face, its source face of largest weight: (m_target,)."""
        M = self.matrix
        rows = np.repeat(np.arange(M.shape[0]), np.diff(M.indptr))
        order = np.lexsort((-M.data, rows))
        starts = M.indptr[:-1]
        return M.indices[order][starts]


def references(source_ref, source_faces, target_ref, target_faces, correspondence=None):
    """Checked (VP0, FP, VQ0, FQ, correspondence, registered) of a transfer: one element kind, and without a
    correspondence one connectivity (then the identity correspondence). ``registered``: the same faces."""
    VP0 = np.asarray(source_ref, dtype=float)
    FP = np.asarray(source_faces, dtype=np.int64)
    VQ0 = np.asarray(target_ref, dtype=float)
    FQ = np.asarray(target_faces, dtype=np.int64)
    if FP.shape[1] != FQ.shape[1]:
        raise LieshapeError("source and target must both be triangle meshes or both tetrahedral meshes")
    same = FP.shape == FQ.shape and np.array_equal(FP, FQ)
    if correspondence is None:
        if not same:
            raise LieshapeError(
                "the references differ in connectivity: give marker pairs (--markers) to find a correspondence"
            )
        correspondence = Correspondence.identity(len(FQ))
    if correspondence.matrix.shape != (len(FQ), len(FP)):
        raise LieshapeError(f"correspondence has shape {correspondence.matrix.shape}, expected ({len(FQ)}, {len(FP)})")
    return VP0, FP, VQ0, FQ, correspondence, same


def size_ratio(VP0, FP, VQ0, FQ) -> float:
    """How much larger the target is than the source: sqrt of the total area ratio (cube root of the volume ratio
    for tets). Scales the carried displacements when the meshes differ."""
    ratio = element_measures(VQ0, FQ).sum() / element_measures(VP0, FP).sum()
    return float(ratio ** (1.0 / (2 if np.shape(FQ)[1] == 3 else 3)))


def match_weights(WP: np.ndarray, WQ: np.ndarray, neighbours: int = 1, chunk: int = 2048) -> sp.csr_matrix:
    """Rows of WQ (m_Q, k) matched to rows of WP (m_P, k) by Euclidean distance (Alg. 4 lines 4-6).

    ``neighbours=1``: all nearest ties, equal weights (the thesis' C_i); K > 1: the K nearest with weights
    exp(-(d / d_K)^2), normalised. Brute force in chunks: a float32 BLAS pass picks K + 7 candidates per row,
    whose distances are then computed exactly (ties and order decided in float64).
    """
    WP = np.ascontiguousarray(WP, dtype=float)
    WQ = np.ascontiguousarray(WQ, dtype=float)
    if WP.ndim != 2 or WQ.ndim != 2 or WP.shape[1] != WQ.shape[1]:
        raise LieshapeError(f"weights of both meshes need one column per marker: {WP.shape} vs {WQ.shape}")
    K = int(neighbours)
    if K < 1 or K > len(WP):
        raise LieshapeError(f"neighbours must be in 1..{len(WP)}, got {neighbours}")
    pp = np.einsum("ij,ij->i", WP, WP)
    WP32 = WP.astype(np.float32)
    pp32 = pp.astype(np.float32)
    C = min(len(WP), K + 7)  # candidates from a float32 pass, then exact float64 distances for them
    rows, cols, vals = [], [], []
    for a in range(0, len(WQ), chunk):
        Q = WQ[a : a + chunk]
        approx = pp32[None, :] - 2.0 * (Q.astype(np.float32) @ WP32.T)
        cand = (
            np.argpartition(approx, C - 1, axis=1)[:, :C] if C < len(WP) else np.tile(np.arange(len(WP)), (len(Q), 1))
        )
        diff = WP[cand] - Q[:, None, :]
        d2 = np.einsum("ijk,ijk->ij", diff, diff)  # exact squared distances (len(Q), C)
        r = np.arange(a, a + len(Q))
        if K == 1:
            best = d2.min(axis=1)
            ii, jj = np.nonzero(d2 <= best[:, None] * (1.0 + _TIE) ** 2 + 1e-300)
            counts = np.bincount(ii, minlength=len(Q))
            rows.append(r[ii])
            cols.append(cand[ii, jj])
            vals.append(1.0 / counts[ii])
        else:
            sel = np.argsort(d2, axis=1)[:, :K]
            dk = np.take_along_axis(d2, sel, axis=1)
            scale = np.maximum(dk.max(axis=1, keepdims=True), 1e-300)
            w = np.exp(-dk / scale)
            w /= w.sum(axis=1, keepdims=True)
            rows.append(np.repeat(r, K))
            cols.append(np.take_along_axis(cand, sel, axis=1).ravel())
            vals.append(w.ravel())
    M = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(len(WQ), len(WP)))
    M.sum_duplicates()
    M.sort_indices()
    return M


def marker_correspondence(
    VP,
    FP,
    VQ,
    FQ,
    markers: Markers,
    *,
    weights: str = "biharmonic",
    neighbours: int = 1,
    cache_dir=None,
    name="markers",
) -> Correspondence:
    """Alg. 4: marker faces on both meshes, weights per marker on both dual graphs, matching in weight space.

    ``weights``: ``"biharmonic"`` (default: unconstrained, one factorisation for all markers; the weights overshoot
    [0, 1]) or ``"bbw"`` (bounded biharmonic, the thesis; the coupled QP grows with the number of markers).
    Both match equally well on a coarse -> fine cylinder (11 markers, bent by 90 degrees: 0.86 % of the
    bounding-box diagonal at most); the bounded solve costs far more, so it is not the default. ``cache_dir``
    keeps both meshes' weights and the matching (``match-<sha256>.npz``, keyed by both weight matrices and
    ``neighbours``), so that a batch job's setup on a rerun, or on every worker, reads them instead.
    """
    from ..deform import weights as dual_weights

    fs, ft = markers.faces(VP, FP, VQ, FQ, name)
    solve = dual_weights.bbw_dual if HANDLE_WEIGHTS.check(weights) == "bbw" else dual_weights.biharmonic_dual
    stage(f"marker weights ({weights}, {len(fs)} markers) on the source")
    WP = solve(VP, FP, [np.array([f]) for f in fs], cache_dir=cache_dir)
    stage(f"marker weights ({weights}, {len(ft)} markers) on the target")
    WQ = solve(VQ, FQ, [np.array([f]) for f in ft], cache_dir=cache_dir)
    stage(f"matching {len(FQ)} target faces to the source's in weight space")
    M = _cached_match(WP, WQ, neighbours, cache_dir)
    ps, pt = markers.points(VP, FP, VQ, FQ)
    return Correspondence(M, fs, ft, ps, pt)


def closest_point_correspondence(
    VP,
    FP,
    VQ,
    FQ,
    markers: Markers,
    *,
    threshold: float = 0.05,
    cache_dir=None,
    name="markers",
) -> Correspondence:
    """Sumner & Popovic 2004 sec. 5: the source reference registered onto the target by the markers and closest
    valid points (``registration.register``), then the compatible triangles of both meshes paired in both
    directions (``registration.triangle_pairs``; ``threshold`` a fraction of the target's diagonal). Target faces
    with several pairs average them (``row_weights``: their number). ``cache_dir`` keeps the pairs and the
    registered source (``closest-<sha256>.npz``, keyed by both meshes, the markers and ``threshold``)."""
    from .registration import register, triangle_pairs

    VP, VQ = np.asarray(VP, dtype=float), np.asarray(VQ, dtype=float)
    FP, FQ = np.asarray(FP, dtype=np.int64), np.asarray(FQ, dtype=np.int64)
    fs, ft = markers.faces(VP, FP, VQ, FQ, name)

    def compute():
        X = register(VP, FP, VQ, FQ, markers, name=name)
        stage(f"pairing {len(FQ)} target and {len(FP)} source triangles by closest compatible centroids")
        P, lost = triangle_pairs(X, FP, VQ, FQ, threshold=threshold)
        return P, {"registered": X, "fallbacks": np.array(lost)}

    header = f"lieshape-closest-v1:{markers.kind}:{float(threshold)!r}"
    inputs = [VP, FP, VQ, FQ, markers.pairs]
    P, extra = _cached_sparse(cache_dir, "closest", header, inputs, (len(FQ), len(FP)), compute)
    ps, pt = markers.points(VP, FP, VQ, FQ)
    return Correspondence.from_pairs(P, source_markers=fs, target_markers=ft, source_points=ps, target_points=pt,
                                     source_registered=extra["registered"])  # fmt: skip


def dense_correspondence(
    kind: str, VP, FP, VQ, FQ, markers: Markers, *, weights="biharmonic", neighbours=1, cache_dir=None, name="markers"
) -> Correspondence:
    """The correspondence named ``kind`` (``registry.CORRESPONDENCE``): ``"weights"`` (Alg. 4, with ``weights`` and
    ``neighbours``) or ``"closest-point"`` (Sumner & Popovic 2004)."""
    if CORRESPONDENCE.check(kind) == "closest-point":
        return closest_point_correspondence(VP, FP, VQ, FQ, markers, cache_dir=cache_dir, name=name)
    return marker_correspondence(VP, FP, VQ, FQ, markers, weights=weights, neighbours=neighbours,
                                 cache_dir=cache_dir, name=name)  # fmt: skip


def _cached_match(WP: np.ndarray, WQ: np.ndarray, neighbours: int, cache_dir) -> sp.csr_matrix:
    """``match_weights(WP, WQ, neighbours)``, stored under ``cache_dir`` (None: no cache) keyed by its inputs."""
    M, _ = _cached_sparse(cache_dir, "match", f"lieshape-match-v1:{int(neighbours)}", [WP, WQ], (len(WQ), len(WP)),
                          lambda: (match_weights(WP, WQ, neighbours), {}))  # fmt: skip
    return M


def _cached_sparse(cache_dir, prefix: str, header: str, inputs, shape, compute):
    """``compute()`` -> (CSR matrix of ``shape``, dict of extra arrays), stored under ``cache_dir`` (None: no cache)
    as ``PREFIX-<sha256>.npz``, the key a hash of ``header`` and the ``inputs`` arrays; written atomically, an
    unreadable or stale file recomputed."""
    import hashlib
    from pathlib import Path

    from ..io.arrays import atomic_write

    if cache_dir is None:
        return compute()
    h = hashlib.sha256(f"{header}\n".encode())
    for W in inputs:
        W = np.asarray(W)
        W = np.ascontiguousarray(W, dtype=np.float64 if W.dtype.kind == "f" else np.int64)
        h.update(f"{W.shape}\n".encode())
        h.update(W.tobytes())
    key = h.hexdigest()
    path = Path(cache_dir) / f"{prefix}-{key}.npz"
    if path.is_file():
        try:
            with np.load(path, allow_pickle=False) as z:
                if str(z["key"]) == key:
                    M = sp.csr_matrix((z["data"], z["indices"], z["indptr"]), shape=shape)
                    M.check_format(full_check=True)
                    return M, {k[6:]: z[k] for k in z.files if k.startswith("extra_")}
        except (OSError, ValueError, KeyError):
            pass  # unreadable or stale: recompute and overwrite
    M, extra = compute()
    M = sp.csr_matrix(M)

    def write(tmp):
        with open(tmp, "wb") as fh:
            arrays = {f"extra_{k}": np.asarray(v) for k, v in extra.items()}
            np.savez(fh, data=M.data, indices=M.indices, indptr=M.indptr, key=np.array(key), **arrays)

    atomic_write(path, write)
    return M, extra
