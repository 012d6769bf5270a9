"""``groups.kernel_cache.guard``: numba's on-disk cache follows edits of the helpers a kernel inlines from another
module, which ``cache=True`` alone does not see."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np

import lieshape
from lieshape.groups import kernel_cache, kernels

HELPERS = """
import numpy as np
from numba import njit

from lieshape.groups.kernel_cache import guard

_COEFFICIENTS = np.array([{value}])


@njit(cache=True)
def helper(x):
    return x * _COEFFICIENTS[0] + {offset}


guard(__name__)
"""

KERNEL = """
import os

from numba import njit

from lieshape.groups.kernel_cache import guard

from .helpers import helper


@njit(cache=True)
def kernel(x):
    return helper(x) + 1.0


if os.environ.get("GUARD") != "0":
    guard(__name__)
"""


def _package(root: Path, value: float, offset: float) -> None:
    pkg = root / "kpkg"
    pkg.mkdir(exist_ok=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "helpers.py").write_text(textwrap.dedent(HELPERS.format(value=value, offset=offset)))
    if not (pkg / "kernel.py").exists():  # written once: numba itself notices when kernel.py changes
        (pkg / "kernel.py").write_text(textwrap.dedent(KERNEL))


def _run(root: Path, guard: bool = True) -> float:
    src = str(Path(lieshape.__file__).parents[1])
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(root), src]), GUARD="1" if guard else "0")
    env.pop("NUMBA_CACHE_DIR", None)
    env.pop("NUMBA_DISABLE_JIT", None)
    code = "from kpkg.kernel import kernel; print(repr(kernel(2.0)))"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return float(out.stdout.strip())


def test_editing_a_helper_invalidates_the_callers_cache(tmp_path):
    _package(tmp_path, 1.0, 0.0)
    assert _run(tmp_path, guard=False) == 3.0
    assert sorted((tmp_path / "kpkg" / "__pycache__").glob("kernel.*.nb?"))  # the kernel's machine code on disk
    _package(tmp_path, 1.0, 5.0)  # edit the helper's source
    # the failure the guard exists for: numba checks only kernel.py, so it keeps the old helper's code
    assert _run(tmp_path, guard=False) == 3.0
    assert _run(tmp_path) == 8.0
    _package(tmp_path, 4.0, 5.0)  # edit a constant the helper freezes
    assert _run(tmp_path) == 14.0


def test_every_kernel_module_depends_on_the_group_kernels():
    from lieshape.affine import fast
    from lieshape.deform import _fast_update
    from lieshape.meshes import _winding_kernel, fast_frames

    shear = {"lieshape.groups.shear_kernels"}  # G_A's helpers: every kernel but the winding kernel's composes shears
    for module in (fast, _fast_update, _winding_kernel, fast_frames):
        names = [m.__name__ for m in kernel_cache.dependencies(module)]
        expected = {module.__name__, "lieshape.groups.kernels"} | (set() if module is _winding_kernel else shear)
        if module is _fast_update:  # it calls fast_frames' CSR row kernel (a numba function among its globals)
            expected.add("lieshape.meshes.fast_frames")
        assert names == sorted(expected)
        if not os.environ.get("NUMBA_CACHE_DIR"):
            assert kernel_cache.cache_dir(module) == Path(module.__file__).parent / "__pycache__"


def test_fingerprint_covers_frozen_constants(monkeypatch):
    from lieshape.meshes import fast_frames

    before = kernel_cache.fingerprint(fast_frames)
    assert kernel_cache.fingerprint(fast_frames) == before
    monkeypatch.setattr(kernels, "_SA", np.array(kernels._SA) * (1 + 1e-16 * 4))
    assert kernel_cache.fingerprint(fast_frames) != before
