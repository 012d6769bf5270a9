"""Lieshape for Blender: Lie-group in-betweens of shape keys, deformation transfer between objects' shape keys, and
posing a mesh with handles driven by Empties (Bansal, *3D Shape Deformations: A Lie Group Based Approach*, ch. 3-5).

The operators sit in the 3D Viewport's sidebar (N), tab "Lieshape", and in F3 search ("Lieshape: ..."). Their work
is in ``core`` (plain functions of Blender objects and numpy arrays); this module holds only the UI: the settings
(``scene.lieshape``), the operators, the panel and the depsgraph handler that re-poses bound objects.
"""

from __future__ import annotations

from . import handles, operators, settings

_MODULES = (settings, operators, handles)


def register() -> None:
    for module in _MODULES:
        module.register()


def unregister() -> None:
    for module in reversed(_MODULES):
        module.unregister()
