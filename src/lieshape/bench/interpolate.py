"""``lieshape bench interpolate``: per-frame cost of Lie mesh interpolation with Poisson reconstruction, one core.

Two cases, each skipped (and said so in the figures) when its data is missing:

- ``armadillo``: ``meshes/armadillo-86k.obj`` (43k vertices, 86k faces), centred, twisted by pi/2 about its longest
  axis (``shapes.twist``), interpolated at t = 0.5; the truth there is the twist by pi/4.
- ``horse``: Sumner's gallop frames ``0001`` and ``0003`` (8.4k vertices, 17k faces) at t = 0.5; frame ``0002``
  is the in-between for reference (a real motion, not a geodesic: the error is the method's, not the kernel's).

Data directory: ``LIESHAPE_DATA`` if set, else ``shared/data`` beside the project root, else /work/shared/data.

Figures per case (prefix ``armadillo_`` / ``horse_``; ``*_winding_*`` for ``lie-winding``, the CLI's default:
its setup, frame, kernel and error): the setup of ``MeshInterpolation`` (total, and its parts:
ordering, encoding both meshes + log, the Poisson operators + factorisation) and the extra setup of ``FastFrames``;
the per-frame time of the numpy path (``MeshInterpolation.__call__``: ``tangent.at``, ``decode``, the
reconstructor) and of the fused path (``FastFrames``: kernel corners, ``R_free @ P``, the factored solve,
placement; also at ``threads`` threads, ``frame_threads_ms``),
plus the fused corners fed to the unmodified reconstructor; the agreement of the two paths and the error against
the truth, both relative to the mesh's bounding-box diagonal. Times are the best of ``n`` frames (default 10).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..io.data import data_dir
from ..io.meshes import read_mesh
from .affine import _best_at, _best_of, _single_thread


def _diag(V: np.ndarray) -> float:
    return float(np.linalg.norm(V.max(axis=0) - V.min(axis=0)))


def _armadillo(root: Path):
    from ..shapes import twist

    path = root / "meshes" / "armadillo-86k.obj"
    if not path.is_file():
        return None, f"missing {path}"
    V, F = read_mesh(path)
    V = V - V.mean(axis=0)
    axis = "xyz"[int(np.argmax(V.max(axis=0) - V.min(axis=0)))]
    return (V, twist(V, np.pi / 2, axis=axis), F, twist(V, np.pi / 4, axis=axis)), None


def _horse(root: Path):
    folder = root / "sumner" / "horse-gallop"
    paths = [folder / f"000{k}.obj" for k in (1, 2, 3)]
    missing = [str(p) for p in paths if not p.is_file()]
    if missing:
        return None, "missing " + ", ".join(missing)
    (V0, F), (Vmid, _), (V1, F1) = (read_mesh(p) for p in paths)
    if not np.array_equal(F, F1):
        return None, "frames 0001 and 0003 differ in connectivity"
    return (V0, V1, F, Vmid), None


def _time_setup(V0, V1, F, repeats: int) -> dict:
    """MeshInterpolation's setup, total and by part (the same calls __init__ makes)."""
    from ..meshes.encoding import mesh_log
    from ..meshes.interpolate import MeshInterpolation
    from ..meshes.ordering import least_stretch_ordering
    from ..meshes.reconstruct import make_reconstructor

    out = {"setup_s": _best_of(lambda: MeshInterpolation(V0, V1, F), repeats)}
    Fp = least_stretch_ordering(V0, V1, F)
    out["setup_ordering_s"] = _best_of(lambda: least_stretch_ordering(V0, V1, F), repeats)
    out["setup_encode_log_s"] = _best_of(lambda: mesh_log(V0, V1, Fp), repeats)
    out["setup_poisson_factor_s"] = _best_of(lambda: make_reconstructor("poisson", V0, Fp), repeats)
    return out


