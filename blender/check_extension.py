"""Install a built extension .zip into a fresh Blender user folder (bpy) and run its in-between operator with the
bundled lieshape: the checkout's editable lieshape is hidden, so ``import lieshape`` must find the zip's wheel; and
Blender's own USD bindings (``pxr`` inside bpy, first on the path as in the Blender application) write the USD cache,
since the zip leaves usd-core out.

    BLENDER_USER_RESOURCES=$(mktemp -d) python blender/check_extension.py dist/blender/lieshape-0.1.0-linux-x64.zip
"""

from __future__ import annotations

import glob
import os
import sys

# hide the checkout's lieshape (the editable install's finder and path): the zip's wheel must supply it
sys.meta_path[:] = [f for f in sys.meta_path if "editable" not in type(f).__module__]
SRC = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "src")
sys.path[:] = [p for p in sys.path if os.path.abspath(p or ".") != SRC]
sys.modules.pop("lieshape", None)
sys.path.insert(
    0, glob.glob(os.path.join(sys.prefix, "lib/python3.11/site-packages/bpy/*/python/lib/python3.11/site-packages"))[0]
)

import bpy  # noqa: E402
import numpy as np  # noqa: E402

assert "BLENDER_USER_RESOURCES" in os.environ, "set BLENDER_USER_RESOURCES to an empty folder"
result = bpy.ops.extensions.package_install_files(filepath=sys.argv[1], repo="user_default", enable_on_install=True)
assert result == {"FINISHED"}, result
assert "bl_ext.user_default.lieshape" in bpy.context.preferences.addons.keys()
import lieshape  # noqa: E402

where = os.path.realpath(lieshape.__file__)
assert where.startswith(os.path.realpath(os.environ["BLENDER_USER_RESOURCES"])), where
from lieshape import shapes  # noqa: E402

for o in list(bpy.data.objects):  # the startup scene, emptied (a factory reset would disable the add-on)
    bpy.data.objects.remove(o)
V, F = shapes.bar(segments=(8, 2, 2))
mesh = bpy.data.meshes.new("bar")
mesh.from_pydata(V.tolist(), [], F.tolist())
obj = bpy.data.objects.new("bar", mesh)
bpy.context.scene.collection.objects.link(obj)
bpy.context.view_layer.objects.active = obj
obj.shape_key_add(name="Basis")
obj.shape_key_add(name="twisted").data.foreach_set("co", shapes.twist(V, np.pi).astype(np.float32).ravel())
s = bpy.context.scene.lieshape
s.key_to, s.count = "twisted", 3
assert bpy.ops.lieshape.inbetween() == {"FINISHED"}
mid = np.array([d.co for d in obj.data.shape_keys.key_blocks["lie 0.500"].data])
err = np.abs(mid - shapes.twist(V, np.pi / 2)).max() / np.linalg.norm(np.ptp(V, axis=0))
assert err < 0.005, err
s.output, s.usd_path = "USD", os.path.join(os.environ["BLENDER_USER_RESOURCES"], "bar.usdc")
assert bpy.ops.lieshape.inbetween() == {"FINISHED"}
import pxr  # noqa: E402

from lieshape.io.usd import read_usd  # noqa: E402

assert "bpy" in pxr.__file__, pxr.__file__  # Blender's USD, not usd-core
back = read_usd(s.usd_path)
assert len(back.frames) == 3 and np.abs(back.frames[1] - mid).max() < 1e-5
print(
    f"installed and ran: lieshape from {where}; in-between at t = 0.5 within {err:.1e} of the diagonal; "
    f"USD cache written with Blender's pxr"
)
