"""The Khronos glTF validator (tests/gltf_validate.mjs, node and ``npm ci``): every .glb a test writes must pass it
(tests/conftest.py). Without node or the package the tests that need it fail, never skip."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]  # the repository
SCRIPT = ROOT / "tests" / "gltf_validate.mjs"


def validate(*paths) -> list[dict]:
    """Run the Khronos validator on ``paths``; fail the test on any error. Returns the per-file summaries."""
    node = shutil.which("node")
    if node is None:
        pytest.fail("node is not installed: the glTF tests need node >= 18 and `npm ci` in the repository root")
    if not (ROOT / "node_modules" / "gltf-validator" / "package.json").is_file():
        pytest.fail(f"node_modules/gltf-validator is missing: run `npm ci` in {ROOT} (or `make test`)")
    proc = _run_validator(node, paths)
    reports = [json.loads(line) for line in proc.stdout.splitlines() if line.strip()]
    assert len(reports) == len(paths), proc.stdout + proc.stderr
    for r in reports:
        assert r["numErrors"] == 0, r
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return reports


def _run_validator(node, paths):
    return subprocess.run(
        [node, str(SCRIPT), *map(str, paths)], capture_output=True, text=True, timeout=120, cwd=ROOT, check=False
    )
