"""Make the README's pictures again:

- ``docs/images/gui.png``: ``lieshape gui`` in headless Chromium (Playwright + Debian's /usr/bin/chromium, software
  WebGL; the launch flags of tests/gui/test_app_in_browser.py) on the default bar, a fixed handle at the bottom and the
  top handle twisted 540 degrees;
- ``docs/images/render.png``: ``lieshape render`` of the rest bar and the bar twisted 540 degrees by
  ``lieshape deform``, coloured by area distortion, handles shown;
- ``docs/images/gui_transfer.png`` and ``gui_overwrite.png``: the app's Transfer tab after a marker-based transfer
  of a horse pose onto the camel (Sumner's data under ../shared/data, the source pose beside the result), and the
  question a save over an existing file asks;
- ``docs/images/demo_index.png``: the top of ``demo-output/index.html`` (``make demo``; the tour is run first when
  the page is missing).

Each picture is at most 300 KB (quantised to a palette when needed). Needs chromium (``apt-get install chromium``;
never ``playwright install``) and off-screen OpenGL for the render (``apt-get install libegl1 libgl1-mesa-dri``).

Run: .venv/bin/python examples/readme_images.py [--out docs/images] [--demo demo-output] [--only gui render demo]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from lieshape.gui.headless import CHROMIUM, free_port, launch, open_app, wait_for

ROOT = Path(__file__).resolve().parents[1]

MAX_BYTES = 300_000
TIMEOUT = 120.0


def say(message: str) -> None:
    print(message, flush=True)


def save_png(png: bytes, path: Path, max_bytes: int = MAX_BYTES) -> Path:
    """Write PNG bytes to ``path``, re-encoded (optimised, then a 256-colour palette, then smaller) to fit."""
    from PIL import Image

    img = Image.open(io.BytesIO(png)).convert("RGB")
    candidates = [lambda im: im, lambda im: im.quantize(colors=256, method=Image.Quantize.MEDIANCUT)]
    data = png
    for scale in (1.0, 0.85, 0.7, 0.55):
        im = img if scale == 1.0 else img.resize((round(img.width * scale), round(img.height * scale)), Image.LANCZOS)
        for make in candidates:
            buf = io.BytesIO()
            make(im).save(buf, format="PNG", optimize=True)
            data = buf.getvalue()
            if len(data) <= max_bytes:
                break
        if len(data) <= max_bytes:
            break
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_bytes(data)
    tmp.replace(path)
    say(f"wrote {path} ({len(data) // 1024} KB, {Image.open(path).size[0]}x{Image.open(path).size[1]})")
    return path


def _wait(cond, what: str, timeout: float = TIMEOUT):
    return wait_for(cond, f"readme_images: {what}", timeout, error=SystemExit)


def _browser(p, profile: Path, width: int, height: int):
    if not Path(CHROMIUM).exists():
        raise SystemExit(f"readme_images: {CHROMIUM} not found (apt-get install -y chromium)")
    return launch(p, profile, width, height)


def _settle(page, frames: int = 3, ms: int = 1000) -> None:
    page.evaluate(
        "n => new Promise(r => { const f = () => (--n > 0 ? requestAnimationFrame(f) : r()); "
        "requestAnimationFrame(f); })",
        frames,
    )
    page.wait_for_timeout(ms)


def _close_notifications(page, texts=("Software WebGL rendering detected",)) -> None:
    """Close the page's notices about this headless browser (software WebGL), not about lieshape."""
    for text in texts:
        note = page.get_by_text(text)
        try:
            note.first.wait_for(timeout=5000)
        except Exception:  # noqa: BLE001 - no such notice: nothing to close
            continue
        close = page.locator(f"xpath=//*[contains(text(), '{text}')]/ancestor::div[.//button][1]//button")
        if close.count():
            close.first.click()
            try:
                note.first.wait_for(state="detached", timeout=5000)
            except Exception:  # noqa: BLE001 - a notice that stays is still a fine picture
                pass


