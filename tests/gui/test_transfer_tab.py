"""The Transfer tab without a browser: marker-based transfer between different meshes is the library's (as
``lieshape transfer --markers`` computes it), the source pose is shown beside the result, the result saved."""

from __future__ import annotations

import numpy as np
import pytest

from _gui_client import Event, FakeClient
from lieshape.errors import LieshapeError
from lieshape.gui.extras import side_offset
from lieshape.io.meshes import read_mesh, write_mesh
from lieshape.shapes import bend, cylinder
from lieshape.transfer import Markers, make_transfer, marker_correspondence


def _cylinders():
    Vc, Fc = cylinder(rings=20, sectors=12)
    Vf, Ff = cylinder(rings=40, sectors=24)
    pairs = [(r * 12 + s, 2 * r * 24 + 2 * s) for r in (0, 10, 20) for s in (0, 4, 8)]
    pairs += [(len(Vc) - 2, len(Vf) - 2), (len(Vc) - 1, len(Vf) - 1)]
    return Vc, Fc, Vf, Ff, np.array(pairs)


@pytest.mark.parametrize("up", ["+z", "+y", "-x"])
def test_side_offset_puts_a_beside_b(up):
    rng = np.random.default_rng(0)
    A, B = rng.random((50, 3)) * [1, 2, 3], rng.random((40, 3)) + 5
    d = side_offset(A, B, up)
    side = 1 if up[-1] == "x" else 0
    moved = A + d
    assert moved[:, side].max() < B[:, side].min()
    others = [k for k in range(3) if k != side]
    np.testing.assert_allclose((moved.min(0) + moved.max(0))[others], (B.min(0) + B.max(0))[others])


def test_marker_transfer_in_the_tab(tmp_path):
    from lieshape.gui.app import GuiApp

    Vc, Fc, Vf, Ff, pairs = _cylinders()
    pose = bend(Vc, np.pi / 2)
    write_mesh(tmp_path / "src.obj", Vc, Fc)
    write_mesh(tmp_path / "pose.obj", pose, Fc)
    (tmp_path / "m.cons").write_text(f"{len(pairs)}\n" + "\n".join(f"{a}, {b}" for a, b in pairs) + "\n")
    app = GuiApp(Vf, Ff, name="fine.obj", port=0, weights="biharmonic")
    tab, client = app.transfer_tab, FakeClient(app)
    try:
        tab.source_rest.value, tab.source_pose.value = str(tmp_path / "src.obj"), str(tmp_path / "pose.obj")
        with pytest.raises(LieshapeError, match="markers file"):
            tab._on_transfer(Event(client))
        tab.markers_path.value = str(tmp_path / "m.cons")
        tab._on_transfer(Event(client))
        assert app.wait_idle(120) and app.view.value == "transfer"
        C = marker_correspondence(Vc, Fc, Vf, Ff, Markers(pairs), weights="biharmonic")
        want = make_transfer("lie", Vc, Fc, Vf, Ff, correspondence=C)(pose)
        np.testing.assert_allclose(tab.result, want, atol=1e-9)
        np.testing.assert_allclose(tab.result_mesh.node.vertices, want, atol=1e-5)
        # the source pose beside the result, both shown in the transfer view
        node = tab.source_node
        assert node.visible and tab.result_mesh.node.visible
        placed = np.asarray(node.vertices) + np.asarray(node.position)
        assert placed[:, 0].max() < want[:, 0].min(), "the source overlaps the result"
        np.testing.assert_allclose(node.vertices, pose, atol=1e-5)
        app.show_view("deformation")
        assert not node.visible and not tab.result_mesh.node.visible
        # the result saved, and downloaded
        tab.out_path.value = str(tmp_path / "out.obj")
        tab._on_save(Event(client))
        np.testing.assert_allclose(read_mesh(tmp_path / "out.obj")[0], want, atol=1e-12)
        tab._on_download(Event(client))
        assert client.downloads[0][0] == "fine-transferred.obj"
        # a second pose of the same pair reuses the correspondence
        obj = tab.marker_transfer._obj
        write_mesh(tmp_path / "pose2.obj", bend(Vc, 1.0), Fc)
        tab.source_pose.value = str(tmp_path / "pose2.obj")
        tab._on_transfer(Event(client))
        assert app.wait_idle(120) and tab.marker_transfer._obj is obj
        np.testing.assert_allclose(tab.result, obj(bend(Vc, 1.0)), atol=1e-12)
    finally:
        app.stop()
