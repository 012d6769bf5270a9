"""The README's picture of the extension, rendered headless with bpy (Workbench): the bundled bar and its
540-degree twist as two shape keys, the Lie in-betweens the extension baked between them (lie-winding, t = 0 ..
1.25: the last one extrapolated), each shown on a copy of the object with its key at value 1.

    .venv-blender/bin/python blender/render_readme.py docs/images/blender_inbetween.png
"""

from __future__ import annotations

import sys
from pathlib import Path

import bpy
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import lieshape_blender  # noqa: E402
from lieshape_blender import core  # noqa: E402

from lieshape import shapes  # noqa: E402

TIMES = (0.0, 0.25, 0.5, 0.75, 1.0, 1.25)


def main(out: str) -> None:
    lieshape_blender.register()
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    V, F = shapes.bar(segments=(80, 6, 6))
    mesh = bpy.data.meshes.new("bar")
    mesh.from_pydata(V.tolist(), [], F.tolist())
    mesh.shade_smooth()
    obj = bpy.data.objects.new("bar", mesh)
    scene.collection.objects.link(obj)
    core.set_shape_key(obj, "twisted", shapes.twist(V, 3 * np.pi))
    names = core.bake_inbetweens(obj, None, "twisted", count=6, start=0.0, end=1.25)
    for k, name in enumerate(names):
        copy = obj.copy()
        copy.data = obj.data.copy()
        copy.location = (1.1 * k, 0.0, 0.0)
        copy.data.shape_keys.key_blocks[name].value = 1.0
        copy.color = (0.85, 0.55, 0.25, 1.0) if TIMES[k] <= 1.0 else (0.35, 0.6, 0.85, 1.0)
        scene.collection.objects.link(copy)
    bpy.data.objects.remove(obj)
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    cam.data.type = "ORTHO"
    cam.data.ortho_scale = 7.4
    cam.location = (2.75, -12.0, 2.0 + 12.0 * np.tan(np.radians(10.0)))
    cam.rotation_euler = (np.radians(80.0), 0.0, 0.0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    scene.render.engine = "BLENDER_WORKBENCH"
    shading = scene.display.shading
    shading.light, shading.color_type = "STUDIO", "OBJECT"
    shading.show_cavity, shading.cavity_type = True, "WORLD"
    shading.show_shadows = False
    scene.render.resolution_x, scene.render.resolution_y = 1050, 750
    scene.world = bpy.data.worlds.new("white")
    scene.world.color = (1.0, 1.0, 1.0)
    scene.view_settings.view_transform = "Standard"  # white stays white (AgX greys it)
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode, scene.render.image_settings.compression = "RGB", 100
    scene.render.filepath = str(Path(out).resolve())
    bpy.ops.render.render(write_still=True)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "blender_inbetween.png")
