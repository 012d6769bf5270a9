"""``examples/demo_tour.py --quick`` (``make demo`` on small meshes): it runs, its ``index.html`` works offline and
refers only to files that exist, its pictures are not blank, and every ``.glb`` passes the Khronos glTF validator
(``tests/gltf_validate.mjs``; without node and ``npm ci`` this test fails, as the glTF tests do). The page's WebGL
player draws every animation in headless Chromium (as tests/gui/test_app_in_browser.py: Debian's /usr/bin/chromium,
skipped with LIESHAPE_SKIP_BROWSER=1)."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from _gltf import validate

# the whole quick tour in a subprocess, then Chromium; one worker runs all of it (the tour fixture runs once)
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("demo-tour")]

ROOT = Path(__file__).resolve().parents[2]
TOUR = ROOT / "examples" / "demo_tour.py"


class _Refs(HTMLParser):
    def __init__(self):
        super().__init__()
        self.images, self.links, self.players = [], [], []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "img":
            self.images.append(a.get("src"))
        elif tag == "option" and "data-js" in a:
            self.players.append((a["value"], a["data-js"]))
        elif tag == "a" and "href" in a:
            self.links.append(a["href"])
        elif tag in ("script", "link", "iframe") and (a.get("src") or a.get("href")):
            self.links.append(a.get("src") or a.get("href"))


@pytest.fixture(scope="module")
def tour(tmp_path_factory):
    """The quick tour, run once for this module: (output folder, its stdout)."""
    tmp_path = tmp_path_factory.mktemp("tour")
    out = tmp_path / "demo"
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.run(
        [sys.executable, str(TOUR), str(out), "--quick"],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=tmp_path,
        env=env,
        check=False,
    )
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return out, proc.stdout


def _refs(out: Path) -> _Refs:
    refs = _Refs()
    refs.feed((out / "index.html").read_text(encoding="utf-8"))
    return refs


def test_demo_tour_quick(tour):
    out, stdout = tour
    lines = stdout.splitlines()
    assert any("lieshape deform" in ln for ln in lines) and any("affine compare" in ln for ln in lines)
    assert lines[-1].endswith("index.html")

    page = (out / "index.html").read_text(encoding="utf-8")
    assert not re.search(r"(src|href)\s*=\s*[\"']?(https?:)?//", page), "the page must work offline"
    for words in ("540 degrees", "Capsule folded 180", "extrapolated", "Affine", "flipped faces", "ARAP energy",
                  "handle error"):  # fmt: skip
        assert words in page, words
    refs = _refs(out)
    local = [r for r in refs.images + refs.links if not r.startswith("#")]
    assert len(refs.images) >= 10 and len(refs.links) >= 20
    for ref in local:
        assert (out / ref).is_file(), f"index.html refers to {ref}, which is missing"
    for src in refs.images:
        img = np.asarray(Image.open(out / src).convert("RGB"), dtype=float)
        assert img.std() > 10, f"{src} is blank"

    glbs = sorted(out.rglob("*.glb"))
    linked = {(out / r).resolve() for r in local if r.endswith(".glb")}
    assert len(glbs) >= 3 and {p.resolve() for p in glbs} == linked  # every animation is on the page
    assert any((out / r).suffix == ".obj" for r in local)
    validate(*glbs)
    # the page's player has every animation, each with its data script
    assert sorted(h for h, _ in refs.players) == sorted(r for r in local if r.endswith(".glb"))
    for _, script in refs.players:
        assert (out / script).is_file()


def test_the_tours_affine_compare_report(tour):
    """``lieshape affine compare`` as the tour runs it (``compare.affine.write_report``, thesis ch. 2): its pictures
    and report, Lemma 2.4.1's steadiness for one component, and where SAM and Alexa do not exist."""
    out, _ = tour
    text = (out / "report.md").read_text()
    for name in ("planar.png", "sweep.png", "metrics.png"):
        assert (out / name).stat().st_size > 10_000
        assert name in text
    data = json.loads((out / "report.json").read_text())
    ex5 = data["planar"]["5 large rotation + large shear"]
    assert ex5["lie"]["exists"] and not ex5["sam"]["exists"] and not ex5["alexa"]["exists"]
    assert data["planar"]["2 rotation only"]["lie"]["ara"] < 1e-6  # steady for a single component (Lemma 2.4.1)
    assert all(row["lie"]["exists"] for row in data["sweep"])
    assert not data["sweep"][-1]["sam"]["exists"]


def test_demo_page_player_draws_every_animation(tour):
    import io

    from _browser import need_browser
    from lieshape.gui.headless import launch

    sync_playwright = need_browser()
    out, _ = tour
    players = _refs(out).players
    errors = []
    with sync_playwright() as p:
        ctx = launch(p, out.parent / "chromium-profile", 1000, 800)
        try:
            page = ctx.pages[0] if ctx.pages else ctx.new_page()
            page.set_default_timeout(60_000)
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto((out / "index.html").resolve().as_uri())  # file://: no server, no network
            canvas = page.locator("#glb-canvas")
            canvas.scroll_into_view_if_needed()
            for k, (href, _) in enumerate(players):
                page.select_option("#glb-pick", index=k)
                page.wait_for_function(f"() => document.getElementById('glb-canvas').dataset.shown === {href!r}")
                drawn = int(canvas.get_attribute("data-drawn") or 0)
                page.wait_for_function(
                    f"() => Number(document.getElementById('glb-canvas').dataset.drawn || 0) > {drawn + 3}"
                )
                img = np.asarray(Image.open(io.BytesIO(canvas.screenshot())).convert("RGB"), dtype=float)
                ink = ((255 - img).max(axis=2) > 30).mean()
                assert 0.005 < ink < 0.6, f"{href}: the player shows {ink:.1%} non-white pixels"
        finally:
            ctx.close()
    assert not errors, errors
