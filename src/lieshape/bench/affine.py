"""``lieshape bench affine``: Lie-method interpolations per second vs a per-map scipy expm/logm loop (Alexa)."""

from __future__ import annotations

import contextlib
import time

import numpy as np

from ..affine.sampling import random_affine_maps


@contextlib.contextmanager
def _threads(n: int):
    """The code inside runs with n threads: BLAS (threadpoolctl) and numba's prange."""
    import numba

    before = numba.get_num_threads()
    numba.set_num_threads(max(1, min(n, numba.config.NUMBA_NUM_THREADS)))
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover
        limits: contextlib.AbstractContextManager = contextlib.nullcontext()
    else:
        limits = threadpool_limits(n)
    try:
        with limits:
            yield
    finally:
        numba.set_num_threads(before)


def _single_thread():
    return _threads(1)


def _best_of(fn, repeats: int) -> float:
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _best_at(fn, repeats: int, threads: int) -> tuple[float, float]:
    """Best of ``repeats`` runs of fn at 1 thread and at ``threads``, interleaved (one run of each per round, so
    a change in the machine's load hits both alike); (seconds at 1, seconds at ``threads``)."""
    one = many = np.inf
    for _ in range(repeats):
        with _threads(1):
            one = min(one, _best_of(fn, 1))
        with _threads(threads):
            many = min(many, _best_of(fn, 1))
    return one, many


def bench_affine(n: int | None = None) -> dict:
    """Time lie interpolation (decompose, log, scale, exp, compose; one t) of n random maps, one core."""
    from scipy.linalg import expm, logm

    from ..affine import fast
    from ..affine.lie import lie_from_identity

    n = n or 1_000_000
    rng = np.random.default_rng(0)
    T = random_affine_maps(rng, n)
    t = np.array([0.5])
    figures: dict = {"maps": n}
    with _single_thread():
        chunk = 1 << 13
        m = min(n, 200_000)  # the numpy path is timed on a subset and reported per map

        def numpy_run():
            for s in range(0, m, chunk):
                lie_from_identity(T[s : min(s + chunk, m)], t)

        fast.lie_from_identity_fast(T[:10], t)  # compile / load the cache
        sec = _best_of(lambda: fast.lie_from_identity_fast(T, t), 3)
        figures["lie_fast_maps_per_s"] = n / sec
        figures["lie_fast_seconds"] = sec
        figures["lie_numpy_maps_per_s"] = m / _best_of(numpy_run, 2)
        sub = T[:300]
        t0 = time.perf_counter()
        for M in sub:
            expm(0.5 * np.real(logm(M)))
        scipy_sec = time.perf_counter() - t0
        figures["scipy_loop_maps_per_s"] = len(sub) / scipy_sec
        figures["scipy_loop_subset"] = len(sub)
    best = figures.get("lie_fast_maps_per_s", figures["lie_numpy_maps_per_s"])
    figures["lie_maps_per_s"] = best
    figures["speedup_vs_scipy_loop"] = best / figures["scipy_loop_maps_per_s"]
    return figures
