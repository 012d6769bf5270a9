"""SE(3): rigid motions [R d; 0 1] (thesis sec. 2.3.1, App. A.3.1-A.3.2, with the V matrices corrected).

Tangent layout (6,): ``(omega, v)`` with ``hat = [[omega^x, v], [0, 0]]``. Closed forms::

    exp: R = I + a W + b W^2,  d = V v,  V = I + b W + c W^2
         a = sin(th)/th, b = (1 - cos th)/th^2, c = (th - sin th)/th^3
    log: th, axis from the quaternion of R (Shepperd's method: exact near th = pi, never divides by sin th),
         v = V^-1 d,  V^-1 = I - W/2 + e W^2,  e = (1 - (th/2) cot(th/2)) / th^2

(The appendix writes V with Omega^3 and with R in place of Omega; those are the typos.) All coefficients switch to
their Taylor series for th < 1 (a, b, c) and th < 0.1 (e), so th -> 0 is exact; log near pi is exact because the
axis comes from the dominant quaternion component, not from (R - R^T) / (2 sin th).

Large angles (t omega at large t): th is the norm of w taken with w scaled by its largest component when that is
above 1e150 (th^2 would overflow), and for th >= 1 the coefficients are applied to the unit axis n = w / th,
``R = I + sin th [n]x + 2 sin^2(th/2) [n]x^2``, ``V v = v + (2 sin^2(th/2)/th) n x v + ((th - sin th)/th)
n x (n x v)``: each term is bounded by |v|, where b W^2 v and c W^2 v would form th^2 |v| before dividing it away.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from .base import MatrixGroup
from .vectors import cross


def _series(theta2: np.ndarray, coefficients: list[float]) -> np.ndarray:
    out = np.zeros_like(theta2)
    for c in reversed(coefficients):
        out = out * theta2 + c
    return out


_A = [(-1) ** k / math.factorial(2 * k + 1) for k in range(10)]
_B = [(-1) ** k / math.factorial(2 * k + 2) for k in range(10)]
_C = [(-1) ** k / math.factorial(2 * k + 3) for k in range(10)]
# (1 - x cot x) / (4 x^2) with x = th / 2, in powers of th^2: 2^(2k) |B_2k| / (2k)! x^(2k-2) / 4.
_BERNOULLI = [1 / 6, 1 / 30, 1 / 42, 1 / 30, 5 / 66, 691 / 2730, 7 / 6]
_E = [
    2 ** (2 * k) * _BERNOULLI[k - 1] / math.factorial(2 * k) / 4.0 / 4 ** (k - 1) for k in range(1, len(_BERNOULLI) + 1)
]


def rodrigues_coefficients(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(a, b, c) of the module docstring, accurate for every theta >= 0."""
    small = theta < 1.0
    t = np.where(small, 1.0, theta)
    t2 = theta * theta
    a = np.where(small, _series(t2, _A), np.sin(t) / t)
    b = np.where(small, _series(t2, _B), 2.0 * np.sin(0.5 * t) ** 2 / (t * t))
    c = np.where(small, _series(t2, _C), (t - np.sin(t)) / (t * t * t))
    return a, b, c


def rotation_angle(w: np.ndarray) -> np.ndarray:
    """|w| over the last axis, without overflow: w is scaled by its largest component when that exceeds 1e150."""
    big = np.max(np.abs(w), axis=-1)
    huge = big > _HUGE
    if not huge.any():
        return np.linalg.norm(w, axis=-1)
    scale = np.where(huge, big, 1.0)
    return scale * np.linalg.norm(w / scale[..., None], axis=-1)


_HUGE = 1e150  # components above this: |w| by the scaled norm (w . w would overflow)


