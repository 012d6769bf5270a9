"""Face picking by a click ray and handle growing by rings of the dual graph, in plain numpy (no viewer needed).

A click in the browser gives a ray (origin, direction) in world coordinates. :func:`ray_hits` intersects it with
every triangle at once (Möller–Trumbore, vectorised over all faces) and :func:`pick_element` returns the nearest
hit element: the triangle itself for a surface mesh, the tetrahedron owning the hit boundary triangle for a tet
mesh (see :func:`surface_of`).

Example::

    tris, owner = surface_of(F)
    k = pick_element(V, tris, owner, origin, direction)      # element index or None
    grown = grow_rings(dual_graph(F), [k], rings=2)
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..errors import ArrayShapeError

#: Relative tolerance on the triangle-ray determinant (parallel rays) and barycentric slack at shared edges.
EPS = 1e-12


def surface_of(F) -> tuple[np.ndarray, np.ndarray]:
    """The triangles to show and pick, and the element each belongs to.

    Triangles (m, 3): themselves, owner ``arange(m)``. Tetrahedra (m, 4): the boundary triangles (faces of exactly
    one tet, oriented outward, as :func:`lieshape.shapes.boundary_faces`) and the tet owning each.
    """
    F = np.asarray(F, dtype=np.int64)
    if F.ndim != 2 or F.shape[1] not in (3, 4):
        raise ArrayShapeError(f"elements must be triangles (m, 3) or tetrahedra (m, 4), got shape {F.shape}")
    if F.shape[1] == 3:
        return F, np.arange(len(F))
    tris = F[:, [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]]].reshape(-1, 3)
    owner = np.repeat(np.arange(len(F)), 4)
    _, inverse, counts = np.unique(np.sort(tris, axis=1), axis=0, return_inverse=True, return_counts=True)
    keep = counts[inverse.ravel()] == 1
    return tris[keep], owner[keep]


def ray_hits(V, tris, origin, direction) -> np.ndarray:
    """Ray parameter t >= 0 of the hit of ``origin + t * direction`` with each triangle (inf where it misses).

    Möller–Trumbore over all triangles at once; both sides of a triangle are hit; a ray through a shared edge hits
    both neighbours (the caller's nearest-hit choice then picks either). Degenerate triangles never hit.
    """
    V = np.asarray(V, dtype=float)
    tris = np.asarray(tris, dtype=np.int64)
    o = np.asarray(origin, dtype=float).reshape(3)
    d = np.asarray(direction, dtype=float).reshape(3)
    a = V[tris[:, 0]]
    e1 = V[tris[:, 1]] - a
    e2 = V[tris[:, 2]] - a
    p = np.cross(d, e2)
    det = np.einsum("ij,ij->i", e1, p)
    scale = np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1) * max(np.linalg.norm(d), 1e-300)
    ok = np.abs(det) > EPS * np.maximum(scale, 1e-300)
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = o - a
    u = np.einsum("ij,ij->i", s, p) * inv
    q = np.cross(s, e1)
    v = (q @ d) * inv
    t = np.einsum("ij,ij->i", e2, q) * inv
    slack = 1e-9
    hit = ok & (u >= -slack) & (v >= -slack) & (u + v <= 1.0 + slack) & (t >= 0.0)
    return np.where(hit, t, np.inf)


def pick_triangle(V, tris, origin, direction) -> int | None:
    """Index into ``tris`` of the nearest triangle the ray hits, or None."""
    t = ray_hits(V, tris, origin, direction)
    if t.size == 0:
        return None
    k = int(np.argmin(t))
    return k if np.isfinite(t[k]) else None


def pick_element(V, tris, owner, origin, direction) -> int | None:
    """The element (``owner`` of the nearest hit triangle) under the ray, or None when it misses the mesh."""
    k = pick_triangle(V, tris, origin, direction)
    return None if k is None else int(np.asarray(owner)[k])


def grow_rings(adjacency: sp.spmatrix, elements, rings: int = 1, blocked=None) -> np.ndarray:
    """``elements`` plus ``rings`` rings of dual-graph neighbours (elements sharing a side), sorted.

    ``blocked`` (boolean mask over elements) are never added and growth does not pass through them (e.g. elements
    touching another handle's vertices).
    """
    A = sp.csr_matrix(adjacency)
    m = A.shape[0]
    mask = np.zeros(m, dtype=bool)
    mask[np.asarray(elements, dtype=np.int64)] = True
    allowed = np.ones(m, dtype=bool) if blocked is None else ~np.asarray(blocked, dtype=bool)
    for _ in range(max(int(rings), 0)):
        reach = (A @ mask.astype(np.int8)) > 0
        new = reach & allowed & ~mask
        if not new.any():
            break
        mask |= new
    return np.flatnonzero(mask)


def touching(F, vertex_mask) -> np.ndarray:
    """Boolean mask of the elements that use any vertex in ``vertex_mask``."""
    F = np.asarray(F, dtype=np.int64)
    return np.asarray(vertex_mask, dtype=bool)[F].any(axis=1)
