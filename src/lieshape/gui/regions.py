"""Selections by planes: the elements on one side of a plane, a mesh's symmetry plane, and a selection mirrored
across it.

:func:`symmetry_plane` is the plane through the (area-weighted) centroid, its normal within a tilt of a world
axis, whose reflection maps the mesh nearest onto itself (a coarse grid of tilts, then Nelder-Mead, scored by
k-d tree distances). :func:`mirror_elements` maps elements to the element nearest to their mirrored centroid, so a
selection on the left hand becomes one on the right hand.

Example::

    n, d = symmetry_plane(V, F, "x")                 # plane n . x = d
    right = mirror_elements(V, F, left, n, d)
    upper = plane_side(V, F, point=[0, 0, 1], normal=[0, 0, 1])
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize
from scipy.spatial import cKDTree

from ..errors import LieshapeError

AXES = ("x", "y", "z")


def _unit(v, name: str) -> np.ndarray:
    try:
        v = np.asarray(v, dtype=float).reshape(3)
    except (TypeError, ValueError):
        raise LieshapeError(f"{name}: expected 3 numbers") from None
    n = np.linalg.norm(v)
    if not np.isfinite(n) or n == 0:
        raise LieshapeError(f"{name}: expected a finite, non-zero vector")
    return v / n


def centroids(V, F) -> np.ndarray:
    """(m, 3) centroids of the elements."""
    return np.asarray(V, dtype=float)[np.asarray(F, dtype=np.int64)].mean(axis=1)


def plane_side(V, F, point, normal) -> np.ndarray:
    """Sorted elements whose centroid lies on the side of the plane through ``point`` that ``normal`` points to."""
    n = _unit(normal, "plane normal")
    p = np.asarray(point, dtype=float).reshape(3)
    if not np.isfinite(p).all():
        raise LieshapeError("plane point: expected 3 finite numbers")
    return np.flatnonzero((centroids(V, F) - p) @ n > 0)


def _weights(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Per vertex: the area (volume for tets) of its elements, a third (a quarter) each, for the centroid."""
    X = V[F]
    if F.shape[1] == 3:
        size = 0.5 * np.linalg.norm(np.cross(X[:, 1] - X[:, 0], X[:, 2] - X[:, 0]), axis=1)
    else:
        size = np.abs(np.einsum("ij,ij->i", np.cross(X[:, 1] - X[:, 0], X[:, 2] - X[:, 0]), X[:, 3] - X[:, 0])) / 6
    w = np.bincount(F.ravel(), np.repeat(size / F.shape[1], F.shape[1]), minlength=len(V))
    return w if w.sum() > 0 else np.ones(len(V))


def _tangents(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    e1 = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(n, e1)


def symmetry_plane(V, F, axis: str = "x", max_tilt_deg: float = 30.0, samples: int = 1000, seed: int = 0):
    """(unit normal n, offset d) of the plane n . x = d through the mesh's (area-weighted) centroid whose
    reflection maps the mesh nearest onto itself, the normal within ``max_tilt_deg`` of world ``axis`` ("x", "y"
    or "z"). The tilt minimises the mean squared distance from reflected sample vertices to the nearest vertex
    (capped, so that a part out of symmetry weighs little): the best of a coarse grid, then Nelder-Mead."""
    if axis not in AXES:
        raise LieshapeError(f"symmetry axis: expected one of {', '.join(AXES)}, got {axis!r}")
    V = np.asarray(V, dtype=float)
    F = np.asarray(F, dtype=np.int64)
    used = np.unique(F)
    X = V[used]
    c = np.average(X, axis=0, weights=_weights(V, F)[used])
    tree = cKDTree(X)
    cap = 0.05 * float(np.linalg.norm(X.max(axis=0) - X.min(axis=0)))  # a pair farther apart is no pair
    rng = np.random.default_rng(seed)
    P = X[rng.choice(len(X), min(samples, len(X)), replace=False)] - c
    a = np.eye(3)[AXES.index(axis)]
    e1, e2 = _tangents(a)

    def normal(uv) -> np.ndarray:
        n = a + uv[0] * e1 + uv[1] * e2
        return n / np.linalg.norm(n)

    def score(uv) -> float:
        n = normal(uv)
        dist, _ = tree.query(P - 2.0 * (P @ n)[:, None] * n + c, distance_upper_bound=cap)
        return float(np.mean(np.minimum(dist, cap) ** 2))

    half = np.tan(np.radians(max_tilt_deg))
    g = np.linspace(-half, half, 5)
    starts = [np.array([u, v]) for u in g for v in g]
    best = min(starts, key=score)  # coarse, then Nelder-Mead from the best tilt
    step = g[1] - g[0]
    simplex = np.array([best, best + [step, 0.0], best + [0.0, step]])
    res = minimize(score, best, method="Nelder-Mead", options={"initial_simplex": simplex, "xatol": 1e-5,
                                                                 "fatol": 0.0, "maxiter": 200})  # fmt: skip
    uv = res.x if res.fun <= score(best) else best
    if np.hypot(*uv) > half:
        uv = uv * half / np.hypot(*uv)
    n = normal(uv)
    return n, float(n @ c)


def mirror_points(points, normal, offset: float) -> np.ndarray:
    """Points reflected across the plane n . x = offset."""
    n = _unit(normal, "mirror normal")
    P = np.asarray(points, dtype=float)
    return P - 2.0 * ((P @ n) - offset)[..., None] * n


def mirror_elements(V, F, elements, normal, offset: float) -> np.ndarray:
    """Sorted elements nearest to the mirrored centroids of ``elements`` across the plane n . x = offset."""
    C = centroids(V, F)
    el = np.asarray(elements, dtype=np.int64)
    _, j = cKDTree(C).query(mirror_points(C[el], normal, offset))
    return np.unique(j)
