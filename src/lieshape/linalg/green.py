"""Entries of ``K^-1`` between chosen elements (Green's functions) without a full solve per element.

``K = P^T L D L^T P`` (CHOLMOD's supernodal factor through cvxopt, AMD ordering, rescaled to unit L). With ``y_i =
D^-1/2 L^-1 P e_i`` every entry is a dot product, ``(K^-1)_ij = y_i . y_j``, and ``y_i`` is non-zero only on the
path from ``P(i)`` to the root of the elimination tree (the ancestors in ``L``'s column structure): ~1.5k of 85k
nodes for the BBW energy of the 86k-face armadillo, ~3.3k of 102k on the 102.5k-face bar. Two paths share exactly
the ancestors of the two elements' lowest common ancestor, so with each path stored from the root down (position t =
depth t) the dot product runs over the common part of the two paths: the held elements are sorted by postorder (a
subtree's elements are then contiguous), tree nodes carrying the same range of held elements are grouped, and each
group adds one dense product; chains whose range is at least 0.8 of the one above join its product (zero-padded), so
a few large products replace many thin ones. Solves run by supernode: CHOLMOD's relaxed supernodes (its padding
kept) give runs of columns sharing their rows below, stored as dense panels, so every column of a supernode meets
the same rows of x once and panels of >= 128 entries go to BLAS. Path solves go 16 at a time, over the union of
their paths (each supernode from the lowest column a path enters it at), and the factor's dense top block (trailing
columns full below the diagonal: a chain to the root, 585 nodes on the armadillo, 712 on the bar) by one BLAS
triangular solve per batch. Measured on one core, the 102.5k-face bar's BBW energy, 2.5k elements at once: 0.1-0.2
ms per element each for its path, its products and storing them (first-touch pages of the held Gram matrix); a
two-sided solve with 5 right-hand sides ~38 ms.

``GreenFunctions(K).rows(E)`` returns the dense ``(K^-1)_EE`` and keeps the paths of every element it has seen, so
a growing set costs only its new elements; ``solve(B)`` is the plain two-sided solve with the same factor.
"""

from __future__ import annotations

import mmap

import numba as nb
import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from ..errors import NumericalError
from .cholesky import cholmod_factor

__all__ = ["GreenFunctions", "lower_symmetric_product", "submatrix"]

_BATCH = 16  # path solves per sweep
_MIN_TOP = 64  # a dense top block at least this large goes to BLAS
_MERGE = 0.8  # a group of tree nodes joins the group above while its range is >= this fraction of that one's
_MIN_BLAS = 128  # a supernode's panel (rows below x columns used) at least this large goes to BLAS in the solves


def _ldl(K: sp.spmatrix, perm: np.ndarray | None = None):
    """(L, d, perm): ``K[perm][:, perm] = (I + S) diag(d) (I + S)^T`` with S the strictly lower part of L (CSC, rows
    sorted, d on its diagonal, first in each column); perm is AMD's unless given."""
    n = K.shape[0]
    # supernodal L L^T in the given order (2-4x faster to factor than simplicial at 85-100k), then unit-scaled
    F, perm, cvxopt = cholmod_factor(K, perm, postorder=False)
    Lc = cvxopt.cholmod.getfactor(F)
    colptr, rowind, values = (np.asarray(a).ravel() for a in Lc.CCS)
    L = sp.csc_matrix(
        (np.asarray(values, dtype=np.float64), np.asarray(rowind, dtype=np.int64), np.asarray(colptr, dtype=np.int64)),
        shape=(n, n),
    )
    # the supernodes' explicit zeros stay: the structure is CHOLMOD's relaxed supernodes (wide dense blocks)
    if not L.has_sorted_indices:
        L.sort_indices()
    root = L.data[L.indptr[:-1]]
    if not np.array_equal(L.indices[L.indptr[:-1]], np.arange(n)) or not np.all(root > 0):
        raise NumericalError("matrix is not positive definite")  # pragma: no cover - CHOLMOD would have said so
    _unit_scale(L.indptr, L.data)  # unit lower triangular, packed with d on the diagonal
    return L, L.data[L.indptr[:-1]].copy(), perm


