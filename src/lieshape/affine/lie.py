"""Affine interpolation on M = SE(3) x G_A x G_S (thesis ch. 2, eq. 2.2-2.4).

Each map is decomposed T = A S E (Theorem 2.3.1) and moved along the geodesic of M:
``p(t) = p0 exp(t log(p0^-1 p1))`` (eq. 2.4), whose from-the-identity case is
``T_t = exp(t log A) exp(t log S) exp(t log E)`` (eq. 2.2). Defined for every orientation-preserving map and
every real t (extrapolation included); never NaN for valid input.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..elements import Canonical, as_map_stack, compose_affine, decode, decompose_affine, encode, group_of
from ..errors import ArrayShapeError
from ..groups import TET


def _as_times(t: ArrayLike) -> np.ndarray:
    t = np.atleast_1d(np.asarray(t, dtype=float))
    if t.ndim != 1:
        raise ArrayShapeError(f"t must be a scalar or a 1-D array of times, got shape {t.shape}")
    return t


def lie_path(T0: ArrayLike, T1: ArrayLike, t: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Maps (n, 4, 4) -> paths (len(t), n, 4, 4) and ok (n,) (always True): eq. 2.4 between decompositions.

    >>> T = np.diag([2.0, 2.0, 2.0, 1.0])
    >>> float(lie_path(np.eye(4)[None], T[None], [0.5])[0][0, 0, 0, 0])  # sqrt(2)
    1.414213562373095
    """
    t = _as_times(t)
    T0, T1 = as_map_stack(T0), as_map_stack(T1)
    p0 = decompose_affine(T0, validate=False)
    p1 = decompose_affine(T1, validate=False)
    x = TET.between(p0, p1)
    path = compose_affine(TET.geodesic(p0, x, t))
    return path, np.ones(len(T0), dtype=bool)


def lie_from_identity(T: ArrayLike, t: ArrayLike) -> np.ndarray:
    """T_t of eq. 2.2 for maps (n, 4, 4): (len(t), n, 4, 4)."""
    t = _as_times(t)
    x = TET.log(decompose_affine(as_map_stack(T), validate=False))
    return compose_affine(TET.exp(t[:, None, None] * x))


def interpolate_elements(P: ArrayLike, Q: ArrayLike, t: ArrayLike, canonical: Canonical | None = None) -> np.ndarray:
    """Tetrahedra (n, 4, 3) or triangles (n, 3, 3) P -> Q along eq. 2.4: vertices (len(t), n, k, 3).

    Invariant to the choice of canonical element (Theorem 2.5.1), reversible (Lemma 2.4.5).
    """
    t = _as_times(t)
    P = np.asarray(P, dtype=float)
    G = group_of(P.shape[1])
    p, q = encode(P, canonical), encode(Q, canonical)
    r = G.geodesic(p, G.between(p, q), t)
    return decode(r, canonical)
