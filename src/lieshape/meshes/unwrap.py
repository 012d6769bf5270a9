"""Rotation unwrapping over the dual graph: log branches past pi (beyond the thesis, cf. sec. 5.3.2).

The principal log gives each element's relative rotation an angle in [0, pi], so a bar twisted by 3 pi
interpolates the short way round. Like phase unwrapping, we pick per element the branch w + 2 pi k w/|w| (k in Z)
closest to its already-unwrapped neighbours, breadth-first over the dual graph from the least-rotated element of
each connected component (one compiled pass over the elements in BFS order, :func:`fill_branches`). The rotation
parts of the left-trivialised tangents are all world-frame vectors (log(R_p^T R_q) = -log of the world rotation
R_q^T R_p), so neighbours compare directly. The translation part is recomputed for the new branch,
v = V(w')^-1 d; where w' is near a non-zero multiple of 2 pi, V is singular and the element's screw axis is
undetermined: its ``reliability`` drops to 0 there, and the reconstruction does not use such elements to place
the mesh.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numba import njit
from scipy.sparse.csgraph import connected_components, shortest_path

from ..groups.kernel_cache import guard
from ..groups.vectors import cross

TWO_PI = 2.0 * np.pi


def unwrap_rotations(w: np.ndarray, adjacency: sp.csr_matrix, anchor=None) -> np.ndarray:
    """Rotation vectors (m, 3) with angles in [0, pi] -> unwrapped (m, 3), consistent over ``adjacency``.

    The branch is fixed per connected component at a reference element that keeps its principal angle: the
    ``anchor`` elements when given (e.g. the part that stays in place), else the least-rotated element. Several
    elements can be equally still (a bar twisted by 2 pi k is unchanged at both ends and at every 2 pi section);
    then the first one in element order is the reference (a convention: pass ``anchor`` to choose).
    """
    level = bfs_levels(np.linalg.norm(w, axis=1), adjacency, anchor)
    return fill_branches(w, w, level == 0, adjacency)


def fill_branches(w: np.ndarray, values: np.ndarray, known: np.ndarray, adjacency: sp.csr_matrix) -> np.ndarray:
    """Rotation vectors (m, 3): ``values`` where ``known`` (m,) is True, kept as they are; every other element gets
    the branch of its principal ``w`` nearest to the (adjacency-weighted) mean of its neighbours one BFS level
    closer to the known ones, level by level outwards. Elements not connected to a known one keep ``w``.

    One compiled pass over the elements in BFS order (``_fill_in_order``), each element's reference summed over
    its row of ``adjacency`` in the row's own order: the same sums as the level-batched sparse products of
    :func:`fill_branches_reference`, bit for bit."""
    w = np.ascontiguousarray(w, dtype=float)
    out = np.ascontiguousarray(np.where(known[:, None], values, w), dtype=float)
    level = hops_from(known, adjacency)
    order = np.flatnonzero(np.isfinite(level) & (level > 0))
    order = order[np.argsort(level[order], kind="stable")]
    A = adjacency.tocsr()
    theta, axis = principal_axis(w)
    _fill_in_order(order, level, A.indptr, A.indices, A.data.astype(float), theta, axis, out)
    return out


def fill_branches_reference(w, values, known, adjacency) -> np.ndarray:
    """:func:`fill_branches` one BFS level at a time with sparse products (a Python loop over the levels): the
    reference the compiled pass is tested against."""
    out = np.where(known[:, None], values, w)
    level = hops_from(known, adjacency)
    A = adjacency.tocsr()
    done = known.copy()
    finite = np.isfinite(level)
    for d in range(1, int(level[finite].max()) + 1 if finite.any() else 0):
        front = np.flatnonzero(level == d)
        ref = (A[front] @ (out * done[:, None])) / np.maximum(A[front] @ done.astype(float), 1.0)[:, None]
        out[front] = nearest_branch(w[front], ref)
        done[front] = True
    return out


@njit(cache=True)
def _fill_in_order(order, level, indptr, indices, data, theta, axis, out):
    """For each element i of ``order`` (ascending level): ref = the weighted mean of ``out`` over its neighbours
    of lower level, then out[i] = the branch of (theta_i, axis_i) nearest ref (:func:`nearest_branch`)."""
    ref = np.empty(3)
    for i in order:
        li = level[i]
        ref[:] = 0.0
        cnt = 0.0
        for t in range(indptr[i], indptr[i + 1]):
            j = indices[t]
            if level[j] < li:
                a = data[t]
                ref[0] += a * out[j, 0]
                ref[1] += a * out[j, 1]
                ref[2] += a * out[j, 2]
                cnt += a
        cnt = max(cnt, 1.0)
        r0, r1, r2 = ref[0] / cnt, ref[1] / cnt, ref[2] / cnt
        th = theta[i]
        a0, a1, a2 = axis[i, 0], axis[i, 1], axis[i, 2]
        if not th > 1e-12:
            rn = np.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
            if rn > 1e-12:
                a0, a1, a2 = r0 / rn, r1 / rn, r2 / rn
        k = np.round((a0 * r0 + a1 * r1 + a2 * r2 - th) / TWO_PI)
        ang = th + TWO_PI * k
        out[i, 0], out[i, 1], out[i, 2] = a0 * ang, a1 * ang, a2 * ang


def hops_from(sources: np.ndarray, adjacency: sp.csr_matrix) -> np.ndarray:
    """Hop distance (m,) over ``adjacency`` from the nearest of the ``sources`` (a boolean mask; inf where no source
    is connected): one C call through a virtual node linked to every source, no per-element loop."""
    m = adjacency.shape[0]
    ids = np.flatnonzero(sources)
    link = sp.coo_matrix((np.ones(len(ids)), (np.full(len(ids), m), ids)), shape=(m + 1, m + 1))
    G = sp.bmat([[adjacency, None], [None, sp.csr_matrix((1, 1))]]).tocsr() + link.tocsr()
    return shortest_path(G, directed=False, unweighted=True, indices=m)[:m] - 1


def bfs_levels(theta: np.ndarray, adjacency: sp.csr_matrix, anchor=None) -> np.ndarray:
    """Hop distance (m,) of every element from its connected component's reference element over ``adjacency``:
    the ``anchor`` elements when given, else the least-rotated (``theta`` (m,), ties to the first in element
    order)."""
    m = len(theta)
    _, labels = connected_components(adjacency, directed=False)
    if anchor is not None:
        key = np.where(np.isin(np.arange(m), np.asarray(anchor, dtype=int)), 0.0, 1.0)  # anchors first
    else:
        key = np.round(theta / 1e-9)  # equal up to 1e-9 rad counts as equally still: first index wins
    by = np.lexsort((np.arange(m), key, labels))
    seeds = by[np.r_[True, labels[by][1:] != labels[by][:-1]]]
    source = np.zeros(m, dtype=bool)
    source[seeds] = True
    return hops_from(source, adjacency).astype(int)


def principal_axis(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Angles theta (m,) and unit axes (m, 3) of rotation vectors w (m, 3); the axis is 0 where theta <= 1e-12."""
    theta = np.linalg.norm(w, axis=1)
    return theta, np.where(theta[:, None] > 1e-12, w / np.maximum(theta, 1e-300)[:, None], 0.0)


