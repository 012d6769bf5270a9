"""Entries of ``K^-1`` between chosen elements (Green's functions) without a full solve per element.

``K = P^T L D L^T P`` (CHOLMOD's supernodal factor through cvxopt, AMD ordering, rescaled to unit L). With
``y_i = D^-1/2 L^-1 P e_i`` every entry is a dot product, ``(K^-1)_ij = y_i . y_j``, and ``y_i`` is non-zero only
on the path from ``P(i)`` to the root of the elimination tree (the ancestors in ``L``'s column structure): ~1.7k of
85k nodes for the BBW energy of the 86k-face armadillo. Two paths share exactly the ancestors of the two elements'
lowest common ancestor, so with each path stored from the root down (position t = depth t) the dot product runs
over the common part of the two paths: the held elements are sorted by postorder (a subtree's elements are then
contiguous), tree nodes carrying the same range of held elements are grouped, and each group adds one dense
product. Path solves go 16 at a time, over the union of their paths, in numba below the factor's dense top block
(trailing columns full below the diagonal: a chain to the root, 570 nodes on the armadillo, 2.6k on a 34k-tet
bunny), and by one BLAS triangular solve per batch inside it. Measured (one core, the 86k-face armadillo's
BBW energy, 1.8k elements arriving in 23 batches): 0.3 ms per element for the path solves and 0.3 ms for the
products, against 5.3 ms per full solve (cholespy) on the column-by-column route.

``GreenFunctions(K).rows(E)`` returns the dense ``(K^-1)_EE`` and keeps the paths of every element it has seen, so
a growing set costs only its new elements; ``solve(B)`` is the plain two-sided solve with the same factor.
"""

from __future__ import annotations

import numba as nb
import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from ..errors import LieshapeError

__all__ = ["GreenFunctions", "submatrix"]

_BATCH = 16  # path solves per sweep
_MIN_TOP = 64  # a dense top block at least this large goes to BLAS


def _ldl(K: sp.spmatrix):
    """(L, d, perm): ``K[perm][:, perm] = (I + S) diag(d) (I + S)^T`` with S the strictly lower part of L (CSC, rows
    sorted, d on its diagonal, first in each column)."""
    try:
        import cvxopt
        import cvxopt.amd
        import cvxopt.cholmod
    except ImportError:  # pragma: no cover - cvxopt is a dependency
        raise LieshapeError("the BBW solver needs cvxopt (pip install cvxopt)") from None
    K = sp.coo_matrix(K)
    n = K.shape[0]
    A = cvxopt.spmatrix(
        cvxopt.matrix(np.asarray(K.data, dtype=np.float64)),
        cvxopt.matrix(np.asarray(K.row, dtype=np.int64)),
        cvxopt.matrix(np.asarray(K.col, dtype=np.int64)),
        (n, n),
    )
    saved = dict(cvxopt.cholmod.options)
    # supernodal L L^T in the given order (2-4x faster to factor than simplicial at 85-100k), then unit-scaled
    cvxopt.cholmod.options.update({"supernodal": 2, "postorder": False})
    try:
        perm = np.asarray(cvxopt.amd.order(A), dtype=np.int64).ravel()
        F = cvxopt.cholmod.symbolic(A, p=cvxopt.matrix(perm))
        cvxopt.cholmod.numeric(A, F)
        Lc = cvxopt.cholmod.getfactor(F)
    except ArithmeticError:
        raise LieshapeError("matrix is not positive definite") from None
    finally:
        cvxopt.cholmod.options.clear()
        cvxopt.cholmod.options.update(saved)
    colptr, rowind, values = (np.asarray(a).ravel() for a in Lc.CCS)
    L = sp.csc_matrix(
        (np.asarray(values, dtype=np.float64), np.asarray(rowind, dtype=np.int64), np.asarray(colptr, dtype=np.int64)),
        shape=(n, n),
    )
    L.eliminate_zeros()  # the supernodes' padding
    if not L.has_sorted_indices:
        L.sort_indices()
    root = L.data[L.indptr[:-1]]
    if not np.array_equal(L.indices[L.indptr[:-1]], np.arange(n)) or not np.all(root > 0):
        raise LieshapeError("matrix is not positive definite")  # pragma: no cover - CHOLMOD would have said so
    L.data /= np.repeat(root, np.diff(L.indptr))  # unit lower triangular ...
    d = root**2
    L.data[L.indptr[:-1]] = d  # ... packed with d on the diagonal
    return L, d, perm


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
def _path_solves(indptr, indices, data, parent, depth, sdiag, nodes, offsets, out_vals, j0, XT, entry):
    """y = D^-1/2 L^-1 e_q along q's path, written root first: out[offsets[s] + depth[j]] for each node j < j0.

    Columns go in batches of _BATCH (the caller sorts them by postorder, so a batch shares most of its path); each
    batch walks the union of its paths once with a _BATCH-wide work row per node. The dense top block (nodes
    >= j0, a chain up to the root) is left to the caller: its right-hand sides go to ``XT[:, s]`` and the node at
    which column s enters it to ``entry[s]`` (-1: the path ends below it, in another tree)."""
    n = parent.shape[0]
    nb_ = _BATCH
    x = np.zeros((n, nb_))
    mark = np.zeros(n, np.bool_)
    union = np.empty(n, np.int64)
    for s0 in range(0, nodes.shape[0], nb_):
        s1 = min(s0 + nb_, nodes.shape[0])
        nu = 0
        for s in range(s0, s1):
            j = nodes[s]
            x[j, s - s0] = 1.0
            while j != -1 and j < j0 and not mark[j]:
                mark[j] = True
                union[nu] = j
                nu += 1
                j = parent[j]
        u = np.sort(union[:nu])
        for t in range(nu):
            j = u[t]
            mark[j] = False
            xj = x[j]
            for p in range(indptr[j] + 1, indptr[j + 1]):  # the diagonal (d) comes first in each column
                xr = x[indices[p]]
                v = data[p]
                for c in range(nb_):
                    xr[c] -= v * xj[c]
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
        for t in range(nu):
            x[u[t]] = 0.0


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
def _products(vals, col_off, depth, rows, g_start, g_lo, g_hi, is_new, new_rank, out):
    """out[new_rank[c], b] += sum_r y_c[r] y_b[r], for the request's elements c, b sorted by postorder, over groups
    of tree nodes ``rows[g_start[g]:g_start[g+1]]`` that lie on the paths of exactly the elements
    ``g_lo[g] .. g_hi[g]-1``; only the rows of the fresh elements (``is_new``) are formed."""
    for g in range(g_lo.shape[0]):
        r0, r1, lo, hi = g_start[g], g_start[g + 1], g_lo[g], g_hi[g]
        nn = 0
        for c in range(lo, hi):
            nn += is_new[c]
        if nn == 0:
            continue
        B = np.empty((r1 - r0, hi - lo))
        BN = np.empty((r1 - r0, nn))
        for t in range(r1 - r0):
            dr = depth[rows[r0 + t]]
            m = 0
            for c in range(lo, hi):
                v = vals[col_off[c] + dr]
                B[t, c - lo] = v
                if is_new[c]:
                    BN[t, m] = v
                    m += 1
        P = np.dot(BN.T, B)
        m = 0
        for c in range(lo, hi):
            if is_new[c]:
                a = new_rank[c]
                for b in range(hi - lo):
                    out[a, lo + b] += P[m, b]
                m += 1