def _huge_empty(shape) -> np.ndarray:
    """np.empty(shape) of float64 in anonymous memory advised to use transparent huge pages where the kernel has
    them. The held Gram and paths are written a row (48 KB apart) at a time: first touches through 4 KB pages cost
    0.41 s for a 3200 x 3200 corner of the 6000 x 6000 Gram, 0.04 s through huge pages (scatter into fresh rows
    49 -> 11 ms)."""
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
def _unit_scale(indptr, data):
    """Column j of a Cholesky factor divided by its diagonal r_j, which becomes d_j = r_j^2."""
    for j in range(indptr.shape[0] - 1):
        r = data[indptr[j]]
        inv = 1.0 / r
        for t in range(indptr[j] + 1, indptr[j + 1]):
            data[t] *= inv
        data[indptr[j]] = r * r


@nb.njit(cache=True)
def _etree(indptr, indices, n):
    """Parent, depth (root 0), postorder number and smallest postorder number in the subtree of every node."""
    parent = np.full(n, -1, np.int64)
    for j in range(n):
        if indptr[j + 1] > indptr[j] + 1:
            parent[j] = indices[indptr[j] + 1]  # smallest row below the diagonal (rows sorted, diagonal first)
    depth = np.zeros(n, np.int64)
    for j in range(n - 1, -1, -1):  # parents come after their children
        if parent[j] >= 0:
            depth[j] = depth[parent[j]] + 1
    head = np.full(n, -1, np.int64)
    nxt = np.full(n, -1, np.int64)
    for j in range(n - 1, -1, -1):
        if parent[j] >= 0:
            nxt[j] = head[parent[j]]
            head[parent[j]] = j
    post = np.empty(n, np.int64)
    stack = np.empty(n, np.int64)
    k = 0
    for root in range(n):
        if parent[root] != -1:
            continue
        top = 0
        stack[0] = root
        while top >= 0:
            j = stack[top]
            c = head[j]
            if c == -1:
                top -= 1
                post[j] = k
                k += 1
                if parent[j] >= 0:
                    head[parent[j]] = nxt[j]
            else:
                top += 1
                stack[top] = c
    first = post.copy()
    for j in range(n):  # children before parents in index order
        p = parent[j]
        if p >= 0 and first[j] < first[p]:
            first[p] = first[j]
    return parent, depth, post, first


@nb.njit(cache=True)
def _supernodes(indptr, indices, data, j0):
    """Supernodes of the columns below j0: runs of columns j, j+1, ... whose structures nest (column j = {j} +
    column j+1), cut at j0. Returns boundaries ``sn`` and, per supernode s (columns c0..c1-1, w = c1 - c0), its rows
    below the block ``R_idx[R_off[s]:R_off[s+1]]``, the dense block below as a row-major (|R|, w) panel
    ``P[P_off[s]:]`` and the unit lower diagonal block as a row-major (w, w) ``D[D_off[s]:]``."""
    cnt = indptr[1:] - indptr[:-1]
    sn = np.empty(j0 + 1, np.int64)
    ns = 0
    sn[0] = 0
    for j in range(1, j0):
        p = j - 1
        if not (cnt[p] >= 2 and indices[indptr[p] + 1] == j and cnt[p] == cnt[j] + 1):
            ns += 1
            sn[ns] = j
    if j0 > 0:
        ns += 1
        sn[ns] = j0
    sn = sn[: ns + 1].copy()
    R_off = np.zeros(ns + 1, np.int64)
    P_off = np.zeros(ns + 1, np.int64)
    D_off = np.zeros(ns + 1, np.int64)
    for s in range(ns):
        c0, c1 = sn[s], sn[s + 1]
        w = c1 - c0
        nr = cnt[c1 - 1] - 1
        R_off[s + 1] = R_off[s] + nr
        P_off[s + 1] = P_off[s] + nr * w
        D_off[s + 1] = D_off[s] + w * w
    R_idx = np.empty(R_off[ns], np.int64)
    P = np.empty(P_off[ns])
    D = np.zeros(D_off[ns])
    for s in range(ns):
        c0, c1 = sn[s], sn[s + 1]
        w = c1 - c0
        nr = R_off[s + 1] - R_off[s]
        last = c1 - 1
        for t in range(nr):
            R_idx[R_off[s] + t] = indices[indptr[last] + 1 + t]
        for c in range(c0, c1):
            b = indptr[c] + (c1 - c)  # first entry below the block in column c
            for t in range(nr):
                P[P_off[s] + t * w + (c - c0)] = data[b + t]
            for r in range(c + 1, c1):
                D[D_off[s] + (r - c0) * w + (c - c0)] = data[indptr[c] + (r - c)]
    return sn, R_off, R_idx, P_off, P, D_off, D