def nearest_branch(w: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Rotation vectors w (m, 3), angles in [0, pi], moved to the branch a (theta + 2 pi k), k in Z, nearest to
    ``ref`` (m, 3). An element without its own axis (theta ~ 0) takes the reference's direction."""
    theta, a = principal_axis(w)
    rn = np.linalg.norm(ref, axis=1, keepdims=True)
    a = np.where((theta[:, None] > 1e-12) | (rn <= 1e-12), a, ref / np.maximum(rn, 1e-300))
    k = np.round((np.sum(a * ref, axis=1) - theta) / TWO_PI)
    return a * (theta + TWO_PI * k)[:, None]


def translation_for_rotation(w: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """v = V(w)^-1 d for rotation vectors of any angle, and a reliability in [0, 1] (0 near 2 pi k, k != 0)."""
    theta = np.linalg.norm(w, axis=1)
    half = 0.5 * theta
    s = np.sin(half)
    k = np.round(theta / TWO_PI)
    gap = np.abs(theta - TWO_PI * k)
    singular = (k != 0) & (np.abs(s) < 1e-3)
    small = theta < 0.1
    safe_t = np.where(small | singular, 1.0, theta)
    e = (1.0 - 0.5 * safe_t * np.cos(0.5 * safe_t) / np.where(singular | small, 1.0, s)) / safe_t**2
    e = np.where(small, 1 / 12 + theta**2 / 720, np.where(singular, 0.0, e))
    wxd = cross(w, d)
    v = d - 0.5 * wxd + e[:, None] * cross(w, wxd)
    reliability = np.where(k != 0, np.clip(gap / 0.5, 0.0, 1.0), 1.0)
    return v, reliability


guard(__name__)
