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
loops, then a scalar scatter into the free rows. Its sine and cosine are a branch-free polynomial
(musl's kernels after a Cody-Waite reduction) instead of libm, within 3e-16 of it; angles past ``_MAX_HALF_ANGLE``
(never in practice) take libm. ``general`` kernel (any d): per element, ``fast_frames``' scalar exp and decode
(the same helpers and branches), then Q_i[:, 1:] @ edges. Both equal the reference to rounding: the edges are
formed directly rather than as differences of absolute corners (which is, if anything, more accurate), the
blend and the products are summed in another order than BLAS and scipy's CSR product.
"""

from __future__ import annotations

import threading

import numpy as np

from ..elements.canonical import default_canonical
from ..meshes.reconstruct import _gradient_blocks

try:
    from numba import njit

    _HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised only without numba
    _HAVE_NUMBA = False

# numba's on-disk cache (cache=True) is keyed on this file alone, not on the njit helpers it calls from
# ``affine.fast``. This literal fingerprints their source (and affine.fast's own constants fingerprint);
# tests/test_deform.py recomputes it, so a change there fails the test until the literal is updated here, which
# also invalidates this file's cache.
HELPERS_FINGERPRINT = "6803c8708d3a"
_HELPERS = ("_horner", "_se3_exp", "_sinhc", "_exp_dd1", "_sort3", "_taylor", "_series_dd2", "_exp_dd2")
_HELPERS += ("_shear_exp", "_decode_tri", "_decode_tet")


def helpers_fingerprint() -> str:
    """Short hash of the source of every ``affine.fast`` helper the kernels call (compare ``HELPERS_FINGERPRINT``)."""
    from ..affine import fast

    return fast.helpers_fingerprint(_HELPERS)


def available() -> bool:
    """True when numba is installed and the compiled kernels are used."""
    return _HAVE_NUMBA


# the rigid kernel's sine and cosine (musl's __sin / __cos on [-pi/4, pi/4], Cody-Waite reduction by pi/2):
# branch-free, so the loop vectorises; within 3e-16 of libm while |angle| / 2 < _MAX_HALF_ANGLE (n * _PIO2_1 is exact
# for quadrants n < 2^20).
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11
_INVPIO2, _PIO2_1, _PIO2_1T = 6.36619772367581382433e-01, 1.57079632673412561417e00, 6.07710050650619224932e-11
_MAX_HALF_ANGLE = 1e5
_CHUNK = 512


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
        self._act, self._fi = act, np.ascontiguousarray(fi[act])
        self._base, self._V, self._F, self._W = base, V, F, W
        self._C = np.ascontiguousarray(default_canonical(kv).C, dtype=float)
        Q = self._blocks()
        # rigid tables: Vm = upper_inverse(A s) @ C as decode forms it with unit shear and scale exponentials
        As = A[act] * s[act, None, None]
        M = Q[:, :, 1:] @ np.swapaxes(np.linalg.inv(np.triu(As)) @ self._C, 1, 2)  # (na, kv, kv - 1)
        N = M @ E[act, : kv - 1, :3]  # (na, kv, 3): the rest contribution of each corner
        na, k = len(act), W.shape[1]
        nch = -(-na // _CHUNK)
        pad = nch * _CHUNK - na  # padded elements: N = 0, W = 0, no free corner

        def chunked(X):  # (na, r) -> flat [chunk][r][_CHUNK]
            Xp = np.concatenate([X, np.zeros((pad, X.shape[1]))])
            return np.ascontiguousarray(Xp.reshape(nch, _CHUNK, X.shape[1]).transpose(0, 2, 1)).ravel()

        self._Nc = chunked(N.reshape(na, 3 * kv))
        self._Wc = chunked(W[act])
        self._fc = np.ascontiguousarray(np.concatenate([self._fi, np.full((pad, kv), -1)]), dtype=np.int32)
        self._wmax = np.abs(W[act]).max(axis=0) if na else np.zeros(k)
        self._geo = None
        # constrained columns of K_fp in constrained order: rhs -= K_fc @ values (unreferenced pinned vertices are 0)
        pos = np.searchsorted(rec.pinned, rec.constrained)
        Kc = rec._K_fp[:, pos].tocsr()
        Kc.sort_indices()
        self._Kc = (Kc.indptr.astype(np.int64), Kc.indices.astype(np.int64), Kc.data.astype(float))
        cmap = np.full(n, -1, dtype=np.int64)
        cmap[rec.constrained] = np.arange(len(rec.constrained))
        self._fmap, self._cmap = fmap, cmap
        self._solver = rec._solver
        self.n = n
        # scratch, reused by every call (under the lock: one update at a time per deformer)
        self._lock = threading.Lock()
        self._buf = np.empty(6 * _CHUNK)  # w, then the rotation coefficients, per chunk
        self._out = np.empty(3 * kv * _CHUNK)  # the corners' contributions, per chunk
        self._b = np.empty((len(rec.free), 3))
        self._xf = np.empty((len(rec.free), 3))

    def _blocks(self) -> np.ndarray:
        """Q_i = w_i B_i^T B_i (na, kv, kv) of the active elements: the blocks of ``PoissonReconstructor.R``."""
        B, w = _gradient_blocks(self._V[self._F[self._act]])
        return w[:, None, None] * (np.swapaxes(B, 1, 2) @ B)

    def _general_tables(self) -> np.ndarray:
        """Per active element: base rotation rows the edges need, A, s, Q[:, 1:], W (built on first use)."""
        if self._geo is None:
            E, A, s = self._base
            act, (na, kv) = self._act, self._fi.shape
            parts = [E[act, : kv - 1, :3].reshape(na, -1), A[act].reshape(na, -1), s[act, None]]
            parts += [self._blocks()[:, :, 1:].reshape(na, -1), self._W[act]]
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
            libm = float(self._wmax @ np.linalg.norm(dk[:, :3], axis=1)) > 2 * _MAX_HALF_ANGLE  # bounds every |w_i|
            _rigid_rhs(self._Nc, self._Wc, dk, self._fc, libm, self._b, self._buf, self._out)
        elif kernel == "general":
            (_tet_rhs if self.tet else _tri_rhs)(self._general_tables(), self._fi, dk, shear, self._C, self._b)
        else:
            raise ValueError(f"unknown kernel {kernel!r}")
        _sub_csr(*self._Kc, values, self._b)
        return self._b

    def __call__(self, dk: np.ndarray, values: np.ndarray, kernel: str | None = None) -> np.ndarray:
        """Vertices (n, 3): the solve of the free rows, the constrained vertices exactly at ``values``."""
        values = np.ascontiguousarray(values, dtype=float)
        with self._lock:
            b = self._rhs(dk, values, kernel)
            if self._solver.backend == "cholespy":
                self._solver._chol.solve(b, self._xf)
                xf = self._xf
            else:  # pragma: no cover - SuperLU fallback
                xf = self._solver.solve(b)
            x = np.empty((self.n, 3))
            _assemble(self._fmap, self._cmap, xf, values, x)
        return x


if _HAVE_NUMBA:
    import math

    from ..affine.fast import _SA, _SB, _decode_tet, _decode_tri, _exp_dd1, _horner, _se3_exp, _shear_exp

    @njit(cache=True)
    def _sub_csr(indptr, indices, data, values, b):
        """b -= K @ values for a CSR K (rows of b), each row's sum formed first as scipy does."""
        for r in range(b.shape[0]):
            s0 = 0.0
            s1 = 0.0
            s2 = 0.0
            for j in range(indptr[r], indptr[r + 1]):
                c = indices[j]
                v = data[j]
                s0 += v * values[c, 0]
                s1 += v * values[c, 1]
                s2 += v * values[c, 2]
            b[r, 0] -= s0
            b[r, 1] -= s1
            b[r, 2] -= s2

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
        """buf[0:3 CH] (w per element of the chunk) -> buf[3 CH:6 CH]: a, b and 1 - b theta^2 of SO(3) exp
        (``affine.fast._se3_exp``'s rotation: the Horner series below theta = 1, else sin(theta) / theta and
        2 sin^2(theta / 2) / theta^2, with sin(theta) = 2 sin(theta / 2) cos(theta / 2)). Both branches are
        evaluated and selected: no branch and no call, so the loop vectorises."""
        CH = _CHUNK
        for j in range(CH):
            w0, w1, w2 = buf[j], buf[CH + j], buf[2 * CH + j]
            theta = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
            t2 = theta * theta
            ha = 0.0  # affine.fast._horner, unrolled (constant trip count)
            for c in range(len(_SA) - 1, -1, -1):
                ha = ha * t2 + _SA[c]
            hb = 0.0
            for c in range(len(_SB) - 1, -1, -1):
                hb = hb * t2 + _SB[c]
            x = 0.5 * theta
            n = math.floor(x * _INVPIO2 + 0.5)
            r = (x - n * _PIO2_1) - n * _PIO2_1T
            z = r * r
            sr = r + z * r * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
            hz = 0.5 * z
            v = 1.0 - hz
            cr = v + (((1.0 - v) - hz) + z * (z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))))
            q = n - 4.0 * math.floor(0.25 * n)  # the quadrant as a float: an integer here stops the vectoriser
            sh = sr if q == 0.0 else (cr if q == 1.0 else (-sr if q == 2.0 else -cr))
            ch = cr if q == 0.0 else (-sr if q == 1.0 else (-cr if q == 2.0 else sr))
            sa = 2.0 * sh * ch / theta
            sb = 2.0 * (sh * sh) / (theta * theta)
            a = ha if theta < 1.0 else sa
            b = hb if theta < 1.0 else sb
            buf[3 * CH + j] = a
            buf[4 * CH + j] = b
            buf[5 * CH + j] = 1.0 - b * theta * theta

    @njit(cache=True)
    def _rot_coeffs_libm(buf):
        """``_rot_coeffs`` with libm's sines, for angles beyond the reduction's range."""
        CH = _CHUNK
        for j in range(CH):
            w0, w1, w2 = buf[j], buf[CH + j], buf[2 * CH + j]
            theta = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
            t2 = theta * theta
            if theta < 1.0:
                a = _horner(t2, _SA)
                b = _horner(t2, _SB)
            else:
                sh = math.sin(0.5 * theta)
                a = math.sin(theta) / theta
                b = 2.0 * (sh * sh) / (theta * theta)
            buf[3 * CH + j] = a
            buf[4 * CH + j] = b
            buf[5 * CH + j] = 1.0 - b * theta * theta

    @njit(cache=True, error_model="numpy")
    def _rigid_rhs(Nc, Wc, dk, fc, libm, b, buf, out):
        """b = sum over the active elements i and their free corners a of N_ia R_exp(w_i), w_i = sum_h W_ih d_h[:3].

        Chunked layout (``_CHUNK`` elements, padded): Nc[(c * 3 kv + 3 a + x) CH + j] = N_ia[x] and
        Wc[(c k + h) CH + j] = W_ih for element i = c CH + j; fc (elements, kv) the free index of each corner or -1.
        Per chunk: blend, rotation coefficients and contributions in vectorised loops (constant row offsets in 1-D
        buffers, so the vectoriser needs no runtime alias checks among them), then the scatter."""
        CH = _CHUNK
        kv = fc.shape[1]
        k = dk.shape[0]
        R = 3 * kv
        b[:] = 0.0
        for c in range(fc.shape[0] // CH):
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
                sa, sb, diag = buf[3 * CH + j], buf[4 * CH + j], buf[5 * CH + j]
                # R_exp = b w w^T + a [w]x + diag I, as affine.fast._se3_exp writes it
                e00 = sb * (w0 * w0) + diag
                e01 = sb * (w0 * w1) + sa * -w2
                e02 = sb * (w0 * w2) + sa * w1
                e10 = sb * (w1 * w0) + sa * w2
                e11 = sb * (w1 * w1) + diag
                e12 = sb * (w1 * w2) + sa * -w0
                e20 = sb * (w2 * w0) + sa * -w1
                e21 = sb * (w2 * w1) + sa * w0
                e22 = sb * (w2 * w2) + diag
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

    @njit(cache=True)
    def _tri_rhs(geo, fi, dk, shear, C, b):
        # geo row: R_E rows 0-1 (6), A (4), s, Q[:, 1:] (3 x 2), W (k)
        c00, c01, c10, c11 = C[0, 0], C[0, 1], C[1, 0], C[1, 1]
        b[:] = 0.0
        k = dk.shape[0]
        for i in range(geo.shape[0]):
            w0 = 0.0
            w1 = 0.0
            w2 = 0.0
            x1 = 0.0
            x2 = 0.0
            x3 = 0.0
            for h in range(k):
                c = geo[i, 17 + h]
                w0 += c * dk[h, 0]
                w1 += c * dk[h, 1]
                w2 += c * dk[h, 2]
                if shear:
                    x1 += c * dk[h, 6]
                    x2 += c * dk[h, 7]
                    x3 += c * dk[h, 8]
            e00, e01, e02, e10, e11, e12, e20, e21, e22, _, _, _ = _se3_exp(w0, w1, w2, 0.0, 0.0, 0.0)
            a00, a01, a02, a10, a11, a12 = geo[i, 0], geo[i, 1], geo[i, 2], geo[i, 3], geo[i, 4], geo[i, 5]
            r00 = a00 * e00 + a01 * e10 + a02 * e20
            r01 = a00 * e01 + a01 * e11 + a02 * e21
            r02 = a00 * e02 + a01 * e12 + a02 * e22
            r10 = a10 * e00 + a11 * e10 + a12 * e20
            r11 = a10 * e01 + a11 * e11 + a12 * e21
            r12 = a10 * e02 + a11 * e12 + a12 * e22
            if shear:
                y01 = x1 * _exp_dd1(0.0, x2)
                y11 = math.exp(x2)
                sc = geo[i, 10] * math.exp(x3)
            else:  # exp(0) = 1 exactly: the same numbers as the branch above with zero tangents
                y01 = 0.0
                y11 = 1.0
                sc = geo[i, 10]
            k00 = geo[i, 6]
            k01 = geo[i, 6] * y01 + geo[i, 7] * y11
            k11 = geo[i, 8] * y01 + geo[i, 9] * y11
            # decode: Vm = upper_inverse(A s) @ C; edge c = R^T[:, :2] Vm[:, c] (fast_frames._tri_kernel)
            v00, v01, v10, v11 = _decode_tri(k00, k01, k11, sc, c00, c01, c10, c11)
            f0 = r00 * v00 + r10 * v10
            f1 = r01 * v00 + r11 * v10
            f2 = r02 * v00 + r12 * v10
            g0 = r00 * v01 + r10 * v11
            g1 = r01 * v01 + r11 * v11
            g2 = r02 * v01 + r12 * v11
            for a in range(3):
                r = fi[i, a]
                if r >= 0:
                    q1, q2 = geo[i, 11 + 2 * a], geo[i, 12 + 2 * a]
                    b[r, 0] += q1 * f0 + q2 * g0
                    b[r, 1] += q1 * f1 + q2 * g1
                    b[r, 2] += q1 * f2 + q2 * g2

    @njit(cache=True)
    def _tet_rhs(geo, fi, dk, shear, C, b):
        # geo row: R_E (9), A (9), s, Q[:, 1:] (4 x 3), W (k)
        c00, c01, c02 = C[0, 0], C[0, 1], C[0, 2]
        c10, c11, c12 = C[1, 0], C[1, 1], C[1, 2]
        c20, c21, c22 = C[2, 0], C[2, 1], C[2, 2]
        b[:] = 0.0
        k = dk.shape[0]
        for i in range(geo.shape[0]):
            w0 = 0.0
            w1 = 0.0
            w2 = 0.0
            x1 = 0.0
            x2 = 0.0
            x3 = 0.0
            x4 = 0.0
            x5 = 0.0
            x6 = 0.0
            for h in range(k):
                c = geo[i, 31 + h]
                w0 += c * dk[h, 0]
                w1 += c * dk[h, 1]
                w2 += c * dk[h, 2]
                if shear:
                    x1 += c * dk[h, 6]
                    x2 += c * dk[h, 7]
                    x3 += c * dk[h, 8]
                    x4 += c * dk[h, 9]
                    x5 += c * dk[h, 10]
                    x6 += c * dk[h, 11]
            e00, e01, e02, e10, e11, e12, e20, e21, e22, _, _, _ = _se3_exp(w0, w1, w2, 0.0, 0.0, 0.0)
            a00, a01, a02 = geo[i, 0], geo[i, 1], geo[i, 2]
            a10, a11, a12 = geo[i, 3], geo[i, 4], geo[i, 5]
            a20, a21, a22 = geo[i, 6], geo[i, 7], geo[i, 8]
            r00 = a00 * e00 + a01 * e10 + a02 * e20
            r01 = a00 * e01 + a01 * e11 + a02 * e21
            r02 = a00 * e02 + a01 * e12 + a02 * e22
            r10 = a10 * e00 + a11 * e10 + a12 * e20
            r11 = a10 * e01 + a11 * e11 + a12 * e21
            r12 = a10 * e02 + a11 * e12 + a12 * e22
            r20 = a20 * e00 + a21 * e10 + a22 * e20
            r21 = a20 * e01 + a21 * e11 + a22 * e21
            r22 = a20 * e02 + a21 * e12 + a22 * e22
            if shear:
                y01, y11, y02, y12, y22 = _shear_exp(x1, x2, x3, x4, x5)
                sc = geo[i, 18] * math.exp(x6)
            else:  # exp(0) = 1 exactly: the same numbers as the branch above with zero tangents
                y01, y11, y02, y12, y22 = 0.0, 1.0, 0.0, 0.0, 1.0
                sc = geo[i, 18]
            A00, A01, A02 = geo[i, 9], geo[i, 10], geo[i, 11]
            A10, A11, A12 = geo[i, 12], geo[i, 13], geo[i, 14]
            A20, A21, A22 = geo[i, 15], geo[i, 16], geo[i, 17]
            k00 = A00
            k01 = A00 * y01 + A01 * y11
            k02 = A00 * y02 + A01 * y12 + A02 * y22
            k11 = A10 * y01 + A11 * y11
            k12 = A10 * y02 + A11 * y12 + A12 * y22
            k22 = A20 * y02 + A21 * y12 + A22 * y22
            # decode: Vm = upper_inverse(A s) @ C; edge c = R^T Vm[:, c] (fast_frames._tet_kernel)
            v00, v01, v02, v10, v11, v12, v20, v21, v22 = _decode_tet(
                k00, k01, k02, k11, k12, k22, sc, c00, c01, c02, c10, c11, c12, c20, c21, c22
            )
            f0 = r00 * v00 + r10 * v10 + r20 * v20
            f1 = r01 * v00 + r11 * v10 + r21 * v20
            f2 = r02 * v00 + r12 * v10 + r22 * v20
            g0 = r00 * v01 + r10 * v11 + r20 * v21
            g1 = r01 * v01 + r11 * v11 + r21 * v21
            g2 = r02 * v01 + r12 * v11 + r22 * v21
            h0 = r00 * v02 + r10 * v12 + r20 * v22
            h1 = r01 * v02 + r11 * v12 + r21 * v22
            h2 = r02 * v02 + r12 * v12 + r22 * v22
            for a in range(4):
                r = fi[i, a]
                if r >= 0:
                    q1, q2, q3 = geo[i, 19 + 3 * a], geo[i, 20 + 3 * a], geo[i, 21 + 3 * a]
                    b[r, 0] += q1 * f0 + q2 * g0 + q3 * h0
                    b[r, 1] += q1 * f1 + q2 * g1 + q3 * h1
                    b[r, 2] += q1 * f2 + q2 * g2 + q3 * h2