@nb.njit(cache=True)
def _sn_forward(sn, R_off, R_idx, P_off, P, D_off, D, x, todo, entry):
    """x <- (I + S)^-1 x on the supernodes ``todo`` (increasing), each from its column ``entry`` on (-1: its first
    column whose row of x is non-zero; skipped if none). Rows >= j0 only receive updates."""
    r = x.shape[1]
    acc = np.empty(r)
    for q in range(todo.shape[0]):
        s = todo[q]
        c0, c1 = sn[s], sn[s + 1]
        w = c1 - c0
        e = entry[q]
        if e < 0:
            e = c1
            for c in range(c0, c1):
                for k in range(r):
                    if x[c, k] != 0.0:
                        e = c
                        break
                if e < c1:
                    break
            if e == c1:
                continue
        Ds = D[D_off[s] :]
        for c in range(e, c1):
            xc = x[c]
            for rr in range(c + 1, c1):
                v = Ds[(rr - c0) * w + (c - c0)]
                xr = x[rr]
                for k in range(r):
                    xr[k] -= v * xc[k]
        nr = R_off[s + 1] - R_off[s]
        Ps = P[P_off[s] :]
        if nr * (c1 - e) >= _MIN_BLAS:  # x[R] -= panel[:, e:] x[e:c1] by BLAS
            Pe = Ps[: nr * w].reshape((nr, w))
            U = np.dot(Pe if e == c0 else np.ascontiguousarray(Pe[:, e - c0 :]), x[e:c1])
            for t in range(nr):
                xr = x[R_idx[R_off[s] + t]]
                for k in range(r):
                    xr[k] -= U[t, k]
            continue
        for t in range(nr):
            for k in range(r):
                acc[k] = 0.0
            base = t * w - c0
            for c in range(e, c1):
                v = Ps[base + c]
                xc = x[c]
                for k in range(r):
                    acc[k] += v * xc[k]
            xr = x[R_idx[R_off[s] + t]]
            for k in range(r):
                xr[k] -= acc[k]


@nb.njit(cache=True)
def _sn_backward(sn, R_off, R_idx, P_off, P, D_off, D, x):
    """x <- (I + S)^-T x on every supernode, top down (rows >= j0 must be final already)."""
    r = x.shape[1]
    for s in range(sn.shape[0] - 2, -1, -1):
        c0, c1 = sn[s], sn[s + 1]
        w = c1 - c0
        nr = R_off[s + 1] - R_off[s]
        Ps = P[P_off[s] :]
        if nr * w >= _MIN_BLAS:  # x[c0:c1] -= (x[R]^T panel)^T by BLAS
            xRT = np.empty((r, nr))
            for t in range(nr):
                for k in range(r):
                    xRT[k, t] = x[R_idx[R_off[s] + t], k]
            U = np.dot(xRT, Ps[: nr * w].reshape((nr, w)))
            for c in range(w):
                for k in range(r):
                    x[c0 + c, k] -= U[k, c]
        else:
            for t in range(nr):
                xr = x[R_idx[R_off[s] + t]]
                base = t * w - c0
                for c in range(c0, c1):
                    v = Ps[base + c]
                    xc = x[c]
                    for k in range(r):
                        xc[k] -= v * xr[k]
        Ds = D[D_off[s] :]
        for c in range(c1 - 1, c0 - 1, -1):
            xc = x[c]
            for rr in range(c + 1, c1):
                v = Ds[(rr - c0) * w + (c - c0)]
                xr = x[rr]
                for k in range(r):
                    xc[k] -= v * xr[k]