@nb.njit(cache=True)
def submatrix(G, q, scale=1.0):
    """``scale * G[q][:, q]`` (repeats allowed); for symmetric G its transpose is the Fortran-ordered copy."""
    m = q.shape[0]
    out = np.empty((m, m))
    for a in range(m):
        ga = G[q[a]]
        oa = out[a]
        for b in range(m):
            oa[b] = scale * ga[q[b]]
    return out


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


@nb.njit(cache=True)
def _solve_inplace(indptr, indices, data, d, X):
    n, r = X.shape
    acc = np.empty(r)
    for j in range(n):  # forward: (I + S) y = b, column-oriented (the diagonal, first in each column, is d)
        nz = False
        for c in range(r):
            acc[c] = X[j, c]
            nz = nz or acc[c] != 0.0
        if not nz:  # right-hand sides supported on a few rows leave most of the forward pass at zero
            continue
        for t in range(indptr[j] + 1, indptr[j + 1]):
            i = indices[t]
            v = data[t]
            for c in range(r):
                X[i, c] -= v * acc[c]
    for j in range(n):
        inv = 1.0 / d[j]
        for c in range(r):
            X[j, c] *= inv
    for j in range(n - 1, -1, -1):  # backward: (I + S)^T x = y
        for c in range(r):
            acc[c] = 0.0
        for t in range(indptr[j] + 1, indptr[j + 1]):
            i = indices[t]
            v = data[t]
            for c in range(r):
                acc[c] += v * X[i, c]
        for c in range(r):
            X[j, c] -= acc[c]


