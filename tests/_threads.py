"""Running a parallel kernel at 1 and at several threads: the results must be the same bits."""

from __future__ import annotations

import contextlib

import pytest


@contextlib.contextmanager
def numba_threads(n: int):
    """numba's prange run with n threads inside the block."""
    import numba

    before = numba.get_num_threads()
    numba.set_num_threads(n)
    try:
        yield
    finally:
        numba.set_num_threads(before)


def same_bits_at_1_and_more_threads(fn):
    """fn() at 1 thread and at every thread count numba may use (skipped where that is 1): each result (an array
    or a tuple of arrays) identical to the 1-thread one."""
    import numba
    import numpy as np

    most = numba.config.NUMBA_NUM_THREADS
    if most < 2:
        pytest.skip("numba runs one thread here")
    with numba_threads(1):
        one = fn()
    for n in range(2, most + 1):
        with numba_threads(n):
            many = fn()
        ones, manys = (x if isinstance(x, tuple) else (x,) for x in (one, many))
        for a, b in zip(ones, manys, strict=True):
            np.testing.assert_array_equal(np.asarray(a), np.asarray(b))