def unit_axis_coefficients(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(rho, a rho, b rho^2, c rho^2) with rho = max(theta, 1): w = rho n, and the rotation's terms a W, b W^2 and
    the translation's b W, c W^2 applied to n instead of w (module docstring). Below theta = 1 these are
    ``rodrigues_coefficients``; above, sin th, 2 sin^2(th/2) and th - sin th, which no theta overflows."""
    small = theta < 1.0
    a, b, c = rodrigues_coefficients(np.where(small, theta, 0.0))
    st = np.sin(theta)
    sh = np.sin(0.5 * theta)
    rho = np.where(small, 1.0, theta)
    return rho, np.where(small, a, st), np.where(small, b, 2.0 * sh * sh), np.where(small, c, theta - st)


def skew(w: np.ndarray) -> np.ndarray:
    """(..., 3) -> (..., 3, 3) cross-product matrix."""
    W = np.zeros(w.shape[:-1] + (3, 3))
    W[..., 0, 1], W[..., 0, 2] = -w[..., 2], w[..., 1]
    W[..., 1, 0], W[..., 1, 2] = w[..., 2], -w[..., 0]
    W[..., 2, 0], W[..., 2, 1] = -w[..., 1], w[..., 0]
    return W


def so3_exp(w: np.ndarray) -> np.ndarray:
    """Rotation vector (..., 3) -> rotation matrix (..., 3, 3)."""
    theta = rotation_angle(w)
    rho, a, b, _ = unit_axis_coefficients(theta)
    n = w / rho[..., None]
    R = b[..., None, None] * (n[..., :, None] * n[..., None, :])
    diag = 1.0 - b * np.minimum(theta, 1.0) ** 2
    R += a[..., None, None] * skew(n)
    for i in range(3):
        R[..., i, i] += diag
    return R


def nearest_rotation(M: np.ndarray) -> np.ndarray:
    """The proper rotation nearest to each matrix (..., 3, 3) in the Frobenius norm: U diag(1, 1, d) V^T from the
    SVD M = U S V^T, d = sign det(U V^T) (the polar rotation when det M > 0; Kabsch's fix otherwise)."""
    U, _, Vt = np.linalg.svd(M)
    d = np.sign(np.linalg.det(U) * np.linalg.det(Vt))
    d = np.where(d == 0, 1.0, d)
    U = U.copy()
    U[..., :, 2] *= d[..., None]
    return U @ Vt


def polar_decomposition(L: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(..., 3, 3) with det > 0 -> (Q, S): L = Q S, Q a rotation, S symmetric positive definite.

    From the SVD L = U diag(sigma) V^T: Q = U V^T, S = V diag(sigma) V^T (symmetrised).
    """
    U, sigma, Vt = np.linalg.svd(L)
    Q = U @ Vt
    S = np.swapaxes(Vt, -1, -2) @ (sigma[..., :, None] * Vt)
    return Q, 0.5 * (S + np.swapaxes(S, -1, -2))


def rotation_to_quaternion(R: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) -> unit quaternions (..., 4) = (x, y, z, w) with w >= 0 (Shepperd 1978).

    The largest of 4w^2, 4x^2, 4y^2, 4z^2 (>= 1) comes from the diagonal; the other components from off-diagonal
    sums and differences divided by it, so no branch divides by a small number (exact near angle pi).
    """
    tr = R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2]
    four_sq = np.stack(
        [1 + 2 * R[..., 0, 0] - tr, 1 + 2 * R[..., 1, 1] - tr, 1 + 2 * R[..., 2, 2] - tr, 1 + tr], axis=-1
    )
    choice = np.argmax(four_sq, axis=-1)
    sq = np.maximum(np.take_along_axis(four_sq, choice[..., None], axis=-1)[..., 0], 0.0)
    a21, a02, a10 = R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]  # 4w(x,y,z)
    s01, s02, s12 = R[..., 0, 1] + R[..., 1, 0], R[..., 0, 2] + R[..., 2, 0], R[..., 1, 2] + R[..., 2, 1]
    # row i is 4 q_i (x, y, z, w); dividing the chosen row by 4 |q_i| = 2 sqrt(sq) gives +-q.
    rows = np.stack(
        [
            np.stack([sq, s01, s02, a21], axis=-1),
            np.stack([s01, sq, s12, a02], axis=-1),
            np.stack([s02, s12, sq, a10], axis=-1),
            np.stack([a21, a02, a10, sq], axis=-1),
        ],
        axis=-2,
    )
    q = np.take_along_axis(rows, choice[..., None, None], axis=-2)[..., 0, :] / (2.0 * np.sqrt(sq)[..., None])
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., 3:4] < 0, -q, q)


