"""Entries of ``K^-1`` between chosen elements (Green's functions) without a full solve per element.

With the factor ``K = P^T L D L^T P`` (:class:`lieshape.linalg.supernodal.SupernodalLDL`) and ``y_i = D^-1/2
L^-1 P e_i``, every entry is a dot product, ``(K^-1)_ij = y_i . y_j``, and ``y_i`` is non-zero only on the path
from ``P(i)`` to the root of the elimination tree: a small part of the tree for the BBW energies (~1.5k of 85k
nodes for the 86k-face armadillo, ~3.3k of 102k on the 102.5k-face bar), which is what makes a Green's function
cheaper than a full solve. Two paths share exactly the ancestors of the two elements' lowest common ancestor, so
with each path stored from the root down (position t = depth t) the dot product runs over the common part of the two
paths: the held elements are sorted by postorder (a subtree's elements are then contiguous), tree nodes carrying the
same range of held elements are grouped, and each group adds one dense product; chains whose range is at least
``_MERGE`` of the one above join its product (zero-padded), so a few large products replace many thin ones.

``GreenFunctions(K).rows(E)`` returns the dense ``(K^-1)_EE`` and keeps the paths and the Gram entries of every
element it has seen, so a growing set costs only its new elements; ``solve(B)`` is the plain two-sided solve with
the same factor.
"""

from __future__ import annotations

import mmap

import numba as nb
import numpy as np
import scipy.sparse as sp

from .dense import submatrix
from .supernodal import SupernodalLDL

__all__ = ["GreenFunctions"]

_MERGE = 0.8  # a group of tree nodes joins the group above while its range is >= this fraction of that one's


def _huge_empty(shape) -> np.ndarray:
    """np.empty(shape) of float64 in anonymous memory advised to use transparent huge pages where the kernel has
    them. The held Gram and paths are written a row at a time, rows far apart: through 4 KB pages nearly every
    write of a fresh row is a page fault, through huge pages few are."""
    n = int(np.prod(shape)) * 8
    if n < (4 << 20) or not hasattr(mmap, "MADV_HUGEPAGE"):
        return np.empty(shape)
    m = mmap.mmap(-1, n)
    try:
        m.madvise(mmap.MADV_HUGEPAGE)
    except OSError:  # pragma: no cover - kernels without THP
        pass
    return np.frombuffer(m, dtype=np.float64).reshape(shape)


@nb.njit(cache=True)
def _on_paths(parent, starts, n):
    """Mask of the tree nodes on the paths from ``starts`` to their roots."""
    mark = np.zeros(n, np.bool_)
    for q in starts:
        j = q
        while j != -1 and not mark[j]:
            mark[j] = True
            j = parent[j]
    return mark


@nb.njit(cache=True)
def _merge_groups(parent, rows, g_start, g_lo, g_hi, ratio):
    """Chains of tree nodes carrying the same range of held elements (groups) are merged into the group above
    while their range is at least ``ratio`` of that group's (the rows then carry zeros outside their own range):
    fewer, larger products. Returns the row order, merged group starts and the merged groups' ranges."""
    ng = g_lo.shape[0]
    n = parent.shape[0]
    grp = np.full(n, -1, np.int64)
    for g in range(ng):
        for t in range(g_start[g], g_start[g + 1]):
            grp[rows[t]] = g
    up = np.full(ng, -1, np.int64)  # the group above each group
    for g in range(ng):
        top = rows[g_start[g]]
        for t in range(g_start[g], g_start[g + 1]):
            top = max(top, rows[t])  # ancestors come later in the factor's order
        if parent[top] >= 0:
            up[g] = grp[parent[top]]
    width = g_hi - g_lo
    target = np.full(ng, -1, np.int64)
    stack = np.empty(ng, np.int64)
    for g0 in range(ng):  # resolve each group's target after the group above it (no sort)
        top = 0
        g = g0
        while g >= 0 and target[g] < 0:
            stack[top] = g
            top += 1
            g = up[g]
        while top > 0:
            top -= 1
            g = stack[top]
            a = up[g]
            target[g] = target[a] if a >= 0 and width[g] >= ratio * width[target[a]] else g
    count = np.zeros(ng + 1, np.int64)  # groups by target: a counting sort
    for g in range(ng):
        count[target[g] + 1] += g_start[g + 1] - g_start[g]
    for g in range(ng):
        count[g + 1] += count[g]
    row_order = np.empty(rows.shape[0], np.int64)
    fill = count[:ng].copy()
    for g in range(ng):
        a = target[g]
        for t in range(g_start[g], g_start[g + 1]):
            row_order[fill[a]] = t
            fill[a] += 1
    starts = np.empty(ng + 1, np.int64)
    tg = np.empty(ng, np.int64)
    m = 0
    for a in range(ng):
        if count[a + 1] > count[a]:
            starts[m] = count[a]
            tg[m] = a
            m += 1
    starts[m] = rows.shape[0]
    return row_order, starts[: m + 1].copy(), g_lo[tg[:m]].copy(), g_hi[tg[:m]].copy()


