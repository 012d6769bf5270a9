"""Fused numba kernel for one frame of a mesh path: the corner positions of every element of exp_base(t D).

``corners_at(base, D, t, canonical)`` equals ``decode(MeshTangent(group, base, D).at(t), canonical)``
(``meshes.encoding`` / ``elements.encode.decode``) for triangle and tetrahedral meshes, in one loop over the
elements with every intermediate a scalar: scale D_i by t, exp per factor (SE(3), the 2x2 or 3x3 shear, the scale),
compose with the base element, invert the upper-triangular A S, multiply by the canonical edge matrix C and place
the corners with the rigid part. No per-element arrays; the only allocation is the (m, k, 3) output.

The group algebra is ``groups.kernels``' (SE(3) and shear exponentials, rigid and shear composition, decode into
edges and corners): the same Taylor series, thresholds and branches as the numpy reference, operation by
operation (``ProductGroup.compose``, ``upper_inverse``, ``decode``); the only deviations are rounding-level (libm
vs numpy transcendentals, BLAS vs scalar summation order). ``tests/meshes/test_fast_frames.py`` holds the two together:
agreement to 1e-12 of the mesh size.

``FastFrames`` is the whole per-frame pipeline of ``MeshInterpolation`` with Poisson reconstruction (corners,
R @ P, the factored solve, the placement of free components), with the placement's corner selections and weights
precomputed once instead of per frame (``PoissonReconstructor.__call__`` finds them with ``np.isin`` and
boolean gathers over all corners every frame); its output equals ``MeshInterpolation(...)(t)`` to rounding.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ..elements.canonical import Canonical, default_canonical
from ..errors import LieshapeError
from ..groups import Element
from ..groups.kernel_cache import guard
from ..groups.kernels import (
    decode_tet,
    decode_tri,
    first_corner,
    rigid_compose,
    rotate_edges_tet,
    rotate_edges_tri,
    se3_exp,
    upper_times_tet,
    upper_times_tri,
)
from ..groups.parallel import LAUNCH
from ..groups.shear_kernels import scaled_shear_exp_tet, scaled_shear_exp_tri
from .base import check_time, finite_result, reconstruct_at
from .encoding import MeshTangent
from .reconstruct import PoissonReconstructor

__all__ = ["FastFrames", "FastPoisson", "corners_at", "tangent_corners"]


def _canonical_C(canonical, k: int) -> np.ndarray:
    """Canonical element, its C matrix, or None (the default) -> C as a contiguous float array."""
    if canonical is None:
        canonical = default_canonical(k)
    C = canonical.C if isinstance(canonical, Canonical) else canonical
    C = np.ascontiguousarray(C, dtype=float)
    if C.shape != (k - 1, k - 1):
        raise LieshapeError(f"canonical edge matrix must be {k - 1}x{k - 1} for {k}-vertex elements, got {C.shape}")
    return C


def corners_at(base: Element, D: np.ndarray, t: float, canonical_C=None, out: np.ndarray | None = None) -> np.ndarray:
    """Corner positions (m, k, 3) of exp_base(t D): ``decode(MeshTangent(group, base, D).at(t), canonical)``.

    ``base`` is an Element with E (m, 4, 4), A (m, 2, 2) for triangles or (m, 3, 3) for tets, s (m,); ``D`` the
    tangent (m, 9) or (m, 12); ``canonical_C`` a Canonical, its edge matrix C, or None for the default. ``out``
    (m, k, 3), C-contiguous float64, is filled and returned when given. t NaN or infinite: NonFiniteError; corners
    that overflow float64 (the exact ones do: the scaled shear is one exponential): UnrepresentableError.
    """
    E, A, s = base
    p = A.shape[-1]
    if p not in (2, 3):
        raise LieshapeError(f"shear blocks must be 2x2 (triangles) or 3x3 (tets), got {A.shape}")
    k = p + 1
    C = _canonical_C(canonical_C, k)
    dim = 9 if k == 3 else 12
    D = np.asarray(D, dtype=float)
    m = len(s)
    if D.shape != (m, dim):
        raise LieshapeError(f"tangent must have shape ({m}, {dim}), got {D.shape}")
    if out is not None and (out.shape != (m, k, 3) or out.dtype != np.float64 or not out.flags.c_contiguous):
        raise LieshapeError(f"out must be a C-contiguous float64 array of shape ({m}, {k}, 3)")
    E = np.ascontiguousarray(E, dtype=float)
    A = np.ascontiguousarray(A, dtype=float)
    s = np.ascontiguousarray(s, dtype=float)
    D = np.ascontiguousarray(D)
    if out is None:
        out = np.empty((m, k, 3))
    t = check_time(t)
    with LAUNCH:
        (_tri_kernel if k == 3 else _tet_kernel)(E, A, s, D, t, C, out)
    return finite_result(out, t, "element corners", "a smaller |t| or tangent")


def tangent_corners(tangent: MeshTangent, t: float, canonical=None) -> np.ndarray:
    """``tangent.corners(t, canonical)``, fused."""
    return corners_at(tangent.base, tangent.D, t, canonical)


class FastFrames:
    """Vertices at t along a mesh path with Poisson reconstruction: ``interpolate.reconstruct_at``, fast.

    Built from a tangent, a ``PoissonReconstructor`` on the same elements, the canonical element and the placement
    weights (``FastFrames.of(MeshInterpolation(...))`` takes them from an interpolation). Per frame: the fused
    corners, ``R @ P``, the factored solve, and the placement of each free component by precomputed corner and
    vertex weights (the same weighted mean of corner minus vertex as ``PoissonReconstructor.__call__``).
    Reconstructors with constrained vertices, or not Poisson, go through the reference ``reconstruct_at``.
    """

    def __init__(self, tangent: MeshTangent, reconstructor, canonical=None, weights=None):
        self.tangent = tangent
        self.reconstructor = reconstructor
        self.canonical = canonical
        self.weights = weights
        base = tangent.base
        self._base = Element(*(np.ascontiguousarray(a, dtype=float) for a in base))
        self._D = np.ascontiguousarray(tangent.D, dtype=float)
        self.fast = isinstance(reconstructor, PoissonReconstructor) and not reconstructor.constrained.size
        if not self.fast:
            return
        F = reconstructor.F
        m, k = F.shape
        self._corners = np.empty((m, k, 3))
        self._solve = FastPoisson(reconstructor, weights)

    @classmethod
    def of(cls, interpolation) -> FastFrames:
        """From a ``MeshInterpolation`` with a Lie method (not ``linear``)."""
        if interpolation.method == "linear":
            raise LieshapeError("the linear method has no tangent: FastFrames needs a Lie method")
        return cls(interpolation.tangent, interpolation.reconstructor, interpolation.canonical, interpolation.weights)

    def corners(self, t: float) -> np.ndarray:
        """Corner positions (m, k, 3) at t (a new array)."""
        return corners_at(self._base, self._D, t, self.canonical)

    def __call__(self, t: float) -> np.ndarray:
        """Vertices (n, 3) at t."""
        if not self.fast:
            t = check_time(t)
            with np.errstate(all="ignore"):  # overflow becomes the error below
                X = reconstruct_at(self.tangent, self.reconstructor, t, self.canonical, self.weights)
            return finite_result(X, t)
        corners = corners_at(self._base, self._D, t, self.canonical, out=self._corners)
        return finite_result(self.solve(corners), t)

    def solve(self, corners: np.ndarray) -> np.ndarray:
        """Corners (m, k, 3) -> vertices (n, 3): ``reconstructor(corners, translation_weights=weights)``."""
        return self._solve(corners)


class FastPoisson:
    """``PoissonReconstructor(...)(corners, translation_weights=weights)`` for an unconstrained reconstructor, with
    the placement plan computed once and the row gathers compiled: the per-frame reconstruction of every fast path
    (interpolation frames, transferred poses)."""

    def __init__(self, reconstructor, weights=None):
        if not isinstance(reconstructor, PoissonReconstructor) or reconstructor.constrained.size:
            raise LieshapeError("FastPoisson needs an unconstrained PoissonReconstructor")
        self.reconstructor = reconstructor
        self.placement = reconstructor.placement(weights)  # computed once: the weights do not change per frame
        R = reconstructor.R[reconstructor.free].tocsr()  # the free rows of R: the right-hand side, row by row
        R.sort_indices()
        self._R = (R.indptr.astype(np.int64), R.indices.astype(np.int64), R.data.astype(float))

    def __call__(self, corners: np.ndarray, corner_sums=None) -> np.ndarray:
        """Corners (m, k, 3) -> vertices (n, 3). ``corner_sums`` (one row per entry of ``placement``): each free
        component's weighted corner sum ``cw @ corners``, when the caller has it already (a kernel that sums while
        it writes the corners)."""
        rec = self.reconstructor
        P = np.ascontiguousarray(corners, dtype=float).reshape(-1, 3)
        x = np.zeros((rec.n, 3))
        # the pinned vertices are 0 (no constraints), so K_fp @ x_pinned vanishes: b = R_free @ P, each row in
        # parallel (its sum in index order, whatever the thread count), and the solution scattered by index
        b = np.empty((len(rec.free), 3))
        with LAUNCH:
            csr_rows(*self._R, P, b)
        _put_rows(rec.solve_free(b), rec.free, x)
        for j, (members, cw, vw, total) in enumerate(self.placement):
            summed = cw @ P if corner_sums is None else corner_sums[j]
            shift = (summed - vw @ x) / total  # = sum over the selected corners of w (corner - its vertex) / sum w
            _shift_rows(x, members, shift[0], shift[1], shift[2])
        return x


@njit(cache=True, parallel=True)
def csr_rows(indptr, indices, data, P, b, subtract=False):
    """b = K @ P (``subtract``: b -= K @ P) for a CSR K and P (·, 3), rows in parallel, each row's sum formed first,
    in its index order (as scipy forms it): the right-hand sides of the Poisson frames and of the deform update."""
    for r in prange(b.shape[0]):
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        for j in range(indptr[r], indptr[r + 1]):
            c = indices[j]
            v = data[j]
            s0 += v * P[c, 0]
            s1 += v * P[c, 1]
            s2 += v * P[c, 2]
        if subtract:
            b[r, 0] -= s0
            b[r, 1] -= s1
            b[r, 2] -= s2
        else:
            b[r, 0], b[r, 1], b[r, 2] = s0, s1, s2


@njit(cache=True)
def _put_rows(src, idx, dst):
    for j in range(idx.shape[0]):
        r = idx[j]
        dst[r, 0], dst[r, 1], dst[r, 2] = src[j, 0], src[j, 1], src[j, 2]


@njit(cache=True)
def _shift_rows(dst, idx, s0, s1, s2):
    for j in range(idx.shape[0]):
        r = idx[j]
        dst[r, 0] += s0
        dst[r, 1] += s1
        dst[r, 2] += s2


@njit(cache=True)
def _rigid_at(E, D, i, t):
    """Top 3 rows of E_i @ SE3.exp(t D_i[:6]) as 12 scalars (R row-major, then d)."""
    e00, e01, e02, e10, e11, e12, e20, e21, e22, f0, f1, f2 = se3_exp(
        t * D[i, 0], t * D[i, 1], t * D[i, 2], t * D[i, 3], t * D[i, 4], t * D[i, 5]
    )
    return rigid_compose(
        E[i, 0, 0], E[i, 0, 1], E[i, 0, 2], E[i, 1, 0], E[i, 1, 1], E[i, 1, 2],
        E[i, 2, 0], E[i, 2, 1], E[i, 2, 2], E[i, 0, 3], E[i, 1, 3], E[i, 2, 3],
        e00, e01, e02, e10, e11, e12, e20, e21, e22, f0, f1, f2,
    )  # fmt: skip


@njit(cache=True, parallel=True)
def _tri_kernel(E, A, s, D, t, C, out):
    """Triangles: corners u0 = -R^T d, u0 + R^T[:, :2] V_m of E_i exp(t D_i) (ShearTri tangent D_i[6:8]), with
    V_m = exp(-t (X + sigma I)) (A s)_i^-1 C: the scaled shear's inverse as one exponential."""
    c00, c01, c10, c11 = C[0, 0], C[0, 1], C[1, 0], C[1, 1]
    for i in prange(E.shape[0]):
        r00, r01, r02, r10, r11, r12, r20, r21, r22, d0, d1, d2 = _rigid_at(E, D, i, t)
        w00, w01, w11 = scaled_shear_exp_tri(-t * D[i, 6], -t * D[i, 7], -t * D[i, 8])
        b00, b01, b10, b11 = decode_tri(A[i, 0, 0], A[i, 0, 1], A[i, 1, 1], s[i], c00, c01, c10, c11)
        v00, v01, v10, v11 = upper_times_tri(w00, w01, w11, b00, b01, b10, b11)
        f0, f1, f2, g0, g1, g2 = rotate_edges_tri(v00, v01, v10, v11, r00, r01, r02, r10, r11, r12)
        p0, p1, p2 = first_corner(r00, r01, r02, r10, r11, r12, r20, r21, r22, d0, d1, d2)
        out[i, 0, 0], out[i, 0, 1], out[i, 0, 2] = p0, p1, p2
        out[i, 1, 0], out[i, 1, 1], out[i, 1, 2] = p0 + f0, p1 + f1, p2 + f2
        out[i, 2, 0], out[i, 2, 1], out[i, 2, 2] = p0 + g0, p1 + g1, p2 + g2