def _time_frames(interp, t: float, n: int, threads: int) -> dict:
    """Per-frame times (ms) of the numpy path and of FastFrames, by piece."""
    from ..elements import decode
    from ..meshes import fast_frames
    from ..meshes.base import reconstruct_at

    def numpy_frame():  # the numpy reference path (MeshInterpolation itself now runs FastFrames)
        return reconstruct_at(interp.tangent, interp.reconstructor, t, interp.canonical, interp.weights)

    tangent, rec, weights = interp.tangent, interp.reconstructor, interp.weights
    out = {}
    ms = 1e3
    elements = tangent.at(t)
    corners = decode(elements)
    out["numpy_frame_ms"] = ms * _best_of(numpy_frame, n)
    out["numpy_at_ms"] = ms * _best_of(lambda: tangent.at(t), n)
    out["numpy_decode_ms"] = ms * _best_of(lambda: decode(elements), n)
    out["reconstruct_ms"] = ms * _best_of(lambda: rec(corners, translation_weights=weights), n)

    t0 = time.perf_counter()
    frames = fast_frames.FastFrames.of(interp)
    out["fast_setup_s"] = time.perf_counter() - t0
    buf = np.empty_like(corners)
    P = buf.reshape(-1, 3)
    fast_frames.corners_at(frames._base, frames._D, t, out=buf)
    one, many = _best_at(lambda: frames(t), n, threads)
    out["frame_ms"], out["frame_threads_ms"] = ms * one, ms * many
    out["corners_ms"] = ms * _best_of(lambda: fast_frames.corners_at(frames._base, frames._D, t, out=buf), n)
    b = np.empty((len(rec.free), 3))
    out["rhs_ms"] = ms * _best_of(lambda: fast_frames.csr_rows(*frames._solve._R, P, b), n)
    out["solve_ms"] = ms * _best_of(lambda: rec.solve_free(b), n)
    out["gather_scatter_place_ms"] = max(out["frame_ms"] - out["corners_ms"] - out["rhs_ms"] - out["solve_ms"], 0.0)
    out["kernel_then_reconstruct_ms"] = ms * _best_of(
        lambda: rec(fast_frames.corners_at(frames._base, frames._D, t), translation_weights=weights), n
    )
    out["speedup"] = out["numpy_frame_ms"] / out["frame_ms"]

    reference = numpy_frame()
    size = _diag(reference)
    out["max_dev_vs_numpy"] = float(np.abs(frames(t) - reference).max() / size)
    out["corners_max_dev_vs_numpy"] = float(np.abs(frames.corners(t) - corners).max() / size)
    return out, reference, size


def bench_interpolate(n: int | None = None, threads: int = 1) -> dict:
    """Setup and per-frame time of Lie interpolation + Poisson reconstruction at 86k and 17k faces, one core."""
    from ..meshes import fast_frames
    from ..meshes.interpolate import MeshInterpolation

    n = n or 10
    root = data_dir()
    kernel = "numba"
    figures: dict = {"data_dir": str(root), "frames_timed": n, "kernel": kernel}
    t0 = time.perf_counter()
    fast_frames.corners_at(*_tiny_case(), 0.5)  # compile / load numba's cache
    figures["kernel_load_s"] = time.perf_counter() - t0
    with _single_thread():
        for name, loader in (("armadillo", _armadillo), ("horse", _horse)):
            case, why = loader(root)
            if case is None:
                figures[f"{name}_skipped"] = why
                continue
            V0, V1, F, truth = case
            figures[f"{name}_vertices"] = len(V0)
            figures[f"{name}_faces"] = len(F)
            for key, value in _time_setup(V0, V1, F, repeats=2).items():
                figures[f"{name}_{key}"] = value
            interp = MeshInterpolation(V0, V1, F)
            frame, reference, size = _time_frames(interp, 0.5, n, threads)
            for key, value in frame.items():
                figures[f"{name}_{key}"] = value
            figures[f"{name}_error_vs_truth"] = float(np.abs(reference - truth).max() / size)
            for key, value in _time_winding(V0, V1, F, truth, n, threads).items():
                figures[f"{name}_winding_{key}"] = value
    return figures


def _time_winding(V0, V1, F, truth, n: int, threads: int) -> dict:
    """``lie-winding`` (the CLI's default): setup, per-frame time (fused kernel + FastPoisson), the kernel alone,
    and the error against the truth at t = 0.5."""
    from ..meshes.winding import WindingInterpolation

    t0 = time.perf_counter()
    path = WindingInterpolation(V0, V1, F)
    out = {"setup_s": time.perf_counter() - t0}
    path(0.5)  # numba cache load
    one, many = _best_at(lambda: path(0.5), n, threads)
    out["frame_ms"], out["frame_threads_ms"] = 1e3 * one, 1e3 * many
    out["corners_ms"] = 1e3 * _best_of(lambda: path.corners(0.5), n)
    X = path(0.5)
    out["error_vs_truth"] = float(np.abs(X - truth).max() / _diag(X))
    return out


def _tiny_case():
    """One element and a tangent, to load the kernel before timing."""
    from ..meshes.encoding import encode_mesh

    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    return encode_mesh(V, np.array([[0, 1, 2]])), np.zeros((1, 9))
