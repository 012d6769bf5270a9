"""Suite-wide checks: every .glb file a test writes passes the Khronos glTF validator (no errors)."""

from __future__ import annotations

import pytest


@pytest.fixture(autouse=True)
def every_glb_is_valid(request):
    """After each test that uses tmp_path: validate every .glb left under it (errors fail the test at teardown)."""
    tmp_path = request.getfixturevalue("tmp_path") if "tmp_path" in request.fixturenames else None
    yield
    written = sorted(tmp_path.rglob("*.glb")) if tmp_path is not None else []
    if written:
        from test_gltf import validate

        validate(*written)