@nb.njit(cache=True)
def _path_solves(
    sn, R_off, R_idx, P_off, P, D_off, D, sn_of, parent, depth, sdiag, nodes, offsets, out_vals, XT, entry
):
    """y = D^-1/2 L^-1 e_q along q's path, written root first: out[offsets[s] + depth[j]] for each node j < j0.

    Columns go in batches of _BATCH (the caller sorts them by postorder, so a batch shares most of its path); each
    batch runs the supernodes on the union of its paths once, each from the lowest column at which a path enters it.
    The dense top block (nodes >= j0, a chain up to the root) is left to the caller: its right-hand sides go to
    ``XT[:, s]`` and the node at which column s enters it to ``entry[s]`` (-1: the path ends below it, in another
    tree)."""
    n = parent.shape[0]
    j0 = sn[sn.shape[0] - 1] if sn.shape[0] > 1 else 0
    ns = sn.shape[0] - 1
    nb_ = _BATCH
    x = np.zeros((n, nb_))
    low = np.full(ns, -1, np.int64)  # per supernode on the union: the lowest column entered
    union = np.empty(ns, np.int64)
    for s0 in range(0, nodes.shape[0], nb_):
        s1 = min(s0 + nb_, nodes.shape[0])
        nu = 0
        for s in range(s0, s1):
            j = nodes[s]
            x[j, s - s0] = 1.0
            while j != -1 and j < j0:
                t = sn_of[j]
                if low[t] == -1:
                    union[nu] = t
                    nu += 1
                    low[t] = j
                elif low[t] <= j:
                    break  # the rest of this path is on the union already, entered lower
                else:
                    low[t] = j
                j = R_idx[R_off[t]] if R_off[t + 1] > R_off[t] else -1
        u = np.sort(union[:nu])
        ent = np.empty(nu, np.int64)
        for q in range(nu):
            ent[q] = low[u[q]]
        _sn_forward(sn, R_off, R_idx, P_off, P, D_off, D, x, u, ent)
        for s in range(s0, s1):
            j = nodes[s]
            o = offsets[s]
            c = s - s0
            while j != -1 and j < j0:
                out_vals[o + depth[j]] = x[j, c] * sdiag[j]
                j = parent[j]
            entry[s] = j
            for r in range(j0, n):
                XT[r - j0, s] = x[r, c]
                x[r, c] = 0.0
        for q in range(nu):
            t = u[q]
            for j in range(ent[q], sn[t + 1]):
                x[j] = 0.0
            low[t] = -1


@nb.njit(cache=True)
def _write_top(YT, j0, depth, offsets, entry, out_vals):
    """The dense top block's part of each path (nodes entry[s] .. n-1, a chain), root first."""
    n = j0 + YT.shape[0]
    for s in range(entry.shape[0]):
        e = entry[s]
        if e < 0:
            continue
        o = offsets[s]
        for j in range(e, n):
            out_vals[o + depth[j]] = YT[j - j0, s]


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
def submatrix(G, q, scale=1.0, lower=False):
    """``scale * G[q][:, q]`` (repeats allowed); for symmetric G its transpose is the Fortran-ordered copy.

    ``lower``: only the lower triangle (b <= a) is formed, the rest is zero; it reads ``G[q[a], q[b]]`` for b <= a
    only, so from a G whose lower triangle alone is valid it needs q ascending."""
    m = q.shape[0]
    out = np.zeros((m, m)) if lower else np.empty((m, m))
    for a in range(m):
        ga = G[q[a]]
        oa = out[a]
        for b in range(a + 1 if lower else m):
            oa[b] = scale * ga[q[b]]
    return out


@nb.njit(cache=True, fastmath=True)
def lower_symmetric_product(G, VT, out):
    """``out[c] = G @ VT[c]`` for each row c of VT (k, m), G (m, m) symmetric of which only the lower triangle is
    read: half the memory traffic of a dense product, which is what it costs (4.0 vs 6.9 ms at m = 2400, k = 5)."""
    k, m = VT.shape
    out[:] = 0.0
    for i in range(m):
        gi = G[i]
        for c in range(k):
            v = VT[c]
            y = out[c]
            vi = v[i]
            acc = 0.0
            for j in range(i):
                g = gi[j]
                acc += g * v[j]
                y[j] += g * vi
            y[i] += acc + gi[i] * vi


