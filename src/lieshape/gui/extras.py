"""The interpolation and transfer tabs' logic, without the viewer: pairs of meshes of one connectivity and a
duck-typed deformation transfer.

Transfer contract (what the Transfer tab calls)::

    transfer(source_rest, source_pose, source_faces, target_rest, target_faces) -> target_pose   # (n_target, 3)

given either as that callable or as an object with such a ``transfer`` method. With none given the tab uses
``lieshape.transfer``: its factory ``make_transfer(method, source_rest, source_faces, target_rest, target_faces)``
(an object called with each source pose; see :class:`FactoryTransfer`), else a callable named ``transfer``,
``deformation_transfer`` or ``transfer_deformation``. When that module cannot be imported (or holds none of them)
the tab says so and stays disabled.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..errors import LieshapeError
from ..registry import DEFAULT_MESH_INTERPOLATION, MESH_INTERPOLATION, TRANSFER

INTERPOLATION_METHODS = MESH_INTERPOLATION.names  # the Interpolation tab's dropdown
TRANSFER_NAMES = ("transfer", "deformation_transfer", "transfer_deformation")


class FactoryTransfer:
    """The transfer contract over a factory ``make(method, S0, FS, T0, FT)`` that returns a callable on source
    poses (``lieshape.transfer.make_transfer``). The last transfer object is kept, so that further poses of the
    same pair skip the setup. ``methods``: the factory's method names; ``method``: the one used."""

    def __init__(self, make: Callable, methods=("lie",)):
        self.make = make
        self.methods = tuple(methods) or ("lie",)
        self.method = self.methods[0]
        self._key = None
        self._obj = None

    def __call__(self, S0, S1, FS, T0, FT):
        arrays = [np.ascontiguousarray(a) for a in (S0, FS, T0, FT)]
        key = (self.method, *(hash(a.tobytes()) for a in arrays), *(a.shape for a in arrays))
        if key != self._key:
            self._obj, self._key = None, None
            self._obj = self.make(self.method, S0, FS, T0, FT)
            self._key = key
        return self._obj(S1)


def resolve_transfer(obj) -> Callable:
    """The transfer callable of ``obj``: obj itself when callable (and not a module), else its ``transfer``
    method, else (a module) :class:`FactoryTransfer` over its ``make_transfer``, else its first callable of
    ``TRANSFER_NAMES``; LieshapeError when there is none."""
    if callable(obj) and not isinstance(obj, type(importlib)):
        return obj
    if isinstance(obj, type(importlib)) and callable(getattr(obj, "make_transfer", None)):
        return FactoryTransfer(obj.make_transfer, getattr(obj, "METHODS", TRANSFER.subset("lie")))
    for name in TRANSFER_NAMES:
        fn = getattr(obj, name, None)
        if callable(fn) and not isinstance(fn, type(importlib)):
            return fn
    raise LieshapeError(f"{getattr(obj, '__name__', type(obj).__name__)} has no transfer callable")


def find_transfer(obj=None) -> tuple[Callable | None, str]:
    """``(callable, "")`` for the given object, or for ``lieshape.transfer`` when obj is None; ``(None, why)``
    when deformation transfer is not available."""
    if obj is None:
        try:
            obj = importlib.import_module("lieshape.transfer")
        except Exception as exc:  # noqa: BLE001 - any import failure just disables the tab
            return None, f"lieshape.transfer could not be imported ({type(exc).__name__}: {exc})"
    try:
        return resolve_transfer(obj), ""
    except LieshapeError as exc:
        return None, str(exc)


def run_transfer(fn: Callable, S0, S1, FS, T0, FT) -> np.ndarray:
    """Call a transfer callable and check what it returns: (len(T0), 3) finite vertices."""
    S0, S1 = np.asarray(S0, dtype=float), np.asarray(S1, dtype=float)
    if S0.shape != S1.shape:
        raise LieshapeError(f"source pose has {len(S1)} vertices, the source rest mesh {len(S0)}")
    out = fn(S0, S1, np.asarray(FS), np.asarray(T0, dtype=float), np.asarray(FT))
    X = np.asarray(out[0] if isinstance(out, tuple) else out, dtype=float)
    if X.shape != np.shape(T0):
        raise LieshapeError(f"transfer returned shape {X.shape}, expected {np.shape(T0)}")
    if not np.isfinite(X).all():
        raise LieshapeError("transfer returned non-finite vertices")
    return X


def read_pair(path, F, name: str):
    """Vertices of the mesh at ``path``, which must have connectivity F."""
    from ..io.meshes import read_mesh

    V1, F1 = read_mesh(Path(str(path).strip()).expanduser())
    if F1.shape != np.shape(F) or not np.array_equal(F1, F):
        raise LieshapeError(f"{path}: connectivity differs from the {name}'s ({len(F1)} vs {len(F)} elements)")
    return V1


class Interpolator:
    """A path t -> vertices between two meshes of one connectivity (``meshes.methods.interpolation``)."""

    def __init__(self, V0, V1, F, method: str = DEFAULT_MESH_INTERPOLATION):
        from ..meshes.base import check_pair
        from ..meshes.methods import interpolation

        MESH_INTERPOLATION.check(method)
        V0, V1, self.F = check_pair(V0, V1, F)
        self.method = method
        self.path = interpolation(V0, V1, self.F, method=method)

    def __call__(self, t: float) -> np.ndarray:
        return np.asarray(self.path(float(t)), dtype=float)
