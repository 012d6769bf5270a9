"""Compiled kernels for ``Deformer.update``: the blend, exp and Poisson right-hand side fused, then the solve.

The reference update (``Deformer.update_reference``) forms D = W d (m x dim), decodes every element's corners
from exp_base(D) (``meshes.fast_frames.corners_at``) and reconstructs with the handle vertices as hard
constraints: rhs = R_free @ P - K_fp @ x_pinned, x_free = K_ff^-1 rhs. What makes most of that unnecessary:

- R applies each element's block Q_i = w_i B_i^T B_i to its corners, and Q_i 1 = 0 (the gradient annihilates
  translations), so only the element's edges p_j - p_0 enter. Those depend on the linear part of E_i exp(D_i)
  alone: never on the SE(3) translation part of D_i, the base element's translation or the corner u0.
- An element whose vertices are all pinned (every handle element) adds nothing to the free rows: only elements
  with a free vertex are visited, and the handle elements' own tangents are never needed.
- Rigid handle motions (fixed, axis and angle, translation) have zero shear and scale parts, so their exp is 1
  for every blended element and the decoded edges are the rest edges rotated: element i adds N_ia R_exp(w_i) to
  the rhs row of its corner a, with N_ia = Q_i[a, 1:] Vm_i^T R_E,i (its rest contribution, precomputed) and
  w_i = sum_h W_ih d_h[:3].

``rigid`` kernel (d without shear or scale parts): per chunk of ``_CHUNK`` elements in a padded
structure-of-arrays layout, the blend, the SO(3) exp coefficients and the contributions run as vectorised
loops, then a scalar scatter into the free rows. Its coefficients are ``groups.kernels.so3_coefficients_polynomial``
(branch-free sines, within 3e-16 of libm, so the loop vectorises); angles past its range (never in practice) take
libm's ``so3_coefficients``. ``general`` kernel (any d): per element, the scalar exp and decode of
``groups.kernels`` (the helpers ``fast_frames`` uses), then Q_i[:, 1:] @ edges. Both equal the reference to
rounding: the edges are formed directly rather than as differences of absolute corners (which is, if anything,
more accurate), the blend and the products are summed in another order than BLAS and scipy's CSR product.

Both cores: the active elements are grouped by colour (``meshes.coloring``: no two elements of a colour share a
free vertex), the colours run one after another and the chunks (elements) of a colour in parallel (``prange``), so
no two threads add into one row and every row's sum is formed in colour order: 1 and n threads give the same bits.
The solve stays cholespy's (one thread: it holds the GIL, so the x / y / z columns cannot be split over threads).
"""

from __future__ import annotations

import math
import threading

import numba
import numpy as np
from numba import get_thread_id, njit, prange

from ..elements.canonical import default_canonical
from ..groups.kernel_cache import guard
from ..groups.kernels import (
    POLYNOMIAL_MAX_HALF_ANGLE,
    edges_tet,
    edges_tri,
    rigid_compose,
    so3_coefficients,
    so3_coefficients_polynomial,
    so3_exp,
    so3_matrix,
)
from ..groups.parallel import LAUNCH
from ..groups.shear_kernels import shear_compose_tet, shear_compose_tri, shear_exp, shear_tri_exp
from ..meshes.coloring import color_elements
from ..meshes.fast_frames import csr_rows
from ..meshes.reconstruct import _gradient_blocks

_CHUNK = 512


def _columns(kv: int) -> tuple[int, int, int, int, int]:
    """First columns of the general kernel's table rows for kv-vertex elements: the base rotation's first kv - 1
    rows (3 (kv - 1)), A ((kv - 1)^2), s (1), Q[:, 1:] (kv (kv - 1)), then W (one per handle)."""
    p = kv - 1
    shear = 3 * p
    scale = shear + p * p
    q = scale + 1
    return 0, shear, scale, q, q + kv * p


_TRI_ROT, _TRI_SHEAR, _TRI_SCALE, _TRI_Q, _TRI_W = _columns(3)
_TET_ROT, _TET_SHEAR, _TET_SCALE, _TET_Q, _TET_W = _columns(4)


