"""The extension's manifest passes Blender's own validator (``blender_ext.py validate``, shipped in the bpy wheel)
and names lieshape's version."""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import bpy

EXTENSION = Path(__file__).resolve().parents[1] / "lieshape_blender"


def test_blenders_validator_accepts_the_manifest():
    cli = Path(bpy.utils.system_resource("SCRIPTS")) / "addons_core" / "bl_pkg" / "cli" / "blender_ext.py"
    out = subprocess.run([sys.executable, str(cli), "validate", str(EXTENSION)], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "Success" in out.stdout


def test_the_manifest_names_lieshapes_version():
    import lieshape

    manifest = tomllib.loads((EXTENSION / "blender_manifest.toml").read_text())
    assert manifest["version"] == lieshape.__version__
    assert manifest["blender_version_min"] == "4.2.0" and manifest["type"] == "add-on"
