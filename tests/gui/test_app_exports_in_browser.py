"""Exports and files of ``lieshape gui`` in real headless Chromium (Playwright, software WebGL): one page, one session.

With a posed bar (handles set on the server), the test downloads through the page the posed mesh (.obj, .ply,
.glb), the handles JSON and the animation (.glb, .usdc) and reads each file back (the project's readers, trimesh,
pxr) against the server's state; saves over an existing file (Cancel leaves it untouched, Overwrite replaces it);
saves interpolation frames of a three-key list with uneven times (the library's lie-spline) and downloads them;
opens another mesh with unsaved handles (Cancel keeps everything, Drop opens it, the save names follow it); and
runs a marker-based transfer onto it, its result beside the source pose. The message line is timestamped and
cleared by the next action.

Needs Debian's chromium (see ``test_app_in_browser``); LIESHAPE_SKIP_BROWSER=1 skips it.
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from _browser import need_browser
from gui.test_app_in_browser import TIMEOUT, H, W, _choose, _row_inputs, _wait
from lieshape.gui.headless import free_port, launch, open_app

pytestmark = pytest.mark.slow  # the app driven in headless Chromium


def _click(page, name: str):
    page.get_by_role("button", name=name, exact=True).click()


def _download(page, button: str, folder):
    """Click a download button; the file the browser saved, under its suggested name in ``folder``."""
    with page.expect_download(timeout=TIMEOUT * 1000) as info:
        _click(page, button)
    d = info.value
    path = folder / d.suggested_filename
    d.save_as(path)
    return path


def _fill(page, label: str, text: str, field):
    """Type into a text or number field and wait until the server has the value."""
    box = _row_inputs(page, label).first
    box.fill(text)
    box.press("Tab")
    want = text if isinstance(field.value, str) else float(text)
    _wait(lambda: field.value == want, f"the field {label}")


def test_exports_and_files_in_chromium(tmp_path):
    sync_playwright = need_browser()
    import trimesh
    from pxr import Usd, UsdGeom

    from lieshape.deform.handles import read_handles
    from lieshape.gui.app import GuiApp
    from lieshape.gui.exports import deformation_frames
    from lieshape.io.gltf import read_glb
    from lieshape.io.meshes import read_mesh, write_mesh
    from lieshape.meshes.spline import MeshSpline
    from lieshape.shapes import bar, bend, cylinder, twist
    from lieshape.transfer import Markers, make_transfer, marker_correspondence

    V, F = bar(length=2.0, width=0.6, depth=0.6, segments=(8, 2, 2))
    app = GuiApp(V, F, name="bar.obj", port=free_port(), weights="biharmonic")
    files, interp, transfer = app.files_tab, app.interpolate_tab, app.transfer_tab
    z = V[F].mean(axis=1)[:, 2]
    app.session.add_handle(np.flatnonzero(z < 0.1), fixed=True)
    app.session.add_handle(np.flatnonzero(z > 1.9), fixed=False)
    app.session.set_motion(axis=(0, 0, 1), angle_deg=120.0, translate=(0.0, 0.0, 0.2))
    app.handles_changed(gizmos=True)
    assert app.wait_idle(TIMEOUT)
    X = app.vertices.copy()
    dl = tmp_path / "downloads"
    dl.mkdir()
    try:
        with sync_playwright() as p:
            ctx = launch(p, tmp_path / "profile", W, H)
            try:
                page, _ = open_app(ctx, app, W, H, TIMEOUT)
                _wait(lambda: page.get_by_text("ready").count() > 0, "the status line")
                page.get_by_role("tab", name="Files").click()

                # --- downloads, read back as files
                got = {}
                for fmt in (".obj", ".ply", ".glb"):
                    if files.mesh_format.value != fmt:
                        _choose(page, "Mesh format", fmt)
                        _wait(lambda fmt=fmt: files.mesh_format.value == fmt, "the mesh format")
                    got[fmt] = _download(page, "Download mesh", dl)
                assert [q.name for q in got.values()] == ["bar-posed.obj", "bar-posed.ply", "bar-posed.glb"]
                np.testing.assert_allclose(read_mesh(got[".obj"])[0], X, atol=1e-12)
                ply = trimesh.load(got[".ply"], process=False)
                np.testing.assert_allclose(ply.vertices, X, atol=1e-6)
                np.testing.assert_array_equal(ply.faces, F)
                np.testing.assert_allclose(read_glb(got[".glb"]).frames[0], X, atol=1e-5)
                hpath = _download(page, "Download handles", dl)
                hs = read_handles(hpath, len(F), 9, lambda el: V[np.unique(F[el])].mean(axis=0))
                assert [h.motion.fixed for h in hs] == [True, False]
                assert json.loads(hpath.read_text()) == app.session.to_json()
                _fill(page, "Animation frames", "4", files.anim_frames)
                glb = _download(page, "Download animation", dl)
                _choose(page, "Animation format", ".usdc")
                _wait(lambda: files.anim_format.value == ".usdc", "the animation format")
                usdc = _download(page, "Download animation", dl)
                want, _ = deformation_frames(app.engine, app.session.snapshot(), 4)
                back = read_glb(glb).frames
                stage = Usd.Stage.Open(str(usdc))
                pts = UsdGeom.Mesh.Get(stage, "/lieshape/mesh").GetPointsAttr()
                assert len(back) == len(pts.GetTimeSamples()) == 4
                for k in range(4):
                    np.testing.assert_allclose(back[k], want[k], atol=1e-5)
                    np.testing.assert_allclose(np.array(pts.Get(float(k))), want[k], atol=1e-5)

                # --- saving over a file asks: Cancel leaves it, Overwrite replaces it
                target = tmp_path / "out.obj"
                target.write_text("precious\n")
                _fill(page, "Save mesh as", str(target), files.save_mesh_path)
                _click(page, "Save mesh")
                page.get_by_text("Overwrite out.obj?").first.wait_for()
                _click(page, "Cancel")
                _wait(lambda: page.get_by_text("Overwrite out.obj?").count() == 0, "the question to close")
                assert app.wait_idle(TIMEOUT) and target.read_text() == "precious\n"
                _click(page, "Save mesh")
                _click(page, "Overwrite")
                _wait(lambda: target.read_text() != "precious\n", "the file to be replaced")
                np.testing.assert_allclose(read_mesh(target)[0], X, atol=1e-12)
                line = page.get_by_text("saved mesh").first
                line.wait_for()
                assert re.search(r"\d\d:\d\d:\d\d", app.message_md.content), "the message has no time"

                # --- interpolation: three keys at uneven times, frames saved and downloaded
                page.get_by_role("tab", name="Interpolate").click()
                k2 = twist(V, 2.5)
                write_mesh(tmp_path / "k2.obj", k2, F)
                _click(page, "Add rest mesh as key")
                _click(page, "Add current pose as key")
                _fill(page, "Key mesh file", str(tmp_path / "k2.obj"), interp.key_path)
                _click(page, "Add key from file")
                _wait(lambda: len(interp.keys) == 3, "three keys")
                _fill(page, "Key times", "0, 1, 3", interp.times_in)
                _click(page, "Prepare")
                _wait(lambda: interp._interp is not None and app.view.value == "interpolation", "the spline")
                assert interp.t_slider.min < 0 < 3 < interp.t_slider.max, "the slider does not span the keys"
                assert app.message == "", "the message line went stale"
                _fill(page, "Frames", "4", interp.n_frames)
                frames = tmp_path / "frames"
                _fill(page, "Save frames to", str(frames), interp.frames_dir)
                _click(page, "Save frames")
                _wait(lambda: (frames / "frames.json").exists(), "the frames")
                assert app.wait_idle(TIMEOUT)
                spline = MeshSpline([V, X, k2], F, [0.0, 1.0, 3.0])
                listing = json.loads((frames / "frames.json").read_text())
                assert [e["t"] for e in listing["frames"]] == pytest.approx([0, 1, 2, 3])
                for e in listing["frames"]:
                    np.testing.assert_allclose(read_mesh(frames / e["file"])[0], spline(e["t"]), atol=1e-12)
                anim = read_glb(_download(page, "Download frames", dl)).frames
                np.testing.assert_allclose(anim[2], spline(2.0), atol=1e-5)

                # --- unsaved handles: opening another mesh asks; Cancel keeps all, Drop opens it
                app.session.set_motion(angle_deg=90.0)
                app.handles_changed()
                Vc, Fc = cylinder(rings=20, sectors=12)
                Vf, Ff = cylinder(rings=40, sectors=24)
                write_mesh(tmp_path / "fine.obj", Vf, Ff)
                page.get_by_role("tab", name="Files").click()
                _fill(page, "Mesh file", str(tmp_path / "fine.obj"), files.mesh_path)
                _click(page, "Open mesh")
                page.get_by_text("Unsaved handles").first.wait_for()
                _click(page, "Cancel")
                assert app.wait_idle(TIMEOUT) and app.name == "bar.obj" and len(app.session.handles) == 2
                _click(page, "Open mesh")
                _click(page, "Drop handles")
                _wait(lambda: app.name == "fine.obj", "the new mesh")
                assert app.wait_idle(TIMEOUT) and app.session.handles == [] and len(app.F) == len(Ff)
                _wait(lambda: _row_inputs(page, "Save mesh as").first.input_value() == "fine-posed.obj",
                      "the save name of the new mesh")  # fmt: skip

                # --- marker-based transfer onto the new mesh, source pose beside the result
                pairs = np.array([(r * 12 + s, 2 * r * 24 + 2 * s) for r in (0, 10, 20) for s in (0, 4, 8)]
                                 + [(len(Vc) - 2, len(Vf) - 2), (len(Vc) - 1, len(Vf) - 1)])  # fmt: skip
                pose = bend(Vc, np.pi / 2)
                write_mesh(tmp_path / "src.obj", Vc, Fc)
                write_mesh(tmp_path / "pose.obj", pose, Fc)
                (tmp_path / "m.cons").write_text(f"{len(pairs)}\n" + "\n".join(f"{a}, {b}" for a, b in pairs))
                page.get_by_role("tab", name="Transfer").click()
                _fill(page, "Source rest mesh", str(tmp_path / "src.obj"), transfer.source_rest)
                _fill(page, "Source pose mesh", str(tmp_path / "pose.obj"), transfer.source_pose)
                _fill(page, "Markers file", str(tmp_path / "m.cons"), transfer.markers_path)
                _click(page, "Transfer")
                _wait(lambda: transfer.result is not None and transfer.source_node is not None, "the transfer")
                assert app.wait_idle(TIMEOUT) and app.view.value == "transfer"
                C = marker_correspondence(Vc, Fc, Vf, Ff, Markers(pairs), weights="biharmonic")
                result = make_transfer("lie", Vc, Fc, Vf, Ff, correspondence=C)(pose)
                np.testing.assert_allclose(transfer.result, result, atol=1e-9)
                node = transfer.source_node
                assert node.visible and transfer.result_mesh.node.visible
                placed = np.asarray(node.vertices) + np.asarray(node.position)
                assert placed[:, 0].max() < result[:, 0].min(), "the source pose is not beside the result"
                page.get_by_text("transferred pose.obj").first.wait_for()
            finally:
                ctx.close()
    finally:
        app.stop()
