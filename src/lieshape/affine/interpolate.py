"""One call for every affine interpolation method: the Lie-group method and the baselines (thesis sec. 2.6).

Methods (``registry.AFFINE_INTERPOLATION``): ``lie`` (eq. 2.2 / 2.4, always defined), ``polar`` (Shoemake & Duff
1992), ``sumner`` (Sumner et al. 2005), ``alexa`` (Alexa 2002) and ``sam`` (Rossignac & Vinacua 2011). A method that
cannot interpolate a map returns NaN for it and ``ok = False``; nothing raises for that.
"""

from __future__ import annotations

import numpy as np

from ..elements import check_affine, element_maps, encode, triangle_fourth_vertex
from ..errors import LieshapeError
from ..registry import AFFINE_INTERPOLATION
from .lie import _as_times
from .lie import interpolate_elements as lie_interpolate_elements

METHODS = AFFINE_INTERPOLATION.names


def _method(name: str):
    AFFINE_INTERPOLATION.check(name)
    if name == "lie":
        from . import fast

        return lambda T0, T1, t: _finite(fast.lie_path_fast(T0, T1, t))
    from .baselines import BASELINES  # scipy.linalg: not loaded for the command line's start-up

    return BASELINES[name]


def _finite(paths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(paths, ok): ok False for a map whose path is NaN at some t (its exact result is not representable)."""
    return paths, np.isfinite(paths).all(axis=tuple(i for i in range(paths.ndim) if i != 1))


def interpolate_maps(maps, t, *, to=None, method: str = "lie") -> tuple[np.ndarray, np.ndarray]:
    """Interpolate affine maps for any real t.

    ``maps`` is one 4x4 map or an (n, 4, 4) stack. Without ``to`` the path runs from the identity to ``maps``
    (eq. 2.2); with ``to`` it runs from ``maps`` to ``to`` pairwise (eq. 2.4). Returns ``(paths, ok)`` with paths
    (len(t), n, 4, 4) and ok (n,) bool. ``lie`` is finite wherever its exact result is representable in float64;
    where it is not (entries beyond ~1.8e308 at large |t|) those maps' paths are NaN and ok is False. t must be
    finite (``NonFiniteError``).

    >>> paths, ok = interpolate_maps(np.diag([4.0, 4.0, 4.0, 1.0]), [0.5])
    >>> paths.shape, float(paths[0, 0, 0, 0]), bool(ok[0])
    ((1, 1, 4, 4), 2.0, True)
    """
    t = _as_times(t)
    T1 = check_affine(maps if to is None else to)
    T0 = np.broadcast_to(np.eye(4), T1.shape) if to is None else check_affine(maps)
    if T0.shape != T1.shape:
        if len(T0) == 1:
            T0 = np.broadcast_to(T0, T1.shape)
        elif len(T1) == 1:
            T1 = np.broadcast_to(T1, T0.shape)
        else:
            raise LieshapeError(f"cannot pair {len(T0)} maps with {len(T1)} maps")
    return _method(method)(np.ascontiguousarray(T0), np.ascontiguousarray(T1), t)


def element_map_between(P: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """The affine maps (n, 4, 4) taking tetrahedra P onto Q (triangles get their unit-normal fourth vertex)."""
    if P.shape[1] == 3:
        P, Q = triangle_fourth_vertex(P), triangle_fourth_vertex(Q)
    return np.linalg.inv(element_maps(encode(Q))) @ element_maps(encode(P))


def interpolate_elements(P, Q, t, *, method: str = "lie", canonical=None) -> tuple[np.ndarray, np.ndarray]:
    """Tetrahedra (n, 4, 3) or triangles (n, 3, 3): vertices (len(t), n, k, 3) and ok (n,).

    ``lie`` follows eq. 2.4 on the elements (NaN and ok False where the result is not representable, as in
    ``interpolate_maps``); the baselines interpolate the affine map P -> Q from the identity
    and apply it to P.
    """
    P = np.asarray(P, dtype=float)
    Q = np.asarray(Q, dtype=float)
    if P.shape != Q.shape:
        raise LieshapeError(f"source and target elements differ in shape: {P.shape} vs {Q.shape}")
    if method == "lie":
        return _finite(lie_interpolate_elements(P, Q, t, canonical))
    paths, ok = interpolate_maps(element_map_between(P, Q), t, method=method)
    homog = np.concatenate([P, np.ones(P.shape[:2] + (1,))], axis=-1)
    return np.einsum("knij,nvj->knvi", paths, homog)[..., :3], ok