@nb.njit(cache=True)
def _products(vals, col_off, depth, rows, row_lo, row_hi, g_start, g_lo, g_hi, is_new, new_rank, out):
    """out[new_rank[c], b] += sum_r y_c[r] y_b[r], for the request's elements c, b sorted by postorder, over groups
    of tree nodes ``rows[g_start[g]:g_start[g+1]]`` whose paths-ranges ``row_lo .. row_hi-1`` lie within the group's
    ``g_lo[g] .. g_hi[g]-1``; only the rows of the fresh elements (``is_new``) are formed."""
    for g in range(g_lo.shape[0]):
        r0, r1, lo, hi = g_start[g], g_start[g + 1], g_lo[g], g_hi[g]
        nn = 0
        for c in range(lo, hi):
            nn += is_new[c]
        if nn == 0:
            continue
        BT = np.zeros((hi - lo, r1 - r0))  # by element: each path is read along its depths (the rows' order)
        BNT = np.empty((nn, r1 - r0))
        m = 0
        for c in range(lo, hi):
            bt = BT[c - lo]
            o = col_off[c]
            for t in range(r1 - r0):
                if row_lo[r0 + t] <= c < row_hi[r0 + t]:
                    bt[t] = vals[o + depth[rows[r0 + t]]]
            if is_new[c]:
                BNT[m] = bt
                m += 1
        P = np.dot(BNT, BT.T)
        m = 0
        for c in range(lo, hi):
            if is_new[c]:
                a = new_rank[c]
                for b in range(hi - lo):
                    out[a, lo + b] += P[m, b]
                m += 1


@nb.njit(cache=True)
def _scatter_symmetric(G, rows, cols, block):
    """G[rows[a], cols[b]] = G[cols[b], rows[a]] = block[a, b], a row at a time (numpy's fancy write of the
    transpose strides across rows)."""
    for a in range(rows.shape[0]):
        ga = G[rows[a]]
        for b in range(cols.shape[0]):
            ga[cols[b]] = block[a, b]
    for b in range(cols.shape[0]):
        gb = G[cols[b]]
        for a in range(rows.shape[0]):
            gb[rows[a]] = block[a, b]


