"""Rigid alignment of elements (thesis sec. 2.3 step 1, Fig. 2.1): a batched QR of the edge matrix.

The rotation R takes edge u0u1 to +x and face (u0, u1, u2) into the xy plane with u2 at positive y; d moves
R u0 to the origin. The aligned edges form an upper-triangular matrix with positive diagonal.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..groups.vectors import cross, dot

# Elements whose volume (area) is below this fraction of (longest edge)^3 (^2) count as degenerate.
DEGENERACY_TOLERANCE = 1e-12


def aligned_frame(vertices: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertices (n, 4, 3) or (n, 3, 3) -> (E (n, 4, 4), C (n, 3, 3) or (n, 2, 2), bad (n,) bool).

    ``bad`` flags degenerate (zero volume / area, non-finite) elements and, for tets, inverted ones; their E and
    C are filled with the identity so that nothing downstream produces NaN before the caller raises.
    """
    v = np.asarray(vertices, dtype=float)
    with np.errstate(invalid="ignore", over="ignore"):  # non-finite input is flagged below, not warned about
        # The size test is relative, so it is evaluated on each element moved to its first corner and scaled by a
        # power of 2 (exact) to a largest coordinate in [0.5, 1): volume / edge^3 without overflow or underflow
        # (well-shaped tets of size 1e150 or 1e-150 are not degenerate); C is scaled back, E moved back.
        origin = v[:, :1]
        rel = v - origin
        big = np.abs(rel).max(axis=(1, 2))
        _, ex = np.frexp(np.where(np.isfinite(big), big, 1.0))
        E, C, bad = _aligned_frame(np.ldexp(rel, -ex[:, None, None]))
        C = np.ldexp(C, np.where(bad, 0, ex)[:, None, None])
        E[:, :3, 3] = np.where(bad[:, None], 0.0, -np.einsum("nij,nj->ni", E[:, :3, :3], origin[:, 0]))
        return E, C, bad


def _aligned_frame(v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n, k = v.shape[0], v.shape[1]
    e1 = v[:, 1] - v[:, 0]
    e2 = v[:, 2] - v[:, 0]
    l1 = np.linalg.norm(e1, axis=-1)
    zc = cross(e1, e2)
    lz = np.linalg.norm(zc, axis=-1)
    edges = [e1, e2, v[:, 2] - v[:, 1]]
    if k == 4:
        e3 = v[:, 3] - v[:, 0]
        edges += [e3, v[:, 3] - v[:, 1], v[:, 3] - v[:, 2]]
    scale = np.max(np.stack([np.linalg.norm(e, axis=-1) for e in edges], -1), axis=-1)
    finite = np.isfinite(v).all(axis=(1, 2))
    area_ok = lz > DEGENERACY_TOLERANCE * scale**2
    ok = finite & area_ok & (l1 > 0)
    safe_l1 = np.where(ok, l1, 1.0)
    safe_lz = np.where(ok, lz, 1.0)
    x = np.where(ok[:, None], e1 / safe_l1[:, None], [1.0, 0, 0])
    z = np.where(ok[:, None], zc / safe_lz[:, None], [0, 0, 1.0])
    y = cross(z, x)
    R = np.stack([x, y, z], axis=1)  # rows
    E = np.zeros((n, 4, 4))
    E[:, :3, :3] = R
    E[:, :3, 3] = -np.einsum("nij,nj->ni", R, np.where(ok[:, None], v[:, 0], 0.0))
    E[:, 3, 3] = 1.0
    m = 3 if k == 4 else 2
    C = np.zeros((n, m, m))
    C[:, 0, 0] = np.where(ok, l1, 1.0)
    C[:, 0, 1] = np.where(ok, dot(x, e2), 0.0)
    C[:, 1, 1] = np.where(ok, dot(y, e2), 1.0)
    if k == 4:
        wz = dot(z, e3)
        vol_ok = wz * lz > DEGENERACY_TOLERANCE * scale**3  # 2 * 3 * volume = (e1 x e2) . e3
        ok &= vol_ok & np.isfinite(wz)
        C[:, 0, 2] = np.where(ok, dot(x, e3), 0.0)
        C[:, 1, 2] = np.where(ok, dot(y, e3), 0.0)
        C[:, 2, 2] = np.where(ok, wz, 1.0)
        C[~ok] = np.eye(3)
    E[~ok] = np.eye(4)
    return E, C, ~ok


def degenerate_kind(vertices: np.ndarray, bad: np.ndarray) -> str:
    """Words for the error message: 'degenerate' and/or 'inverted'."""
    if vertices.shape[1] == 3:
        return "triangles are degenerate (zero area or non-finite)"
    v = vertices[bad]
    signed = np.einsum("ni,ni->n", cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]), v[:, 3] - v[:, 0])
    if np.all(signed < 0):
        return "tetrahedra are inverted (negative volume)"
    return "tetrahedra are degenerate (zero volume, non-finite) or inverted"