@njit(cache=True, parallel=True)
def _tet_kernel(E, A, s, D, t, C, out):
    """Tetrahedra: corners u0 = -R^T d, u0 + R^T V_m of E_i exp(t D_i) (ShearTet tangent D_i[6:11]), with
    V_m = exp(-t (X + sigma I)) (A s)_i^-1 C."""
    c00, c01, c02 = C[0, 0], C[0, 1], C[0, 2]
    c10, c11, c12 = C[1, 0], C[1, 1], C[1, 2]
    c20, c21, c22 = C[2, 0], C[2, 1], C[2, 2]
    for i in prange(E.shape[0]):
        r00, r01, r02, r10, r11, r12, r20, r21, r22, d0, d1, d2 = _rigid_at(E, D, i, t)
        w00, w01, w02, w11, w12, w22 = scaled_shear_exp_tet(
            -t * D[i, 6], -t * D[i, 7], -t * D[i, 8], -t * D[i, 9], -t * D[i, 10], -t * D[i, 11]
        )
        b00, b01, b02, b10, b11, b12, b20, b21, b22 = decode_tet(
            A[i, 0, 0], A[i, 0, 1], A[i, 0, 2], A[i, 1, 1], A[i, 1, 2], A[i, 2, 2], s[i],
            c00, c01, c02, c10, c11, c12, c20, c21, c22,
        )  # fmt: skip
        v00, v01, v02, v10, v11, v12, v20, v21, v22 = upper_times_tet(
            w00, w01, w02, w11, w12, w22, b00, b01, b02, b10, b11, b12, b20, b21, b22
        )
        f0, f1, f2, g0, g1, g2, h0, h1, h2 = rotate_edges_tet(
            v00, v01, v02, v10, v11, v12, v20, v21, v22, r00, r01, r02, r10, r11, r12, r20, r21, r22
        )
        p0, p1, p2 = first_corner(r00, r01, r02, r10, r11, r12, r20, r21, r22, d0, d1, d2)
        out[i, 0, 0], out[i, 0, 1], out[i, 0, 2] = p0, p1, p2
        out[i, 1, 0], out[i, 1, 1], out[i, 1, 2] = p0 + f0, p1 + f1, p2 + f2
        out[i, 2, 0], out[i, 2, 1], out[i, 2, 2] = p0 + g0, p1 + g1, p2 + g2
        out[i, 3, 0], out[i, 3, 1], out[i, 3, 2] = p0 + h0, p1 + h1, p2 + h2


guard(__name__)