@nb.njit(cache=True)
def _scatter_symmetric(G, rows, cols, block):
    """G[rows[a], cols[b]] = G[cols[b], rows[a]] = block[a, b] (numpy's transposed fancy write took 25 ms a call)."""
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
        L, self._d, self._perm = _ldl(K)
        self._pinv = np.empty(self.n, dtype=np.int64)
        self._pinv[self._perm] = np.arange(self.n)
        self._parent, self._depth, self._post, self._first = _etree(L.indptr, L.indices, self.n)
        self._sdiag = 1.0 / np.sqrt(self._d)
        counts = np.diff(L.indptr)  # the dense top block: trailing columns full below the diagonal (a chain)
        full = counts == self.n - np.arange(self.n)
        top = int(np.argmin(full[::-1])) if not full.all() else self.n
        self._j0 = self.n - top if top >= _MIN_TOP else self.n
        T = self.n - self._j0
        self._Ltop = np.zeros((T, T))
        for c, j in enumerate(range(self._j0, self.n)):  # unit lower triangular, column by column
            self._Ltop[c, c] = 1.0
            self._Ltop[c + 1 :, c] = L.data[L.indptr[j] + 1 : L.indptr[j + 1]]
        self._sn = _supernodes(L.indptr, L.indices, L.data, self._j0)  # the factor below j0, by supernode
        self._sn_of = np.repeat(np.arange(len(self._sn[0]) - 1), np.diff(self._sn[0]))
        self.ids = np.zeros(0, dtype=np.int64)  # elements held, in order of arrival
        self._slot = np.full(self.n, -1, dtype=np.int64)
        self._offsets = np.zeros(0, dtype=np.int64)
        self._lengths = np.zeros(0, dtype=np.int64)
        self._vals = np.zeros(0)  # the paths' values, root first (position t: the ancestor at depth t)
        self._G = np.zeros((0, 0))  # by slot; allocated at max_held when given, else grown geometrically
        self._current = np.zeros(self.n, dtype=bool)  # the elements of the last request

    def solve(self, B: np.ndarray) -> np.ndarray:
        """K^-1 B for B (n,) or (n, r)."""
        B = np.asarray(B, dtype=np.float64)
        X = self._solve_permuted(np.ascontiguousarray((B if B.ndim == 2 else B[:, None])[self._perm]))
        return X if B.ndim == 2 else X[:, 0]

    def solve_rows(self, rows: np.ndarray, B: np.ndarray) -> np.ndarray:
        """K^-1 B for the (n, r) B that is zero but on ``rows`` (distinct), where it is ``B`` (len(rows), r)."""
        B = np.asarray(B, dtype=np.float64)
        X = np.zeros((self.n, B.shape[1]))
        X[self._pinv[rows]] = B
        return self._solve_permuted(X)

    def _solve_permuted(self, X: np.ndarray) -> np.ndarray:
        """K^-1 B from X = B[perm] (C-contiguous (n, r), overwritten)."""
        j0, ns = self._j0, len(self._sn[0]) - 1
        _sn_forward(*self._sn, X, np.arange(ns), np.full(ns, -1))  # right-hand sides on a few rows skip most of it
        if j0 < self.n:
            X[j0:] = sla.solve_triangular(self._Ltop, X[j0:], lower=True, unit_diagonal=True, check_finite=False)
        X /= self._d[:, None]
        if j0 < self.n:
            X[j0:] = sla.solve_triangular(
                self._Ltop, X[j0:], lower=True, trans=1, unit_diagonal=True, check_finite=False
            )
        _sn_backward(*self._sn, X)
        return X[self._pinv]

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
            # are written: growing by copies cost 0.3 s of page faults on the 100k bar); else geometric growth
            cap = 2 * len(self._vals) if self.max_held is None else self.max_held * (int(self._depth.max()) + 1)
            grown = _huge_empty((max(used + total, cap),))
            grown[:used] = self._vals[:used]
            self._vals = grown
        vals = self._vals[used : used + total]  # the path solves write in place
        T = self.n - self._j0
        XT = np.zeros((T, len(new)))
        entry = np.empty(len(new), dtype=np.int64)
        _path_solves(*self._sn, self._sn_of, self._parent, self._depth, self._sdiag, q, offsets, vals, XT, entry)
        if T:  # the dense top block by one BLAS triangular solve for the whole batch
            YT = sla.solve_triangular(self._Ltop, XT, lower=True, unit_diagonal=True, check_finite=False)
            YT *= self._sdiag[self._j0 :, None]
            _write_top(YT, self._j0, self._depth, offsets, entry, vals)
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