class GreenFunctions:
    """Factor K (n x n, symmetric positive definite) once; ``rows(E)`` -> dense ``(K^-1)_EE``; ``solve(B)``.

    ``max_held``: when more elements than this would be held, those not in the current request are forgotten
    (their paths and Gram entries; memory is ~8 (max_held^2 + max_held * path length) bytes).
    """

    def __init__(self, K: sp.spmatrix, *, max_held: int | None = None):
        self.n = K.shape[0]
        self.max_held = max_held
        self.factor = f = SupernodalLDL(K)
        self._pinv, self._parent, self._depth, self._post, self._first = f.pinv, f.parent, f.depth, f.post, f.first
        self.ids = np.zeros(0, dtype=np.int64)  # elements held, in order of arrival
        self._slot = np.full(self.n, -1, dtype=np.int64)
        self._offsets = np.zeros(0, dtype=np.int64)
        self._lengths = np.zeros(0, dtype=np.int64)
        self._vals = np.zeros(0)  # the paths' values, root first (position t: the ancestor at depth t)
        self._G = np.zeros((0, 0))  # by slot; allocated at max_held when given, else grown geometrically
        self._current = np.zeros(self.n, dtype=bool)  # the elements of the last request

    def solve(self, B: np.ndarray) -> np.ndarray:
        """K^-1 B for B (n,) or (n, r)."""
        return self.factor.solve(B)

    def solve_rows(self, rows: np.ndarray, B: np.ndarray) -> np.ndarray:
        """K^-1 B for the (n, r) B that is zero but on ``rows`` (distinct), where it is ``B`` (len(rows), r)."""
        return self.factor.solve_rows(rows, B)

    def rows(self, E: np.ndarray, *, lower: bool = False) -> np.ndarray:
        """Dense ``(K^-1)[E][:, E]`` for element indices E (repeats allowed); ``lower``: its lower triangle only (the
        rest zero), half the copying.

        Paths are computed once per element; products only between the elements that were not in the previous
        request and this request's elements (pairs of elements that stayed are known from before), so elements that
        have left the request cost nothing until they come back.
        """
        E = np.asarray(E, dtype=np.int64)
        Eu = np.unique(E)
        new = Eu[self._slot[Eu] < 0]
        if len(new):
            if self.max_held is not None and len(self.ids) + len(new) > self.max_held:
                self._keep(np.flatnonzero(np.isin(self.ids, Eu)))
            self._add(new)
        fresh = Eu[~self._current[Eu]]  # new or back again: their products with this request are (re)computed
        if len(fresh):
            self._fill(fresh, Eu)
        self._current[:] = False
        self._current[Eu] = True
        return submatrix(self._G, self._slot[E], 1.0, lower)

    def _keep(self, slots: np.ndarray) -> None:
        """Forget every held element but ``self.ids[slots]``."""
        segs = [np.arange(o, o + n) for o, n in zip(self._offsets[slots], self._lengths[slots], strict=True)]
        flat = np.concatenate(segs) if segs else np.zeros(0, dtype=np.int64)
        self._vals[: len(flat)] = self._vals[flat]  # compacted in place: the buffer keeps its capacity
        self._lengths = self._lengths[slots]
        self._offsets = np.zeros(len(slots), dtype=np.int64)
        np.cumsum(self._lengths[:-1], out=self._offsets[1:])
        m = len(slots)
        self._G[:m, :m] = self._G[np.ix_(slots, slots)]
        self._slot[self.ids] = -1
        self.ids = self.ids[slots]
        self._slot[self.ids] = np.arange(m)

    def _add(self, new: np.ndarray) -> None:
        new = new[np.argsort(self._post[self._pinv[new]])]  # batches of the path solve share their paths
        q = self._pinv[new]
        lengths = self._depth[q] + 1
        offsets = np.zeros(len(new), dtype=np.int64)
        np.cumsum(lengths[:-1], out=offsets[1:])
        used = int(self._offsets[-1] + self._lengths[-1]) if len(self._offsets) else 0
        total = int(lengths.sum())
        if used + total > len(self._vals):
            # with max_held, one allocation for max_held paths of the greatest depth (pages are committed as they
            # are written; growing by copies would fault every page in again); else geometric growth
            cap = 2 * len(self._vals) if self.max_held is None else self.max_held * (int(self._depth.max()) + 1)
            grown = _huge_empty((max(used + total, cap),))
            grown[:used] = self._vals[:used]
            self._vals = grown
        self.factor.paths(q, offsets, self._vals[used : used + total])  # written in place
        n_old = len(self.ids)
        self._offsets = np.concatenate([self._offsets, offsets + used])
        self._lengths = np.concatenate([self._lengths, lengths])
        self.ids = np.concatenate([self.ids, new])
        self._slot[new] = np.arange(n_old, len(self.ids))
        m = len(self.ids)
        if m > self._G.shape[0]:
            # with max_held, one allocation of that size (pages are committed as they are written); else
            # geometric growth
            cap = max(m, 2 * self._G.shape[0], 256) if self.max_held is None else max(m, self.max_held)
            G = _huge_empty((cap, cap))
            G[:n_old, :n_old] = self._G[:n_old, :n_old]
            self._G = G

    def _fill(self, fresh: np.ndarray, E: np.ndarray) -> None:
        """G[fresh, E] and G[E, fresh] (E sorted, fresh a subset): tree nodes grouped by the range of E they carry."""
        m = len(E)
        q = self._pinv[E]
        order = np.argsort(self._post[q])  # E by postorder: a subtree's elements are contiguous
        post_sorted = self._post[q][order]
        is_fresh = np.zeros(m, dtype=np.int64)
        is_fresh[np.searchsorted(E, fresh)] = 1
        is_new = is_fresh[order]
        rank = np.cumsum(is_new) - 1
        new_rank = np.where(is_new > 0, rank, -1)
        fresh_sorted = E[order][is_new > 0]  # the row order of `out`
        rows = np.flatnonzero(_on_paths(self._parent, self._pinv[fresh], self.n))  # the tree nodes on fresh paths
        lo = np.searchsorted(post_sorted, self._first[rows], side="left")
        hi = np.searchsorted(post_sorted, self._post[rows], side="right")
        key = lo * (m + 1) + hi
        o = np.argsort(key, kind="stable")
        rows, key, lo, hi = rows[o], key[o], lo[o], hi[o]
        starts = np.r_[np.flatnonzero(np.r_[True, key[1:] != key[:-1]]), len(rows)]
        ro, g_start, g_lo, g_hi = _merge_groups(self._parent, rows, starts, lo[starts[:-1]], hi[starts[:-1]], _MERGE)
        slots = self._slot[E[order]]
        out = np.zeros((len(fresh), m))
        _products(
            self._vals,
            self._offsets[slots],
            self._depth,
            rows[ro],
            lo[ro],
            hi[ro],
            g_start,
            g_lo,
            g_hi,
            is_new,
            new_rank,
            out,
        )
        _scatter_symmetric(self._G, self._slot[fresh_sorted], slots, out)