class GreenFunctions:
    """Factor K (n x n, symmetric positive definite) once; ``rows(E)`` -> dense ``(K^-1)_EE``; ``solve(B)``.

    ``max_held``: when more elements than this would be held, those not in the current request are forgotten
    (their paths and Gram entries; memory is ~8 (max_held^2 + max_held * path length) bytes).
    """

    def __init__(self, K: sp.spmatrix, *, max_held: int | None = None):
        self.n = K.shape[0]
        self.max_held = max_held
        self._L, self._d, self._perm = _ldl(K)
        self._pinv = np.empty(self.n, dtype=np.int64)
        self._pinv[self._perm] = np.arange(self.n)
        L = self._L
        self._parent, self._depth, self._post, self._first = _etree(L.indptr, L.indices, self.n)
        self._sdiag = 1.0 / np.sqrt(self._d)
        self._indices32 = L.indices.astype(np.int32)  # less memory traffic in the solves
        counts = np.diff(L.indptr)  # the dense top block: trailing columns full below the diagonal (a chain)
        full = counts == self.n - np.arange(self.n)
        top = int(np.argmin(full[::-1])) if not full.all() else self.n
        self._j0 = self.n - top if top >= _MIN_TOP else self.n
        T = self.n - self._j0
        self._Ltop = np.zeros((T, T))
        for c, j in enumerate(range(self._j0, self.n)):  # unit lower triangular, column by column
            self._Ltop[c, c] = 1.0
            self._Ltop[c + 1 :, c] = L.data[L.indptr[j] + 1 : L.indptr[j + 1]]
        self.ids = np.zeros(0, dtype=np.int64)  # elements held, in order of arrival
        self._slot = np.full(self.n, -1, dtype=np.int64)
        self._offsets = np.zeros(0, dtype=np.int64)
        self._lengths = np.zeros(0, dtype=np.int64)
        self._vals = np.zeros(0)  # the paths' values, root first (position t: the ancestor at depth t)
        self._G = np.zeros((0, 0))  # by slot; capacity grows geometrically
        self._current = np.zeros(self.n, dtype=bool)  # the elements of the last request

    def solve(self, B: np.ndarray) -> np.ndarray:
        """K^-1 B for B (n,) or (n, r)."""
        B = np.asarray(B, dtype=np.float64)
        X = np.ascontiguousarray((B if B.ndim == 2 else B[:, None])[self._perm])
        L = self._L
        _solve_inplace(L.indptr, self._indices32, L.data, self._d, X)
        X = X[self._pinv]
        return X if B.ndim == 2 else X[:, 0]

    def rows(self, E: np.ndarray) -> np.ndarray:
        """Dense ``(K^-1)[E][:, E]`` for element indices E (repeats allowed).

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
        return submatrix(self._G, self._slot[E])

    def _keep(self, slots: np.ndarray) -> None:
        """Forget every held element but ``self.ids[slots]``."""
        segs = [np.arange(o, o + n) for o, n in zip(self._offsets[slots], self._lengths[slots], strict=True)]
        flat = np.concatenate(segs) if segs else np.zeros(0, dtype=np.int64)
        self._vals = self._vals[flat]
        self._lengths = self._lengths[slots]
        self._offsets = np.zeros(len(slots), dtype=np.int64)
        np.cumsum(self._lengths[:-1], out=self._offsets[1:])
        m = len(slots)
        self._G[:m, :m] = self._G[np.ix_(slots, slots)]
        self._slot[self.ids] = -1
        self.ids = self.ids[slots]
        self._slot[self.ids] = np.arange(m)

    def _add(self, new: np.ndarray) -> None:
        L = self._L
        new = new[np.argsort(self._post[self._pinv[new]])]  # batches of the path solve share their paths
        q = self._pinv[new]
        lengths = self._depth[q] + 1
        offsets = np.zeros(len(new), dtype=np.int64)
        np.cumsum(lengths[:-1], out=offsets[1:])
        vals = np.empty(int(lengths.sum()))
        T = self.n - self._j0
        XT = np.zeros((T, len(new)))
        entry = np.empty(len(new), dtype=np.int64)
        _path_solves(
            L.indptr,
            L.indices,
            L.data,
            self._parent,
            self._depth,
            self._sdiag,
            q,
            offsets,
            vals,
            self._j0,
            XT,
            entry,
        )
        if T:  # the dense top block by one BLAS triangular solve for the whole batch
            YT = sla.solve_triangular(self._Ltop, XT, lower=True, unit_diagonal=True, check_finite=False)
            YT *= self._sdiag[self._j0 :, None]
            _write_top(YT, self._j0, self._depth, offsets, entry, vals)
        n_old = len(self.ids)
        used = int(self._offsets[-1] + self._lengths[-1]) if len(self._offsets) else 0
        if used + len(vals) > len(self._vals):  # geometric growth: appending stays linear overall
            cap = max(used + len(vals), 2 * len(self._vals))
            self._vals = np.concatenate([self._vals[:used], np.empty(cap - used)])
        self._vals[used : used + len(vals)] = vals
        self._offsets = np.concatenate([self._offsets, offsets + used])
        self._lengths = np.concatenate([self._lengths, lengths])
        self.ids = np.concatenate([self.ids, new])
        self._slot[new] = np.arange(n_old, len(self.ids))
        m = len(self.ids)
        if m > self._G.shape[0]:
            cap = max(m, 2 * self._G.shape[0], 256)
            if self.max_held is not None:
                cap = max(m, min(cap, self.max_held))
            G = np.empty((cap, cap))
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
        starts = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
        slots = self._slot[E[order]]
        out = np.zeros((len(fresh), m))
        _products(
            self._vals,
            self._offsets[slots],
            self._depth,
            rows,
            np.r_[starts, len(rows)],
            lo[starts],
            hi[starts],
            is_new,
            new_rank,
            out,
        )
        _scatter_symmetric(self._G, self._slot[fresh_sorted], slots, out)
