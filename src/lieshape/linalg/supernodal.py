"""The supernodal LDL^T factor of a sparse SPD matrix, its two-sided solves and its path solves.

``K = P^T L D L^T P``: CHOLMOD's supernodal Cholesky (through cvxopt, AMD order, :func:`cholmod_factor`), rescaled
to a unit lower triangular ``L`` with ``D`` on its diagonal. ``L``'s column structure gives the elimination tree
(the parent of column j is its first row below the diagonal); CHOLMOD's relaxed supernodes, its explicit zeros
kept, are runs of columns whose structures nest, stored as dense panels (the rows below the run x its columns) and
a dense unit lower diagonal block, so every column of a supernode meets the same rows of x once and large panels go
to BLAS. The trailing columns that are full below the diagonal (a chain up to the root) form a dense top block,
solved by one BLAS triangular solve.

Two kinds of solve use the factor:

* :meth:`SupernodalLDL.solve` / :meth:`~SupernodalLDL.solve_rows`: the plain two-sided solve ``K^-1 B``;
* :meth:`SupernodalLDL.paths`: ``y_q = D^-1/2 L^-1 e_q`` for chosen columns q. ``y_q`` is non-zero only on the
  path from q to the root of the elimination tree, so it is stored along that path, root first (position t: the
  ancestor at depth t). The paths are what :class:`lieshape.linalg.green.GreenFunctions` takes dot products of.
  They run ``_BATCH`` at a time over the union of their paths (the caller sorts them by postorder, so a batch
  shares most of its path), each supernode from the lowest column at which a path enters it.
"""

from __future__ import annotations

import numba as nb
import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from ..errors import NumericalError
from .cholesky import cholmod_factor

__all__ = ["SupernodalLDL"]

_BATCH = 16  # path solves per sweep: enough columns to share a sweep over their common paths, few enough to fit
_MIN_TOP = 64  # a dense top block at least this large goes to BLAS (below it the loops over supernodes are cheaper)
_MIN_BLAS = 128  # a supernode's panel (rows below x columns used) at least this large goes to BLAS in the solves


def _ldl(K: sp.spmatrix, perm: np.ndarray | None = None):
    """(L, d, perm): ``K[perm][:, perm] = (I + S) diag(d) (I + S)^T`` with S the strictly lower part of L (CSC, rows
    sorted, d on its diagonal, first in each column); perm is AMD's unless given."""
    n = K.shape[0]
    # supernodal L L^T in the given order (its supernodes are the dense panels of the solves), then unit-scaled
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


class SupernodalLDL:
    """Factor K (n x n, symmetric positive definite) once: ``solve(B)``, ``solve_rows(rows, B)`` and ``paths``.

    Attributes used by the path consumers: ``perm`` / ``pinv`` (the factor's order and its inverse), the elimination
    tree's ``parent``, ``depth`` (root 0), ``post`` (postorder number) and ``first`` (smallest postorder number in
    each subtree), all indexed by the factor's columns.
    """

    def __init__(self, K: sp.spmatrix):
        self.n = K.shape[0]
        L, self.d, self.perm = _ldl(K)
        self.pinv = np.empty(self.n, dtype=np.int64)
        self.pinv[self.perm] = np.arange(self.n)
        self.parent, self.depth, self.post, self.first = _etree(L.indptr, L.indices, self.n)
        self.sdiag = 1.0 / np.sqrt(self.d)
        counts = np.diff(L.indptr)  # the dense top block: trailing columns full below the diagonal (a chain)
        full = counts == self.n - np.arange(self.n)
        top = int(np.argmin(full[::-1])) if not full.all() else self.n
        self.j0 = self.n - top if top >= _MIN_TOP else self.n
        T = self.n - self.j0
        self.Ltop = np.zeros((T, T))
        for c, j in enumerate(range(self.j0, self.n)):  # unit lower triangular, column by column
            self.Ltop[c, c] = 1.0
            self.Ltop[c + 1 :, c] = L.data[L.indptr[j] + 1 : L.indptr[j + 1]]
        self.sn = _supernodes(L.indptr, L.indices, L.data, self.j0)  # the factor below j0, by supernode
        self.sn_of = np.repeat(np.arange(len(self.sn[0]) - 1), np.diff(self.sn[0]))

    def solve(self, B: np.ndarray) -> np.ndarray:
        """K^-1 B for B (n,) or (n, r)."""
        B = np.asarray(B, dtype=np.float64)
        X = self._solve_permuted(np.ascontiguousarray((B if B.ndim == 2 else B[:, None])[self.perm]))
        return X if B.ndim == 2 else X[:, 0]

    def solve_rows(self, rows: np.ndarray, B: np.ndarray) -> np.ndarray:
        """K^-1 B for the (n, r) B that is zero but on ``rows`` (distinct), where it is ``B`` (len(rows), r)."""
        B = np.asarray(B, dtype=np.float64)
        X = np.zeros((self.n, B.shape[1]))
        X[self.pinv[rows]] = B
        return self._solve_permuted(X)

    def _solve_permuted(self, X: np.ndarray) -> np.ndarray:
        """K^-1 B from X = B[perm] (C-contiguous (n, r), overwritten)."""
        j0, ns = self.j0, len(self.sn[0]) - 1
        _sn_forward(*self.sn, X, np.arange(ns), np.full(ns, -1))  # right-hand sides on a few rows skip most of it
        if j0 < self.n:
            X[j0:] = sla.solve_triangular(self.Ltop, X[j0:], lower=True, unit_diagonal=True, check_finite=False)
        X /= self.d[:, None]
        if j0 < self.n:
            X[j0:] = sla.solve_triangular(
                self.Ltop, X[j0:], lower=True, trans=1, unit_diagonal=True, check_finite=False
            )
        _sn_backward(*self.sn, X)
        return X[self.pinv]

    def paths(self, q: np.ndarray, offsets: np.ndarray, out_vals: np.ndarray) -> None:
        """``y = D^-1/2 L^-1 e_q`` for each factor column in ``q`` (best sorted by postorder), written along its path
        root first: ``out_vals[offsets[s] + depth[j]]`` for every node j on the path of ``q[s]``."""
        T = self.n - self.j0
        XT = np.zeros((T, len(q)))
        entry = np.empty(len(q), dtype=np.int64)
        _path_solves(*self.sn, self.sn_of, self.parent, self.depth, self.sdiag, q, offsets, out_vals, XT, entry)
        if T:  # the dense top block by one BLAS triangular solve for the whole batch
            YT = sla.solve_triangular(self.Ltop, XT, lower=True, unit_diagonal=True, check_finite=False)
            YT *= self.sdiag[self.j0 :, None]
            _write_top(YT, self.j0, self.depth, offsets, entry, out_vals)
