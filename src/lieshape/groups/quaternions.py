"""Unit quaternions (x, y, z, w), batched: products, matrices, the shortest arc and Horn's trace form.

Used where a rotation is picked from a one-parameter family (``meshes.winding``): the rotations taking a unit
vector b onto a unit vector c are ``q(psi) = cos(psi/2) q0 + sin(psi/2) (c, 0) q0``, a great circle in the unit
quaternions, and both "turns about a given axis" and "matches a linear map" are quadratic forms on it.
"""

from __future__ import annotations

import numpy as np

from .vectors import cross


def quaternion_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a b of quaternions (..., 4) stored (x, y, z, w): the rotation of b, then that of a."""
    av, aw = a[..., :3], a[..., 3:]
    bv, bw = b[..., :3], b[..., 3:]
    return np.concatenate([aw * bv + bw * av + cross(av, bv), aw * bw - np.sum(av * bv, -1, keepdims=True)], -1)


def quaternion_matrix(q: np.ndarray) -> np.ndarray:
    """Unit quaternions (..., 4) (x, y, z, w) -> rotation matrices (..., 3, 3)."""
    x, y, z, w = np.moveaxis(np.asarray(q, dtype=float), -1, 0)
    rows = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]
    return np.stack([np.stack(r, -1) for r in rows], -2)


def shortest_arc(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Unit quaternions (m, 4) of the smallest rotations taking unit vectors a (m, 3) onto b (m, 3).

    Opposite vectors (a = -b) get a half turn about an axis perpendicular to a.

    >>> q = shortest_arc(np.array([[1.0, 0, 0]]), np.array([[0.0, 1, 0]]))
    >>> np.round(quaternion_matrix(q)[0] @ [1, 0, 0], 12).tolist()
    [0.0, 1.0, 0.0]
    """
    d = np.sum(a * b, axis=-1)
    q = np.concatenate([cross(a, b), (1.0 + d)[:, None]], axis=-1)
    opposite = (1.0 + d) < 1e-12
    if opposite.any():
        helper = np.where(np.abs(a[opposite, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
        perp = cross(a[opposite], helper)
        q[opposite] = np.concatenate([perp / np.linalg.norm(perp, axis=1, keepdims=True), np.zeros((len(perp), 1))], 1)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def trace_form(M: np.ndarray) -> np.ndarray:
    """Horn's 4x4 symmetric matrices N (m, 4, 4) with ``tr(R(q)^T M) = q^T N q`` for unit q = (x, y, z, w).

    >>> M = np.diag([1.0, 2.0, 3.0])[None]
    >>> bool(np.isclose(np.array([0, 0, 0, 1.0]) @ trace_form(M)[0] @ [0, 0, 0, 1.0], 6.0))
    True
    """
    S = np.asarray(M, dtype=float)
    xx, xy, xz = S[:, 0, 0], S[:, 0, 1], S[:, 0, 2]
    yx, yy, yz = S[:, 1, 0], S[:, 1, 1], S[:, 1, 2]
    zx, zy, zz = S[:, 2, 0], S[:, 2, 1], S[:, 2, 2]
    rows = [  # Horn (1987) in the order (w, x, y, z), reordered to (x, y, z, w) below
        [xx + yy + zz, zy - yz, xz - zx, yx - xy],
        [zy - yz, xx - yy - zz, xy + yx, zx + xz],
        [xz - zx, xy + yx, -xx + yy - zz, yz + zy],
        [yx - xy, zx + xz, yz + zy, -xx - yy + zz],
    ]
    N = np.stack([np.stack(r, -1) for r in rows], -2)
    order = [1, 2, 3, 0]
    return N[:, order][:, :, order]
