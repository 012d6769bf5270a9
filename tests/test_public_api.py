"""The public API: what every package's ``__all__`` names exists, the top level loads its names on first use (so
``import lieshape`` stays cheap), and the README's Python examples run as written."""

from __future__ import annotations

import importlib
import re
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGES = ["lieshape", "lieshape.affine", "lieshape.deform", "lieshape.elements", "lieshape.groups", "lieshape.io",
            "lieshape.linalg", "lieshape.meshes", "lieshape.render", "lieshape.shapes", "lieshape.transfer",
            "lieshape.gui"]  # fmt: skip
README = Path(__file__).resolve().parents[1] / "README.md"


@pytest.mark.parametrize("name", PACKAGES)
def test_every_exported_name_exists(name):
    module = importlib.import_module(name)
    assert module.__all__, name
    missing = [n for n in module.__all__ if not hasattr(module, n)]
    assert not missing, (name, missing)
    assert len(set(module.__all__)) == len(module.__all__)


def test_the_top_level_imports_nothing_heavy_until_asked():
    code = (
        "import sys, lieshape\n"
        "heavy = [m for m in ('numba', 'scipy', 'lieshape.meshes', 'trimesh') if m in sys.modules]\n"
        "assert not heavy, heavy\n"
        "assert lieshape.interpolation is lieshape.meshes.interpolation\n"
        "assert 'numba' in sys.modules\n"
        "try:\n    lieshape.nope\nexcept AttributeError as e:\n    assert 'nope' in str(e)\n"
        "else:\n    raise SystemExit(1)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr


def test_the_readme_python_examples_run(tmp_path):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
    assert len(blocks) >= 2
    for code in blocks:
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, check=False)
        assert proc.returncode == 0, code + proc.stderr[-2000:]
