"""The parallel kernels' launches: a forked child can still launch them, concurrent Python threads do not abort."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import pytest

SCRIPT = textwrap.dedent(
    """
    import multiprocessing as mp, threading
    import numpy as np
    from lieshape import shapes
    from lieshape.meshes.interpolate import MeshInterpolation
    V, F = shapes.bar(segments=(20, 4, 4))
    path = MeshInterpolation(V, shapes.twist(V, 2.0), F)
    X = path(0.5)  # a parallel launch in the parent

    def frame(t):
        return path(t).tolist()

    if "fork" in mp.get_all_start_methods():
        with mp.get_context("fork").Pool(2) as pool:
            assert np.array_equal(np.array(pool.map(frame, [0.5, 0.5])[0]), X)
    threads = [threading.Thread(target=lambda: [path(0.3) for _ in range(20)]) for _ in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    print("ok")
    """
)


@pytest.mark.skipif(sys.platform == "win32", reason="no fork")
def test_fork_after_a_parallel_launch_and_concurrent_threads():
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_THREADING_LAYER"}
    done = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=180, env=env)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stderr[-2000:]
