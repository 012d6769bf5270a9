"""Headless tests of the Blender extension: ``import bpy`` (bpy 5.0.1 from PyPI, in .venv-blender; ``make
test-blender``), the extension registered once, every test on an empty scene."""

from __future__ import annotations

import bpy  # no skip: this folder runs only in the bpy environment, and a missing bpy must fail loudly
import lieshape_blender  # blender/ is on the path (pytest.ini)
import pytest


@pytest.fixture(scope="session", autouse=True)
def extension():
    lieshape_blender.register()
    yield lieshape_blender
    lieshape_blender.unregister()


@pytest.fixture(autouse=True)
def empty_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    yield bpy.context.scene