@contextlib.contextmanager
def app_page(app, width: int, height: int):
    """The app open in headless Chromium, its status line "ready" and the browser's notices closed: yields (page,
    the page's viser client, a temporary folder); the browser closes and the app stops afterwards."""
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory(prefix="lieshape-readme-") as tmp:
        try:
            with sync_playwright() as p:
                ctx = _browser(p, Path(tmp) / "profile", width, height)
                try:
                    page, client = open_app(ctx, app, width, height, TIMEOUT, error=SystemExit)
                    _wait(lambda: page.get_by_text("ready").count() > 0, "the status line")
                    _close_notifications(page)
                    yield page, client, tmp
                finally:
                    ctx.close()
        finally:
            app.stop()


def bar_handles(V, F, angle_deg: float = 540.0) -> dict:
    """A fixed band at the bottom of the bar, the top band turned ``angle_deg`` about the bar's axis."""
    z = V[F].mean(axis=1)[:, 2]
    L = float(V[:, 2].max())
    band = 0.04 * L
    return {
        "handles": [
            {"faces": np.flatnonzero(z < band).tolist(), "fixed": True},
            {
                "faces": np.flatnonzero(z > L - band).tolist(),
                "rotate": {"axis": [0, 0, 1], "angle_deg": angle_deg, "center": [0.0, 0.0, L]},
            },
        ]
    }


def gui_image(out: Path, width: int = 1280, height: int = 800) -> Path:
    from lieshape.cli.gui import default_mesh
    from lieshape.gui.app import GuiApp

    V, F, name = default_mesh()
    say(f"gui: {name}, {len(F)} faces, top handle twisted 540 degrees")
    app = GuiApp(V, F, name=name, port=free_port())
    with app_page(app, width, height) as (page, _, tmp):
        hpath = Path(tmp) / "handles.json"
        hpath.write_text(json.dumps(bar_handles(V, F)))
        app.load_handles_file(hpath)
        if not app.wait_idle(TIMEOUT):
            raise SystemExit("readme_images: the gui's workers did not finish")
        _settle(page, ms=2500)
        png = page.screenshot()
    return save_png(png, out / "gui.png")


def gui_transfer_images(out: Path, width: int = 1280, height: int = 800) -> list[Path]:
    """horse-01 -> camel through ``horse_camel.cons`` in the Transfer tab, then the overwrite question."""
    from lieshape.gui.app import GuiApp
    from lieshape.io.data import data_dir
    from lieshape.io.meshes import read_mesh
    from lieshape.io.up_axis import axis_vector

    d = data_dir() / "sumner"
    V, F = read_mesh(d / "camel_ref.obj", repair=True)
    app = GuiApp(V, F, name="camel_ref.obj", port=free_port())
    tab = app.transfer_tab
    pngs = []
    with app_page(app, width, height) as (page, client, tmp):
        page.get_by_role("tab", name="Transfer").click()
        for label, value in [("Source rest mesh", d / "horse-poses" / "horse_ref.obj"),
                             ("Source pose mesh", d / "horse-poses" / "horse-03.obj"),
                             ("Markers file", d / "horse_camel.cons")]:  # fmt: skip
            row = f"xpath=//label[normalize-space(text())='{label}']/ancestor::div[contains(@class, "
            box = page.locator(row + "'mantine-Flex-root')][1]").locator("input").first
            box.fill(str(value))
            box.press("Tab")
        _wait(lambda: tab.markers_path.value.endswith(".cons"), "the markers field")
        say("gui transfer: horse-03 -> camel through horse_camel.cons (the first pose sets up)")
        page.get_by_role("button", name="Transfer", exact=True).click()
        _wait(lambda: tab.source_node is not None, "the transfer", 900)
        if not app.wait_idle(TIMEOUT):
            raise SystemExit("readme_images: the gui's workers did not finish")
        X, S = tab.result, np.asarray(tab.source[0]) + np.asarray(tab.source_node.position)
        both = np.vstack([X, S])
        lo, hi = both.min(axis=0), both.max(axis=0)
        up = axis_vector(app.up)
        across = np.zeros(3)
        across[1 if abs(up[0]) > 0.9 else 0] = 1.0  # the axis the source is offset along
        view = np.cross(across, up)  # from there the source (offset to -across) is on the left
        centre, size = 0.5 * (lo + hi), float(np.linalg.norm(hi - lo))
        client.camera.up_direction = tuple(up)
        centre = centre + 0.28 * size * across  # the panel covers the right of the page
        client.camera.position = tuple(centre + 0.9 * size * view + 0.15 * size * up)
        client.camera.look_at = tuple(centre)  # after the position: viser keeps the direction
        _close_notifications(page)
        _settle(page, frames=10, ms=15000)
        pngs.append(save_png(page.screenshot(), out / "gui_transfer.png"))
        target = Path(tmp) / "camel-transferred.obj"
        target.write_text("an earlier result\n")
        tab.out_path.value = str(target)
        page.get_by_role("button", name="Save result", exact=True).click()
        page.get_by_text("Overwrite camel-transferred.obj?").first.wait_for()
        _settle(page, ms=1500)
        pngs.append(save_png(page.screenshot(), out / "gui_overwrite.png"))
    return pngs