class FastUpdate:
    """Handle tangents d (k, dim) and constrained positions -> vertices (n, 3), for one ``Deformer``'s setup.

    ``base`` the encoded rest mesh, ``V``/``F`` the rest mesh, ``reconstructor`` the ``PoissonReconstructor`` with
    the handle vertices constrained and no free component, ``W`` the (m, k) weights. Only the rotation, shear and
    scale parts of d are read. Scratch is allocated once; each call returns a new (n, 3) array. The general
    kernel's tables are built on its first use.
    """

    def __init__(self, base, V, F, reconstructor, W):
        rec = reconstructor
        E, A, s = base
        kv = F.shape[1]
        n = rec.n
        self.tet = kv == 4
        fmap = np.full(n, -1, dtype=np.int64)
        fmap[rec.free] = np.arange(len(rec.free))
        fi = fmap[F]
        act = np.flatnonzero((fi >= 0).any(axis=1))  # elements with a free vertex
        # grouped by colour (``meshes.coloring``): the elements of a colour scatter into distinct rows, in parallel
        order, bounds = color_elements(fi[act], len(rec.free))
        act = act[order]
        self._act, self._fi, self._bounds = act, np.ascontiguousarray(fi[act]), bounds
        self._base, self._V, self._F, self._W = base, V, F, W
        self._C = np.ascontiguousarray(default_canonical(kv).C, dtype=float)
        Q = self._blocks()
        # rigid tables: Vm = upper_inverse(A s) @ C as decode forms it with unit shear and scale exponentials
        As = A[act] * s[act, None, None]
        M = Q[:, :, 1:] @ np.swapaxes(np.linalg.inv(np.triu(As)) @ self._C, 1, 2)  # (na, kv, kv - 1)
        N = M @ E[act, : kv - 1, :3]  # (na, kv, 3): the rest contribution of each corner
        na, k = len(act), W.shape[1]
        # each colour padded to whole chunks (padded elements: N = 0, W = 0, no free corner)
        counts = np.diff(bounds)
        self._chunks = np.r_[0, np.cumsum(-(-counts // _CHUNK))].astype(np.int64)  # first chunk of each colour
        nch = int(self._chunks[-1])
        slot = np.repeat(self._chunks[:-1] * _CHUNK - bounds[:-1], counts) + np.arange(na)

        def chunked(X):  # (na, r) -> flat [chunk][r][_CHUNK]
            Xp = np.zeros((nch * _CHUNK, X.shape[1]))
            Xp[slot] = X
            return np.ascontiguousarray(Xp.reshape(nch, _CHUNK, X.shape[1]).transpose(0, 2, 1)).ravel()

        self._Nc = chunked(N.reshape(na, 3 * kv))
        self._Wc = chunked(W[act])
        self._fc = np.full((nch * _CHUNK, kv), -1, dtype=np.int32)
        self._fc[slot] = self._fi
        self._wmax = np.abs(W[act]).max(axis=0) if na else np.zeros(k)
        self._geo = None
        # constrained columns of K_fp in constrained order: rhs -= K_fc @ values (unreferenced pinned vertices are 0)
        pos = np.searchsorted(rec.pinned, rec.constrained)
        Kc = rec.coupling[:, pos].tocsr()
        Kc.sort_indices()
        self._Kc = (Kc.indptr.astype(np.int64), Kc.indices.astype(np.int64), Kc.data.astype(float))
        cmap = np.full(n, -1, dtype=np.int64)
        cmap[rec.constrained] = np.arange(len(rec.constrained))
        self._fmap, self._cmap = fmap, cmap
        self._rec = rec
        self.n = n
        # scratch, reused by every call (under the lock: one update at a time per deformer)
        self._lock = threading.Lock()
        threads = numba.config.NUMBA_NUM_THREADS  # per thread (``numba.get_thread_id``), per chunk:
        self._buf = np.empty((threads, 6 * _CHUNK))  # w, then the rotation coefficients
        self._out = np.empty((threads, 3 * kv * _CHUNK))  # the corners' contributions
        self._b = np.empty((len(rec.free), 3))
        self._xf = np.empty((len(rec.free), 3))

    def __getstate__(self) -> dict:  # picklable: the lock is per process, made afresh on the other side
        state = self.__dict__.copy()
        del state["_lock"]
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._lock = threading.Lock()

    def _blocks(self) -> np.ndarray:
        """Q_i = w_i B_i^T B_i (na, kv, kv) of the active elements: the blocks of ``PoissonReconstructor.R``."""
        B, w = _gradient_blocks(self._V[self._F[self._act]])
        return w[:, None, None] * (np.swapaxes(B, 1, 2) @ B)

    def _general_tables(self) -> np.ndarray:
        """Per active element one row (``_columns``): base rotation rows the edges need, A, s, Q[:, 1:], W (built
        on first use)."""
        if self._geo is None:
            E, A, s = self._base
            act, (na, kv) = self._act, self._fi.shape
            parts = [E[act, : kv - 1, :3].reshape(na, -1), A[act].reshape(na, -1), s[act, None]]
            parts += [self._blocks()[:, :, 1:].reshape(na, -1), self._W[act]]
            starts = np.cumsum([0] + [x.shape[1] for x in parts[:-1]])
            assert tuple(starts) == _columns(kv)
            self._geo = np.ascontiguousarray(np.concatenate(parts, axis=1))
        return self._geo

    def rhs(self, dk: np.ndarray, values: np.ndarray, kernel: str | None = None) -> np.ndarray:
        """The free rows R_free @ P - K_fp @ x_pinned of the reference, a new (n_free, 3) array. ``kernel``:
        "rigid", "general" or None (rigid when d has no shear or scale parts)."""
        with self._lock:
            return self._rhs(dk, np.ascontiguousarray(values, dtype=float), kernel).copy()

    def _rhs(self, dk, values, kernel) -> np.ndarray:
        dk = np.ascontiguousarray(dk, dtype=float)
        shear = bool(np.any(dk[:, 6:] != 0.0))
        if kernel is None:
            kernel = "general" if shear else "rigid"
        if kernel == "rigid":
            if shear:
                raise ValueError("the rigid kernel reads no shear or scale parts")
            libm = (
                float(self._wmax @ np.linalg.norm(dk[:, :3], axis=1)) > 2 * POLYNOMIAL_MAX_HALF_ANGLE
            )  # bounds every |w_i|
            with LAUNCH:
                _rigid_rhs(self._Nc, self._Wc, dk, self._fc, self._chunks, libm, self._b, self._buf, self._out)
        elif kernel == "general":
            kern, tables = (_tet_rhs if self.tet else _tri_rhs), self._general_tables()
            with LAUNCH:
                kern(tables, self._fi, dk, shear, self._C, self._bounds, self._b)
        else:
            raise ValueError(f"unknown kernel {kernel!r}")
        with LAUNCH:
            csr_rows(*self._Kc, values, self._b, True)
        return self._b

    def __call__(self, dk: np.ndarray, values: np.ndarray, kernel: str | None = None) -> np.ndarray:
        """Vertices (n, 3): the solve of the free rows, the constrained vertices exactly at ``values``."""
        values = np.ascontiguousarray(values, dtype=float)
        with self._lock:
            b = self._rhs(dk, values, kernel)
            xf = self._rec.solve_free(b, self._xf)
            x = np.empty((self.n, 3))
            _assemble(self._fmap, self._cmap, xf, values, x)
        return x


@njit(cache=True)
def _assemble(fmap, cmap, xf, values, x):
    for v in range(x.shape[0]):
        f = fmap[v]
        if f >= 0:
            x[v, 0], x[v, 1], x[v, 2] = xf[f, 0], xf[f, 1], xf[f, 2]
        else:
            c = cmap[v]
            if c >= 0:
                x[v, 0], x[v, 1], x[v, 2] = values[c, 0], values[c, 1], values[c, 2]
            else:
                x[v, 0], x[v, 1], x[v, 2] = 0.0, 0.0, 0.0


@njit(cache=True, error_model="numpy")
def _rot_coeffs(buf):
    """buf[0:3 CH] (w per element of the chunk) -> buf[3 CH:6 CH]: a, b and 1 - b theta^2 of SO(3) exp by
    ``so3_coefficients_polynomial`` (no branch and no libm call, so the loop vectorises)."""
    CH = _CHUNK
    for j in range(CH):
        w0, w1, w2 = buf[j], buf[CH + j], buf[2 * CH + j]
        theta = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
        a, b = so3_coefficients_polynomial(theta)
        buf[3 * CH + j] = a
        buf[4 * CH + j] = b
        buf[5 * CH + j] = 1.0 - b * theta * theta


@njit(cache=True)
def _rot_coeffs_libm(buf):
    """``_rot_coeffs`` by ``so3_coefficients`` (libm's sines), for angles beyond the polynomial's range."""
    CH = _CHUNK
    for j in range(CH):
        w0, w1, w2 = buf[j], buf[CH + j], buf[2 * CH + j]
        theta = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
        a, b, _ = so3_coefficients(theta)
        buf[3 * CH + j] = a
        buf[4 * CH + j] = b
        buf[5 * CH + j] = 1.0 - b * theta * theta


@njit(cache=True, parallel=True, error_model="numpy")
def _rigid_rhs(Nc, Wc, dk, fc, chunks, libm, b, bufs, outs):
    """b = sum over the active elements i and their free corners a of N_ia R_exp(w_i), w_i = sum_h W_ih d_h[:3].

    Chunked layout (``_CHUNK`` elements, padded): Nc[(c * 3 kv + 3 a + x) CH + j] = N_ia[x] and
    Wc[(c k + h) CH + j] = W_ih for element i = c CH + j; fc (elements, kv) the free index of each corner or -1.
    Colour by colour (chunks[q]:chunks[q + 1], ``meshes.coloring``), its chunks in parallel, each with its
    thread's scratch rows of ``bufs`` and ``outs`` (``_rigid_chunk``)."""
    for r in range(b.shape[0]):  # serial loops: a parallel region costs a fork and a join
        b[r, 0], b[r, 1], b[r, 2] = 0.0, 0.0, 0.0
    for q in range(chunks.shape[0] - 1):
        if chunks[q + 1] - chunks[q] == 1:  # a colour of one chunk runs on this thread
            _rigid_chunk(Nc, Wc, dk, fc, chunks[q], libm, b, bufs[0], outs[0])
            continue
        for c in prange(chunks[q], chunks[q + 1]):
            t = get_thread_id()
            _rigid_chunk(Nc, Wc, dk, fc, c, libm, b, bufs[t], outs[t])


@njit(cache=True, error_model="numpy")
def _rigid_chunk(Nc, Wc, dk, fc, c, libm, b, buf, out):
    """Chunk c of ``_rigid_rhs``: blend, rotation coefficients and contributions in vectorised loops (constant row
    offsets in 1-D buffers, so the vectoriser needs no runtime alias checks among them), then the scatter."""
    CH = _CHUNK
    kv = fc.shape[1]
    k = dk.shape[0]
    R = 3 * kv
    for j in range(CH):
        buf[j] = 0.0
        buf[CH + j] = 0.0
        buf[2 * CH + j] = 0.0
    for h in range(k):
        d0, d1, d2 = dk[h, 0], dk[h, 1], dk[h, 2]
        o = (c * k + h) * CH
        for j in range(CH):
            wt = Wc[o + j]
            buf[j] += wt * d0
            buf[CH + j] += wt * d1
            buf[2 * CH + j] += wt * d2
    if libm:
        _rot_coeffs_libm(buf)
    else:
        _rot_coeffs(buf)
    o = c * R * CH
    for j in range(CH):
        w0, w1, w2 = buf[j], buf[CH + j], buf[2 * CH + j]
        e00, e01, e02, e10, e11, e12, e20, e21, e22 = so3_matrix(
            w0, w1, w2, buf[3 * CH + j], buf[4 * CH + j], buf[5 * CH + j]
        )
        for a in range(3):  # corner a: N_a @ R_exp
            n0, n1, n2 = Nc[o + 3 * a * CH + j], Nc[o + (3 * a + 1) * CH + j], Nc[o + (3 * a + 2) * CH + j]
            out[3 * a * CH + j] = n0 * e00 + n1 * e10 + n2 * e20
            out[(3 * a + 1) * CH + j] = n0 * e01 + n1 * e11 + n2 * e21
            out[(3 * a + 2) * CH + j] = n0 * e02 + n1 * e12 + n2 * e22
        if kv == 4:  # loop-invariant: unswitched
            n0, n1, n2 = Nc[o + 9 * CH + j], Nc[o + 10 * CH + j], Nc[o + 11 * CH + j]
            out[9 * CH + j] = n0 * e00 + n1 * e10 + n2 * e20
            out[10 * CH + j] = n0 * e01 + n1 * e11 + n2 * e21
            out[11 * CH + j] = n0 * e02 + n1 * e12 + n2 * e22
    for j in range(CH):
        for a in range(kv):
            r = fc[c * CH + j, a]
            if r >= 0:
                b[r, 0] += out[3 * a * CH + j]
                b[r, 1] += out[(3 * a + 1) * CH + j]
                b[r, 2] += out[(3 * a + 2) * CH + j]


@njit(cache=True, inline="always")
def _blend(geo, i, col, dk, shear, parts):
    """Element i's blended tangent sum_h W_ih d_h, W_i from column ``col`` of its table row: the rotation part,
    then the first ``parts`` (3 or 6) shear and scale parts when ``shear`` (else 0)."""
    w0 = 0.0
    w1 = 0.0
    w2 = 0.0
    x1 = 0.0
    x2 = 0.0
    x3 = 0.0
    x4 = 0.0
    x5 = 0.0
    x6 = 0.0
    for h in range(dk.shape[0]):
        c = geo[i, col + h]
        w0 += c * dk[h, 0]
        w1 += c * dk[h, 1]
        w2 += c * dk[h, 2]
        if shear:
            x1 += c * dk[h, 6]
            x2 += c * dk[h, 7]
            x3 += c * dk[h, 8]
            if parts == 6:
                x4 += c * dk[h, 9]
                x5 += c * dk[h, 10]
                x6 += c * dk[h, 11]
    return w0, w1, w2, x1, x2, x3, x4, x5, x6


@njit(cache=True, inline="always")
def _rotation_rows(geo, i, w0, w1, w2, rows):
    """The first ``rows`` rows of R_E,i R_exp(w) (row-major 3 x 3, the others 0): the table row starts with the
    base rotation's first ``rows`` rows (``_columns``)."""
    e00, e01, e02, e10, e11, e12, e20, e21, e22 = so3_exp(w0, w1, w2)
    a20, a21, a22 = (geo[i, 6], geo[i, 7], geo[i, 8]) if rows == 3 else (0.0, 0.0, 0.0)
    r00, r01, r02, r10, r11, r12, r20, r21, r22, _, _, _ = rigid_compose(
        geo[i, 0], geo[i, 1], geo[i, 2], geo[i, 3], geo[i, 4], geo[i, 5], a20, a21, a22, 0.0, 0.0, 0.0,
        e00, e01, e02, e10, e11, e12, e20, e21, e22, 0.0, 0.0, 0.0,
    )  # fmt: skip
    return r00, r01, r02, r10, r11, r12, r20, r21, r22


@njit(cache=True, parallel=True)
def _tri_rhs(geo, fi, dk, shear, C, bounds, b):
    """The general kernel for triangles: b[free corner] += Q_i[a, 1:] @ edges_i (table rows: ``_columns(3)``),
    colour by colour (``bounds``), the elements of a colour in parallel."""
    for r in range(b.shape[0]):
        b[r, 0], b[r, 1], b[r, 2] = 0.0, 0.0, 0.0
    for q in range(bounds.shape[0] - 1):
        if bounds[q + 1] - bounds[q] <= _CHUNK:  # a small colour runs on this thread
            for i in range(bounds[q], bounds[q + 1]):
                _tri_element(geo, fi, dk, shear, C, i, b)
            continue
        for i in prange(bounds[q], bounds[q + 1]):
            _tri_element(geo, fi, dk, shear, C, i, b)


@njit(cache=True)
def _tri_element(geo, fi, dk, shear, C, i, b):
    """Element i of ``_tri_rhs``."""
    c00, c01, c10, c11 = C[0, 0], C[0, 1], C[1, 0], C[1, 1]
    w0, w1, w2, x1, x2, x3, _, _, _ = _blend(geo, i, _TRI_W, dk, shear, 3)
    r00, r01, r02, r10, r11, r12, _, _, _ = _rotation_rows(geo, i, w0, w1, w2, 2)
    if shear:
        y01, y11 = shear_tri_exp(x1, x2)
        sc = geo[i, _TRI_SCALE] * math.exp(x3)
    else:  # exp(0) = 1 exactly: the same numbers as the branch above with zero tangents
        y01, y11 = 0.0, 1.0
        sc = geo[i, _TRI_SCALE]
    A = _TRI_SHEAR
    k00, k01, k11 = shear_compose_tri(geo[i, A], geo[i, A + 1], geo[i, A + 2], geo[i, A + 3], y01, y11)
    f0, f1, f2, g0, g1, g2 = edges_tri(k00, k01, k11, sc, c00, c01, c10, c11, r00, r01, r02, r10, r11, r12)
    for a in range(3):
        r = fi[i, a]
        if r >= 0:
            q1, q2 = geo[i, _TRI_Q + 2 * a], geo[i, _TRI_Q + 2 * a + 1]
            b[r, 0] += q1 * f0 + q2 * g0
            b[r, 1] += q1 * f1 + q2 * g1
            b[r, 2] += q1 * f2 + q2 * g2


@njit(cache=True, parallel=True)
def _tet_rhs(geo, fi, dk, shear, C, bounds, b):
    """The general kernel for tets: b[free corner] += Q_i[a, 1:] @ edges_i (table rows: ``_columns(4)``), colour
    by colour (``bounds``), the elements of a colour in parallel."""
    for r in range(b.shape[0]):
        b[r, 0], b[r, 1], b[r, 2] = 0.0, 0.0, 0.0
    for q in range(bounds.shape[0] - 1):
        if bounds[q + 1] - bounds[q] <= _CHUNK:  # a small colour runs on this thread
            for i in range(bounds[q], bounds[q + 1]):
                _tet_element(geo, fi, dk, shear, C, i, b)
            continue
        for i in prange(bounds[q], bounds[q + 1]):
            _tet_element(geo, fi, dk, shear, C, i, b)


@njit(cache=True)
def _tet_element(geo, fi, dk, shear, C, i, b):
    """Element i of ``_tet_rhs``."""
    c00, c01, c02 = C[0, 0], C[0, 1], C[0, 2]
    c10, c11, c12 = C[1, 0], C[1, 1], C[1, 2]
    c20, c21, c22 = C[2, 0], C[2, 1], C[2, 2]
    w0, w1, w2, x1, x2, x3, x4, x5, x6 = _blend(geo, i, _TET_W, dk, shear, 6)
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = _rotation_rows(geo, i, w0, w1, w2, 3)
    if shear:
        y01, y11, y02, y12, y22 = shear_exp(x1, x2, x3, x4, x5)
        sc = geo[i, _TET_SCALE] * math.exp(x6)
    else:  # exp(0) = 1 exactly: the same numbers as the branch above with zero tangents
        y01, y11, y02, y12, y22 = 0.0, 1.0, 0.0, 0.0, 1.0
        sc = geo[i, _TET_SCALE]
    A = _TET_SHEAR
    k00, k01, k02, k11, k12, k22 = shear_compose_tet(
        geo[i, A], geo[i, A + 1], geo[i, A + 2], geo[i, A + 3], geo[i, A + 4], geo[i, A + 5],
        geo[i, A + 6], geo[i, A + 7], geo[i, A + 8], y01, y11, y02, y12, y22,
    )  # fmt: skip
    f0, f1, f2, g0, g1, g2, h0, h1, h2 = edges_tet(
        k00, k01, k02, k11, k12, k22, sc, c00, c01, c02, c10, c11, c12, c20, c21, c22,
        r00, r01, r02, r10, r11, r12, r20, r21, r22,
    )  # fmt: skip
    for a in range(4):
        r = fi[i, a]
        if r >= 0:
            q1, q2, q3 = geo[i, _TET_Q + 3 * a], geo[i, _TET_Q + 3 * a + 1], geo[i, _TET_Q + 3 * a + 2]
            b[r, 0] += q1 * f0 + q2 * g0 + q3 * h0
            b[r, 1] += q1 * f1 + q2 * g1 + q3 * h1
            b[r, 2] += q1 * f2 + q2 * g2 + q3 * h2


guard(__name__)
