"""Benchmarks behind ``lieshape bench NAME``; each returns a flat dict of figures with units in the keys.

``BENCHMARKS`` maps each name to its module and function; a benchmark's module (and numba, meshes, ...) is
imported only when it runs, so listing the names costs nothing at CLI start-up. Every benchmark's figures start
with the machine they were measured on (:func:`machine`): the CPU model, the cores this process may use and the
thread count of the ``*_threads_*`` figures (figures from different CPUs are not comparable; ratios measured in one
run are), and end with the process's peak memory (``peak_rss_mb``).

Threads: every figure is timed with one thread (BLAS and numba's prange limited around the whole run), so that it
compares with the single-threaded peers (libigl's ARAP, the scipy loops); the per-frame figures of the parallel
paths (deform update, interpolation frame, transfer per pose) are timed a second time with ``threads`` threads
(default: every core this process may use; ``lieshape bench NAME --threads N``), interleaved with the 1-thread runs,
as ``*_threads_ms`` next to the 1-thread ``*_ms`` and the peer's time from the same run.
"""

from __future__ import annotations

import os
import platform
from importlib import import_module
from pathlib import Path

BENCHMARKS = {
    "affine": ("affine", "bench_affine"),
    "bbw": ("bbw", "bench_bbw"),
    "deform": ("deform", "bench_deform"),
    "gui": ("gui", "bench_gui"),
    "interpolate": ("interpolate", "bench_interpolate"),
    "interpolate-accuracy": ("interpolate_accuracy", "bench_interpolate_accuracy"),
    "interpolate-keys": ("interpolate_keys", "bench_interpolate_keys"),
    "scale": ("scale", "bench_scale"),
    "transfer": ("transfer", "bench_transfer"),
}


def benchmark(name: str):
    """The benchmark function called ``name``: its figures after :func:`machine`'s."""
    module, function = BENCHMARKS[name]
    run = getattr(import_module(f"{__name__}.{module}"), function)

    def with_machine(*args, threads: int | None = None, **kwargs) -> dict:
        from inspect import signature

        from .affine import _single_thread

        header = machine(threads)
        if "threads" in signature(run).parameters:
            kwargs["threads"] = header["threads"]
        with _single_thread():  # every figure but the *_threads_* ones
            figures = run(*args, **kwargs)
        return {**header, **figures, "peak_rss_mb": peak_rss_mb()}

    return with_machine


def peak_rss_mb() -> float:
    """The process's peak resident memory so far in MB (``getrusage``; 0.0 where it is not available)."""
    try:
        import resource
    except ImportError:  # pragma: no cover - not on Windows
        return 0.0
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return rss / 1e6 if platform.system() == "Darwin" else rss / 1e3  # bytes on macOS, kB on Linux


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo``'s on Linux), else what ``platform`` says."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


def cores() -> int:
    """The cores this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def machine(threads: int | None = None) -> dict:
    """``cpu``, ``cores`` (those this process may run on), ``threads``: the thread count of the ``*_threads_*``
    figures (``threads``, default ``cores``; every other figure is timed with one); ``blas_threads_default``: what
    BLAS would use without a limit."""
    n = cores()
    try:
        from threadpoolctl import threadpool_info

        blas = max((int(p.get("num_threads", 1)) for p in threadpool_info()), default=1)
    except ImportError:  # pragma: no cover
        blas = 1
    return {"cpu": cpu_model(), "cores": n, "threads": threads or n, "blas_threads_default": blas}