def render_image(out: Path) -> Path:
    from lieshape import shapes
    from lieshape.cli.main import main as lieshape
    from lieshape.io.meshes import write_mesh

    V, F = shapes.bar(segments=(40, 5, 5))
    with tempfile.TemporaryDirectory(prefix="lieshape-readme-") as tmp:
        d = Path(tmp)
        write_mesh(d / "bar.obj", V, F)
        (d / "handles.json").write_text(json.dumps(bar_handles(V, F)))
        say("render: lieshape deform bar.obj --handles handles.json -o twisted.obj")
        if lieshape(["deform", str(d / "bar.obj"), "--handles", str(d / "handles.json"), "-o", str(d / "t.obj")]):
            raise SystemExit("readme_images: lieshape deform failed")
        say("render: lieshape render bar.obj twisted.obj --area-distortion bar.obj --handles handles.json")
        argv = ["render", str(d / "bar.obj"), str(d / "t.obj"), "--area-distortion", str(d / "bar.obj")]
        argv += ["--handles", str(d / "handles.json"), "--titles", "rest", "twisted 540 degrees (lie)"]
        argv += ["--size", "900", "560", "-o", str(d / "render.png")]
        if lieshape(argv):
            raise SystemExit("readme_images: lieshape render failed")
        png = (d / "render.png").read_bytes()
    return save_png(png, out / "render.png")


def demo_image(out: Path, demo: Path, width: int = 1280, height: int = 1400) -> Path:
    from playwright.sync_api import sync_playwright

    index = demo / "index.html"
    if not index.is_file():
        say(f"demo: {index} is missing: running examples/demo_tour.py {demo}")
        subprocess.run([sys.executable, str(ROOT / "examples" / "demo_tour.py"), str(demo)], check=True)
    say(f"demo: screenshot of {index}")
    with tempfile.TemporaryDirectory(prefix="lieshape-readme-") as tmp, sync_playwright() as p:
        ctx = _browser(p, Path(tmp) / "profile", width, height)
        try:
            page = ctx.pages[0] if ctx.pages else ctx.new_page()
            page.set_default_timeout(TIMEOUT * 1000)
            page.goto(index.resolve().as_uri())
            page.wait_for_load_state("load")
            page.evaluate("() => Promise.all([...document.images].map(i => i.decode().catch(() => null)))")
            page.wait_for_timeout(300)
            png = page.screenshot()
        finally:
            ctx.close()
    return save_png(png, out / "demo_index.png")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="make the README's pictures (gui.png, render.png, demo_index.png)")
    ap.add_argument("--out", default=str(ROOT / "docs" / "images"), help="folder (default docs/images)")
    ap.add_argument("--demo", default=str(ROOT / "demo-output"), help="the tour's folder (default demo-output)")
    kinds = ("gui", "gui-transfer", "render", "demo")
    ap.add_argument("--only", nargs="+", choices=kinds, default=kinds)
    args = ap.parse_args(argv)
    out = Path(args.out)
    if "render" in args.only:
        render_image(out)
    if "demo" in args.only:
        demo_image(out, Path(args.demo))
    if "gui" in args.only:
        gui_image(out)
    if "gui-transfer" in args.only:
        gui_transfer_images(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
