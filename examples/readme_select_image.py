"""Make the README's picture of the app's selection tools again: ``docs/images/gui_select.png``, the default bar in
headless Chromium (the helpers and launch flags of readme_images.py), one panel per tool (brush, box, lasso,
plane, mirror, pivot), each the page after the tool was used through the Deform tab's own code.

Run: PYTHONPATH=src .venv/bin/python examples/readme_select_image.py [--out docs/images]
"""

from __future__ import annotations

import argparse
import io
import sys
from pathlib import Path

import numpy as np
from readme_images import ROOT, TIMEOUT, _settle, app_page, save_png, say

from lieshape.gui.headless import free_port


def selection_image(out: Path, width: int = 1280, height: int = 800) -> Path:
    """One panel per selection tool, each cropped to the mesh: the page after the tool, run as the Deform tab runs
    it for a click, a box, a lasso (the page's camera), a plane, a mirror and a placed pivot."""
    from PIL import Image, ImageDraw

    from lieshape.cli.gui import default_mesh
    from lieshape.gui.app import GuiApp
    from lieshape.gui.regions import plane_side
    from lieshape.gui.screen import Camera

    V, F, name = default_mesh()
    app = GuiApp(V, F, name=name, port=free_port(), transfer=None)
    deform, s = app.deform_tab, app.session
    C = V[F].mean(axis=1)
    lo, hi = V.min(axis=0), V.max(axis=0)
    panels: list[tuple[str, Image.Image]] = []
    with app_page(app, width, height) as (page, client, tmp):
        cam = Camera.of(client.camera)
        px, _ = cam.project(C)
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
        cpx, _ = cam.project(corners)
        (x0, y0), (x1, y1) = cpx.min(axis=0) - 30, cpx.max(axis=0) + 30
        crop = (max(int(x0), 0), max(int(y0), 0), min(int(x1), width), min(int(y1), height))
        size = np.array([cam.width, cam.height], dtype=float)
        normal = np.einsum("ij,ij->i", np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]),
                           cam.position - C)  # fmt: skip
        seen = normal > 0

        def shot(title: str) -> None:
            if not app.wait_idle(TIMEOUT):
                raise SystemExit("readme_images: the gui's workers did not finish")
            _settle(page, ms=1500)
            img = Image.open(io.BytesIO(page.screenshot())).convert("RGB").crop(crop)
            panels.append((title, img))
            say(f"gui select: {title}")

        def ray(pixel) -> tuple[np.ndarray, np.ndarray]:
            d = cam.R @ np.array([(pixel[0] - width / 2) / cam.focal, (pixel[1] - height / 2) / cam.focal, 1])
            return cam.position, d

        def face_near(z: float, side: np.ndarray) -> int:
            k = np.flatnonzero(seen & side)
            return int(k[np.argmin(np.abs(C[k, 2] - z) + np.abs(C[k, 1] - C[k, 1].mean()))])

        mid = 0.5 * (lo + hi)
        xside = np.isclose(C[:, 0], hi[0]) if seen[np.isclose(C[:, 0], hi[0])].any() else np.isclose(C[:, 0], lo[0])
        deform.brush.value = 40
        deform.click(*ray(px[face_near(lo[2] + 0.55 * (hi[2] - lo[2]), xside)]), client)
        shot("brush: a click, 40 px")
        deform.click_mode.value = "new moving handle"
        top = C[:, 2] > hi[2] - 0.12 * (hi[2] - lo[2])
        b0, b1 = px[top].min(axis=0) - 10, px[top].max(axis=0) + 10
        deform._region(client, "box", box=(b0 / size, b1 / size))
        shot("box: Shift+drag")
        deform.click_mode.value = "new fixed handle"
        band = seen & (np.abs(C[:, 2] - (lo[2] + 0.3 * (hi[2] - lo[2]))) < 0.06 * (hi[2] - lo[2]))
        ring = px[band]
        c, r = ring.mean(axis=0), 0.5 * (ring.max(axis=0) - ring.min(axis=0))
        t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
        lasso = c + np.column_stack([r[0] * np.cos(t), (r[1] + 12) * np.sin(t)])
        deform._region(client, "lasso", lasso=lasso / size)
        shot("lasso: Ctrl+drag")
        cut = lo[2] + 0.08 * (hi[2] - lo[2])
        deform.apply_selection(plane_side(V, F, [mid[0], mid[1], cut], [0, 0, -1]), "new fixed handle",
                               client, "plane")  # fmt: skip
        deform.changed()
        shot(f"plane: below z = {cut:.2f}")
        s.mirror("x", index=0)
        deform.changed(gizmos=True)
        shot("mirror: handle 1 across x")
        s.set_pivot([mid[0], hi[1], hi[2]], index=1)
        s.set_motion(axis=[1, 0, 0], angle_deg=60.0, index=1)
        deform.changed(gizmos=True)
        shot("pivot at an edge, turned 60°")
    pw, ph = panels[0][1].size
    sheet = Image.new("RGB", (3 * pw, 2 * (ph + 28)), "white")
    draw = ImageDraw.Draw(sheet)
    for i, (title, img) in enumerate(panels):
        x, y = (i % 3) * pw, (i // 3) * (ph + 28)
        sheet.paste(img, (x, y + 28))
        draw.text((x + 8, y + 6), title, fill="black")
    buf = io.BytesIO()
    sheet.save(buf, format="PNG")
    return save_png(buf.getvalue(), out / "gui_select.png")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="make the README's picture of the selection tools (gui_select.png)")
    ap.add_argument("--out", default=str(ROOT / "docs" / "images"), help="folder (default docs/images)")
    selection_image(Path(ap.parse_args(argv).out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