def quaternion_to_rotvec(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit quaternions (x, y, z, w), w >= 0 -> (rotation vector, angle theta, w) with theta in [0, pi]."""
    v = q[..., :3]
    w = q[..., 3]
    n = np.linalg.norm(v, axis=-1)
    theta = 2.0 * np.arctan2(n, w)
    small = n < 1e-4
    ws = np.where(small, w, 1.0)  # w ~ 1 where n is small; never divide by w elsewhere (w = 0 at pi)
    ratio = np.where(small, 2.0 / ws * (1.0 - (n / ws) ** 2 / 3.0), theta / np.where(small, 1.0, n))
    return v * ratio[..., None], theta, w


def so3_log(R: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) -> rotation vectors (..., 3), angle in [0, pi]."""
    return quaternion_to_rotvec(rotation_to_quaternion(R))[0]


class SE3Group(MatrixGroup):
    """Rigid motions [R d; 0 1] (sec. 2.3.1), stored as (..., 4, 4) matrices; tangent (omega, v).

    exp and log are the closed forms of the module docstring (App. A.3.1-A.3.2); the adjoint is the closed form
    [[R, 0], [d^x R, R]] of the (omega, v) layout.
    """

    name = "SE3"
    dim = 6
    matrix_size = 4

    def inverse(self, g: np.ndarray) -> np.ndarray:
        """[R^T, -R^T d; 0, 1]."""
        R = g[..., :3, :3]
        d = g[..., :3, 3]
        out = np.zeros_like(g)
        Rt = np.swapaxes(R, -1, -2)
        out[..., :3, :3] = Rt
        out[..., :3, 3] = -np.einsum("...ij,...j->...i", Rt, d)
        out[..., 3, 3] = 1.0
        return out

    def exp(self, x: ArrayLike) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        w, v = x[..., :3], x[..., 3:]
        rho, _, b, c = unit_axis_coefficients(rotation_angle(w))
        n = w / rho[..., None]
        nxv = cross(n, v)
        d = v + (b / rho)[..., None] * nxv + (c / rho)[..., None] * cross(n, nxv)
        out = np.zeros(x.shape[:-1] + (4, 4))
        out[..., :3, :3] = so3_exp(w)
        out[..., :3, 3] = d
        out[..., 3, 3] = 1.0
        return out

    def log(self, g: np.ndarray) -> np.ndarray:
        g = np.asarray(g, dtype=float)
        w, theta, _ = quaternion_to_rotvec(rotation_to_quaternion(g[..., :3, :3]))
        d = g[..., :3, 3]
        small = theta < 0.1
        t = np.where(small, 1.0, theta)
        half = 0.5 * t
        e = np.where(small, _series(theta * theta, _E), (1.0 - half / np.tan(half)) / (t * t))
        wxd = cross(w, d)
        v = d - 0.5 * wxd + e[..., None] * cross(w, wxd)
        return np.concatenate([w, v], axis=-1)

    def hat(self, x: ArrayLike) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        X = np.zeros(x.shape[:-1] + (4, 4))
        X[..., :3, :3] = skew(x[..., :3])
        X[..., :3, 3] = x[..., 3:]
        return X

    def vee(self, X: ArrayLike) -> np.ndarray:
        X = np.asarray(X, dtype=float)
        w = np.stack([X[..., 2, 1] - X[..., 1, 2], X[..., 0, 2] - X[..., 2, 0], X[..., 1, 0] - X[..., 0, 1]], -1)
        return np.concatenate([0.5 * w, X[..., :3, 3]], axis=-1)

    def adjoint(self, g: np.ndarray) -> np.ndarray:
        R = g[..., :3, :3]
        Ad = np.zeros(g.shape[:-2] + (6, 6))
        Ad[..., :3, :3] = R
        Ad[..., 3:, 3:] = R
        Ad[..., 3:, :3] = skew(g[..., :3, 3]) @ R
        return Ad

    def to_matrix4(self, g: np.ndarray) -> np.ndarray:
        return np.asarray(g, dtype=float)


SE3 = SE3Group()
