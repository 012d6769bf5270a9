"""The interpolation and transfer tabs' logic, without the viewer: pairs and keyframe lists of meshes of one
connectivity, a duck-typed deformation transfer, and the marker-based transfer between different meshes.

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


def parse_times(text: str, count: int) -> np.ndarray:
    """Key times from a comma- or space-separated list (empty: 0, 1, ..., count - 1), strictly increasing."""
    from ..io.arrays import check_times

    words = (text or "").replace(",", " ").split()
    if not words:
        return np.arange(float(count))
    try:
        values = [float(w) for w in words]
    except ValueError:
        raise LieshapeError(f"key times: expected numbers, got {text.strip()!r}") from None
    if len(values) != count:
        raise LieshapeError(f"key times: {len(values)} times for {count} keyframes")
    return check_times(values, count)


class KeyframePath:
    """A path t -> vertices through K >= 2 keyframes (K, n, 3) of one connectivity at ``times`` (uneven allowed).

    More than two keys: the C1 ``lie-spline`` (``meshes.spline.MeshSpline``), whatever ``method`` says; two keys:
    ``method``'s path (``meshes.methods.interpolation``) on the keys' time scale, as ``lieshape interpolate``."""

    def __init__(self, keys, F, times=None, method: str = DEFAULT_MESH_INTERPOLATION):
        from ..io.arrays import check_times
        from ..meshes.spline import MeshSpline

        MESH_INTERPOLATION.check(method)
        keys = [np.asarray(V, dtype=float) for V in keys]
        if len(keys) < 2:
            raise LieshapeError(f"an interpolation needs at least two keyframes, got {len(keys)}")
        self.times = np.arange(float(len(keys))) if times is None else check_times(times, len(keys))
        if len(keys) > 2:
            self.method = "lie-spline"
            spline = MeshSpline(keys, F, self.times)
            self.F = spline.F
            self._at = spline.evaluate
        else:
            pair = Interpolator(keys[0], keys[1], F, method)
            self.method, self.F = method, pair.F
            a, b = float(self.times[0]), float(self.times[1])
            self._at = lambda t: pair((t - a) / (b - a))

    def __call__(self, t: float) -> np.ndarray:
        return np.asarray(self._at(float(t)), dtype=float)

    def slider_range(self) -> tuple[float, float, float]:
        """(min, max, step) of a time slider over all keys, half a mean key spacing beyond both ends."""
        t0, t1 = float(self.times[0]), float(self.times[-1])
        margin = 0.5 * (t1 - t0) / (len(self.times) - 1)
        step = float(10.0 ** np.floor(np.log10((t1 - t0) / 100.0)))
        return t0 - margin, t1 + margin, step


class MarkerTransfer:
    """Deformation transfer between different meshes through marker pairs, as ``lieshape transfer --markers``:
    ``read_markers``, ``marker_correspondence`` (thesis Alg. 4) and ``make_transfer(..., correspondence=...)``.
    The correspondence and the transfer object are kept for the last (meshes, markers, method) seen."""

    def __init__(self, weights: str = "biharmonic", neighbours: int = 1):
        self.weights, self.neighbours = weights, neighbours
        self._key: tuple | None = None
        self._obj: Callable | None = None

    def __call__(self, method: str, markers_path, S0, S1, FS, T0, FT) -> np.ndarray:
        from ..transfer import make_transfer, marker_correspondence, read_markers

        p = Path(str(markers_path).strip()).expanduser()
        arrays = [np.ascontiguousarray(a) for a in (S0, FS, T0, FT)]
        stamp = p.stat().st_mtime_ns if p.exists() else None
        key = (method, str(p.resolve()), stamp, *(hash(a.tobytes()) for a in arrays), *(a.shape for a in arrays))
        if key != self._key:
            self._obj = self._key = None
            markers = read_markers(p)
            C = marker_correspondence(
                S0, FS, T0, FT, markers, weights=self.weights, neighbours=self.neighbours, name=str(p)
            )
            self._obj = make_transfer(method, S0, FS, T0, FT, correspondence=C)
            self._key = key
        obj = self._obj
        assert obj is not None
        return run_transfer(lambda *_: obj(S1), S0, S1, FS, T0, FT)


def side_offset(A, B, up: str = "+z", gap: float = 0.1) -> np.ndarray:
    """The translation (3,) that puts mesh A beside mesh B (vertices), before it along the first axis that is not
    the up axis, ``gap`` times the larger bounding-box diagonal apart, centred on B in the other two axes."""
    A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    up_axis = "xyz".index(up.strip()[-1].lower())
    side = 1 if up_axis == 0 else 0
    lo_a, hi_a, lo_b, hi_b = A.min(axis=0), A.max(axis=0), B.min(axis=0), B.max(axis=0)
    diag = max(float(np.linalg.norm(hi_a - lo_a)), float(np.linalg.norm(hi_b - lo_b)), 1e-12)
    offset = 0.5 * (lo_b + hi_b) - 0.5 * (lo_a + hi_a)
    offset[side] = lo_b[side] - hi_a[side] - gap * diag
    return offset
