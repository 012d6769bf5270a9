"""Suite-wide checks: every .glb file a test writes passes the Khronos glTF validator (no errors); tests marked
``data`` find the real meshes they need (``@pytest.mark.data("survey/bar.off")``, paths under ``io.data.data_dir()``):
missing data skips the test, and fails it under CI (``CI`` set), where ../shared/data is always laid out."""

from __future__ import annotations

import os

import pytest


def pytest_runtest_setup(item):
    from lieshape.io.data import data_dir

    for mark in item.iter_markers("data"):
        missing = [data_dir() / p for p in mark.args or (".",) if not (data_dir() / p).exists()]
        if missing:
            what = f"test data not found: {', '.join(map(str, missing))} (set LIESHAPE_DATA)"
            if os.environ.get("CI"):
                pytest.fail(what + "; CI must have ../shared/data", pytrace=False)
            pytest.skip(what)


@pytest.fixture(autouse=True, scope="session")
def one_numba_thread_per_worker():
    """Under pytest-xdist every worker runs numba's parallel kernels with one thread (the workers already use
    every core; more threads than cores make each parallel loop wait for descheduled threads). The tests of the
    parallel paths set their thread counts themselves (``_threads``)."""
    if os.environ.get("PYTEST_XDIST_WORKER"):
        import numba

        numba.set_num_threads(1)
    yield


@pytest.fixture(autouse=True)
def every_glb_is_valid(request):
    """After each test that uses tmp_path: validate every .glb left under it (errors fail the test at teardown)."""
    tmp_path = request.getfixturevalue("tmp_path") if "tmp_path" in request.fixturenames else None
    yield
    written = sorted(p for p in tmp_path.rglob("*.glb") if p.is_file()) if tmp_path is not None else []
    if written:
        from _gltf import validate

        validate(*written)


@pytest.fixture
def twisted_bar(tmp_path):
    """A bar (20 x 3 x 3 segments) and the bar twisted by pi, as ``tmp_path / "a.obj"`` and ``"b.obj"``: the two
    endpoints of the command-line interpolation tests. Returns (tmp_path, V, F)."""
    import numpy as np

    from lieshape import shapes
    from lieshape.io.meshes import write_mesh

    V, F = shapes.bar(segments=(20, 3, 3))
    write_mesh(tmp_path / "a.obj", V, F)
    write_mesh(tmp_path / "b.obj", shapes.twist(V, np.pi), F)
    return tmp_path, V, F
