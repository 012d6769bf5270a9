"""Benchmarks behind ``lieshape bench NAME``; each returns a flat dict of figures with units in the keys.

``BENCHMARKS`` maps each name to its module and function; a benchmark's module (and numba, meshes, ...) is
imported only when it runs, so listing the names costs nothing at CLI start-up.
"""

from __future__ import annotations

from importlib import import_module

BENCHMARKS = {
    "affine": ("affine", "bench_affine"),
    "deform": ("deform", "bench_deform"),
    "interpolate": ("interpolate", "bench_interpolate"),
    "interpolate-accuracy": ("interpolate_accuracy", "bench_interpolate_accuracy"),
    "interpolate-keys": ("interpolate_keys", "bench_interpolate_keys"),
    "transfer": ("transfer", "bench_transfer"),
}


def benchmark(name: str):
    """The benchmark function called ``name``."""
    module, function = BENCHMARKS[name]
    return getattr(import_module(f"{__name__}.{module}"), function)
