"""The browser app's logic without a browser: picking by ray, rings, handle sets with undo, JSON replay."""

from __future__ import annotations

import json
import threading
import time

import numpy as np
import pytest

from lieshape.deform.deformer import Deformer
from lieshape.deform.handles import read_handles
from lieshape.errors import LieshapeError
from lieshape.gui.extras import FactoryTransfer, Interpolator, find_transfer, read_pair, resolve_transfer, run_transfer
from lieshape.gui.picking import grow_rings, pick_element, pick_triangle, ray_hits, surface_of, touching
from lieshape.gui.session import DeformEngine, HandleSession, quaternion_matrix
from lieshape.gui.worker import LatestWorker
from lieshape.meshes.dual_graph import dual_graph
from lieshape.registry import DEFAULT_HANDLE_WEIGHTS
from lieshape.shapes import bar, tet_bar


@pytest.fixture(scope="module")
def small_bar():
    return bar(length=2.0, segments=(10, 2, 2))


def _brute_force_hits(V, F, o, d):
    """Per triangle: solve o + t d = a + u e1 + v e2 with a 3x3 solve, one triangle at a time."""
    out = np.full(len(F), np.inf)
    for i, (a, b, c) in enumerate(F):
        M = np.column_stack([V[b] - V[a], V[c] - V[a], -d])
        if abs(np.linalg.det(M)) < 1e-14:
            continue
        u, v, t = np.linalg.solve(M, o - V[a])
        if u >= 0 and v >= 0 and u + v <= 1 and t >= 0:
            out[i] = t
    return out


def test_ray_hits_match_brute_force(small_bar):
    V, F = small_bar
    rng = np.random.default_rng(0)
    for _ in range(40):
        o = rng.normal(size=3) * 3 + [0, 0, 1]
        target = rng.uniform([-0.3, -0.3, -0.2], [0.3, 0.3, 2.2])
        d = target - o
        got = ray_hits(V, F, o, d)
        want = _brute_force_hits(V, F, o, d)
        # equal away from edges (where the batched version's slack may add a hit the solve misses)
        both = np.isfinite(got) & np.isfinite(want)
        np.testing.assert_allclose(got[both], want[both], rtol=1e-9)
        assert set(np.flatnonzero(np.isfinite(want))) <= set(np.flatnonzero(np.isfinite(got)))
        k = pick_triangle(V, F, o, d)
        if np.isfinite(want).any():
            assert k is not None and np.isclose(got[k], want.min())
        else:
            assert k is None or np.isfinite(got[k])  # at most a grazing hit at an edge


def test_pick_known_face_through_its_centroid(small_bar):
    V, F = small_bar
    rng = np.random.default_rng(1)
    normals = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    for f in rng.choice(len(F), 25, replace=False):
        c = V[F[f]].mean(axis=0)
        n = normals[f] / np.linalg.norm(normals[f])
        o = c + 3.0 * n  # from outside, straight at the face
        assert pick_element(V, F, np.arange(len(F)), o, c - o) == f
        assert pick_element(V, F, np.arange(len(F)), o, o - c) is None  # pointing away
    # a ray missing the bar
    assert pick_element(V, F, np.arange(len(F)), [5, 5, 5], [1, 0, 0]) is None


def test_tet_picking_returns_the_owning_tet():
    V, T = tet_bar()
    tris, owner = surface_of(T)
    from lieshape.shapes import boundary_faces

    np.testing.assert_array_equal(np.sort(np.sort(tris, axis=1), axis=0), np.sort(np.sort(boundary_faces(T), 1), 0))
    for j in (0, len(tris) // 2, len(tris) - 1):
        assert set(tris[j]) <= set(T[owner[j]])  # the triangle is a face of its owner
        c = V[tris[j]].mean(axis=0)
        n = np.cross(V[tris[j][1]] - V[tris[j][0]], V[tris[j][2]] - V[tris[j][0]])
        o = c + n / np.linalg.norm(n)  # outward normal: outside the mesh
        assert pick_element(V, tris, owner, o, c - o) == owner[j]


def test_rings_are_dual_graph_neighbourhoods(small_bar):
    V, F = small_bar
    A = dual_graph(F)
    one = grow_rings(A, [0], 1)
    assert set(one) == {0} | set(A[0].indices)
    assert len(one) == 4  # a closed triangle mesh: three neighbours
    two = grow_rings(A, [0], 2)
    want = set(one)
    for f in one:
        want |= set(A[f].indices)
    assert set(two) == want
    np.testing.assert_array_equal(grow_rings(A, [0], 0), [0])
    blocked = np.zeros(len(F), dtype=bool)
    blocked[A[0].indices[0]] = True
    assert A[0].indices[0] not in grow_rings(A, [0], 3, blocked=blocked)
    assert touching(F, np.isin(np.arange(len(V)), F[0])).sum() >= 4


def test_session_handles_undo_and_blocking(small_bar):
    V, F = small_bar
    s = HandleSession(V, F)
    with pytest.raises(LieshapeError, match="no handle selected"):
        s.grow()
    with pytest.raises(LieshapeError, match="no handle selected"):
        s.selected_index()
    a = s.add_handle([0], fixed=True)
    assert a == 0 and s.selected == 0 and s.selected_index() == 0
    s.grow(1)
    grown = s.handles[0].elements.copy()
    np.testing.assert_array_equal(grown, grow_rings(dual_graph(F), [0], 1))
    near = touching(F, np.isin(np.arange(len(V)), F[grown])) & ~np.isin(np.arange(len(F)), grown)
    neighbour = int(np.flatnonzero(near)[0])
    with pytest.raises(LieshapeError, match="must not share vertices"):
        s.add_handle([neighbour])
    far = int(np.argmax(V[F].mean(axis=1)[:, 2]))
    b = s.add_handle([far], fixed=False)
    assert b == 1 and s.handle_of(far) == 1 and s.handle_of(neighbour) is None
    s.grow(50)  # grows until it meets handle 0's ring: never onto its vertices
    owner = s.vertex_owner()
    assert not (set(np.unique(F[s.handles[1].elements])) & set(np.flatnonzero(owner == 0)))
    s.undo()
    np.testing.assert_array_equal(s.handles[1].elements, [far])
    s.set_motion(axis=[0, 0, 2], angle_deg=540, translate=[0, 0, 0.5])
    assert s.handles[1].angle_deg == 540 and not s.handles[1].fixed
    np.testing.assert_allclose(np.linalg.norm(s.handles[1].motion().rotation), 3 * np.pi)
    with pytest.raises(LieshapeError, match="axis"):
        s.set_motion(axis=[0, 0, 0])
    with pytest.raises(LieshapeError, match="finite"):
        s.set_motion(angle_deg=float("nan"))
    assert s.handles[1].angle_deg == 540  # failed changes change nothing
    s.set_fixed(True, index=1)
    s.undo()
    assert not s.handles[1].fixed
    s.remove(0)
    assert len(s.handles) == 1 and s.selected == 0
    s.undo()
    assert len(s.handles) == 2 and s.handle_of(0) == 0
    s.reset_motions()
    assert s.handles[1].angle_deg == 0
    s.undo()
    assert s.handles[1].angle_deg == 540
    s.clear()
    assert s.handles == [] and s.selected is None
    assert s.undo() and len(s.handles) == 2
    while s.undo():
        pass
    assert s.handles == []
    with pytest.raises(LieshapeError, match="no handles"):
        s.to_json()


def test_toggle_elements_and_empty_handle(small_bar):
    V, F = small_bar
    s = HandleSession(V, F)
    s.add_handle([0])
    assert s.add_elements([0, 1]) == 1
    assert s.remove_elements([1]) == 1
    assert s.remove_elements([0]) == 1
    assert s.handles == [] and s.selected is None
    with pytest.raises(LieshapeError, match="out of range"):
        s.add_handle([len(F)])
    with pytest.raises(LieshapeError, match="at least one"):
        s.add_handle([])


def test_gizmo_pose_keeps_whole_turns(small_bar):
    V, F = small_bar
    s = HandleSession(V, F)
    top = int(np.argmax(V[F].mean(axis=1)[:, 2]))
    s.add_handle([top], fixed=False)
    h = s.handles[0]
    # turn the gizmo step by step about z: 30 degrees each, 18 steps = 540 degrees
    for step in range(1, 19):
        a = np.radians(30 * step)
        s.set_pose([np.cos(a / 2), 0, 0, np.sin(a / 2)], h.center + [0, 0, 0.25], undoable=False)
    assert np.isclose(s.handles[0].angle_deg, 540.0)
    np.testing.assert_allclose(s.handles[0].axis, [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(s.handles[0].translate, [0, 0, 0.25], atol=1e-12)
    # the gizmo pose of a motion is that motion: quaternion and pivot position
    wxyz, pos = s.handles[0].gizmo_pose()
    T = s.handles[0].matrix()
    np.testing.assert_allclose(quaternion_matrix(wxyz), T[:3, :3], atol=1e-12)
    np.testing.assert_allclose(T[:3, :3] @ h.center + T[:3, 3], pos, atol=1e-12)
    # moving the gizmo without turning it keeps the angle's branch
    s.set_pose(wxyz, pos + [0.1, 0, 0])
    assert np.isclose(s.handles[0].angle_deg, 540.0)


def test_json_replays_through_read_handles(small_bar, tmp_path):
    V, F = small_bar
    s = HandleSession(V, F)
    z = V[F].mean(axis=1)[:, 2]
    s.add_handle([int(np.argmin(z))], fixed=True)
    s.grow(1)
    s.add_handle([int(np.argmax(z))], fixed=False)
    s.grow(1)
    s.set_motion(axis=[0, 0.3, 1], angle_deg=540, translate=[0.1, 0, 0.2])
    path = tmp_path / "h.json"
    path.write_text(json.dumps(s.to_json()))
    handles = read_handles(path, len(F), 9, s.centroid)
    for h, spec in zip(handles, s.handles, strict=True):
        np.testing.assert_array_equal(h.elements, spec.elements)
        assert h.motion.fixed == spec.fixed
    # the very motions: the command line's deformer gives the session's vertices
    engine = DeformEngine(V, F, "biharmonic")
    X = engine.vertices(s.snapshot())
    Y = Deformer(V, F, [h.elements for h in handles], "biharmonic").update([h.motion for h in handles])
    np.testing.assert_array_equal(X, Y)
    # ... and the CLI replays it
    from lieshape.cli.main import main
    from lieshape.io.meshes import read_mesh, write_mesh

    write_mesh(tmp_path / "rest.obj", V, F)
    out = tmp_path / "out.obj"
    args = ["deform", str(tmp_path / "rest.obj"), "--handles", str(path), "--weights", "biharmonic", "-o", str(out)]
    assert main(args) == 0
    np.testing.assert_allclose(read_mesh(out)[0], X, atol=1e-12)
    # loading the JSON back gives the same handle set (undoable)
    t = HandleSession(V, F)
    t.load_json(json.loads(path.read_text()), source="h.json")
    assert t.to_json() == s.to_json()
    t.undo()
    assert t.handles == []


def test_translation_only_replays_exactly(small_bar, tmp_path):
    V, F = small_bar
    s = HandleSession(V, F)
    z = V[F].mean(axis=1)[:, 2]
    s.add_handle([int(np.argmin(z))])
    s.add_handle([int(np.argmax(z))], fixed=False)
    s.set_motion(translate=[0.2, 0.0, 0.1])
    assert "rotate" not in s.to_json()["handles"][1]
    path = tmp_path / "h.json"
    path.write_text(json.dumps(s.to_json()))
    handles = read_handles(path, len(F), 9, s.centroid)
    Y = Deformer(V, F, [h.elements for h in handles], DEFAULT_HANDLE_WEIGHTS).update([h.motion for h in handles])
    np.testing.assert_array_equal(DeformEngine(V, F).vertices(s.snapshot()), Y)


def test_load_json_errors_and_matrix_handles(small_bar):
    V, F = small_bar
    s = HandleSession(V, F)
    with pytest.raises(LieshapeError, match="handles"):
        s.load_json({"handles": []})
    with pytest.raises(LieshapeError, match="out of range"):
        s.load_json({"handles": [{"faces": [len(F)], "fixed": True}]})
    with pytest.raises(LieshapeError, match="shares vertices"):
        s.load_json({"handles": [{"faces": [0], "fixed": True}, {"faces": [1], "fixed": True}]})
    M = np.eye(4)
    c, si = np.cos(0.5), np.sin(0.5)
    M[:2, :2] = [[c, -si], [si, c]]
    M[:3, 3] = [0.2, 0.0, 0.1]
    far = int(np.argmax(V[F].mean(axis=1)[:, 2]))
    s.load_json({"handles": [{"faces": [far], "matrix": M.tolist()}]})
    np.testing.assert_allclose(s.handles[0].matrix(), M, atol=1e-12)
    shear = M.copy()
    shear[0, 1] += 0.5
    with pytest.raises(LieshapeError, match="rigid"):
        s.load_json({"handles": [{"faces": [far], "matrix": shear.tolist()}]})
    assert len(s.handles) == 1  # unchanged by the failed load


def test_engine_rest_without_motion_and_cache(small_bar):
    V, F = small_bar
    s = HandleSession(V, F)
    e = DeformEngine(V, F)
    np.testing.assert_array_equal(e.vertices(s.snapshot()), V)
    s.add_handle([0])
    assert not e.needs_setup(s.snapshot())  # fixed only: the rest mesh, no weights
    np.testing.assert_array_equal(e.vertices(s.snapshot()), V)
    s.add_handle([int(np.argmax(V[F].mean(axis=1)[:, 2]))], fixed=False)
    assert e.needs_setup(s.snapshot())
    s.set_motion(translate=[0, 0, 0.3])
    X = e.vertices(s.snapshot())
    assert not e.needs_setup(s.snapshot())
    top = np.unique(F[s.handles[1].elements])
    np.testing.assert_allclose(X[top], V[top] + [0, 0, 0.3], atol=1e-9)
    with pytest.raises(LieshapeError, match="weights"):
        DeformEngine(V, F, "nope")


def test_tet_session_deforms_like_the_deformer():
    V, T = tet_bar()
    s = HandleSession(V, T)
    z = V[T].mean(axis=1)[:, 2]
    s.add_handle([int(np.argmin(z))])
    s.add_handle([int(np.argmax(z))], fixed=False)
    s.set_motion(axis=[0, 0, 1], angle_deg=200)
    X = DeformEngine(V, T).vertices(s.snapshot())
    Y = Deformer(V, T, s.element_sets(), DEFAULT_HANDLE_WEIGHTS).update(s.motions())
    np.testing.assert_array_equal(X, Y)
    assert s.to_json()["handles"][1]["rotate"]["angle_deg"] == 200


def test_latest_worker_coalesces_and_survives_errors():
    errors = []
    w = LatestWorker(on_error=errors.append)
    gate = threading.Event()
    ran = []
    w.submit("a", gate.wait)
    time.sleep(0.05)
    for i in range(10):
        w.submit("b", lambda i=i: ran.append(i))
    w.submit("c", lambda: 1 / 0)
    gate.set()
    assert w.wait_idle(5)
    assert ran == [9]  # only the latest "b" ran
    assert len(errors) == 1 and isinstance(errors[0], ZeroDivisionError)
    w.submit("d", lambda: ran.append("after"))
    assert w.wait_idle(5) and ran[-1] == "after"
    w.stop()


def test_transfer_duck_typing(small_bar):
    V, F = small_bar

    class Obj:
        def transfer(self, S0, S1, FS, T0, FT):
            return T0 + (S1 - S0).mean(axis=0)

    fn = resolve_transfer(Obj())
    X = run_transfer(fn, V, V + [0, 0, 1], F, V, F)
    np.testing.assert_allclose(X, V + [0, 0, 1])
    assert find_transfer(lambda *a: a[3])[0] is not None
    assert find_transfer(object()) == (None, "object has no transfer callable")
    with pytest.raises(LieshapeError, match="shape"):
        run_transfer(lambda *a: a[3][:3], V, V, F, V, F)
    fn, why = find_transfer()  # lieshape.transfer: whatever its state, never raises
    assert (fn is None) == bool(why)


def test_factory_transfer_sets_up_once_per_pair(small_bar):
    V, F = small_bar
    made = []

    def make(method, S0, FS, T0, FT):
        made.append(method)
        return lambda S1: T0 + (S1 - S0) * (2.0 if method == "double" else 1.0)

    fn = FactoryTransfer(make, ("single", "double"))
    assert fn.method == "single"
    np.testing.assert_allclose(run_transfer(fn, V, V + 1, F, V, F), V + 1)
    np.testing.assert_allclose(run_transfer(fn, V, V + 2, F, V, F), V + 2)
    assert made == ["single"]
    fn.method = "double"
    np.testing.assert_allclose(run_transfer(fn, V, V + 1, F, V, F), V + 2)
    assert made == ["single", "double"]


def test_lieshape_transfer_through_the_tab_contract():
    """When ``lieshape.transfer`` is there, the tab's contract gives its registered-mesh transfer."""
    from lieshape.shapes import twist

    fn, why = find_transfer()
    if fn is None:  # not (yet) importable: the tab shows why instead
        assert why
        return
    V, F = bar(segments=(6, 2, 2))
    P1 = twist(V, np.pi / 2)
    np.testing.assert_allclose(run_transfer(fn, V, P1, F, 2.0 * V + 1.0, F), 2.0 * P1 + 1.0, atol=1e-6)


def test_interpolator_and_pairs(small_bar, tmp_path):
    from lieshape.io.meshes import write_mesh

    V, F = small_bar
    V1 = V + [0, 0, 1.0]
    it = Interpolator(V, V1, F, "linear")
    np.testing.assert_allclose(it(0.5), V + [0, 0, 0.5])
    np.testing.assert_allclose(it(-0.5), V - [0, 0, 0.5])
    write_mesh(tmp_path / "b.obj", V1, F)
    np.testing.assert_allclose(read_pair(tmp_path / "b.obj", F, "rest"), V1)
    write_mesh(tmp_path / "c.obj", *bar(segments=(3, 1, 1)))
    with pytest.raises(LieshapeError, match="connectivity"):
        read_pair(tmp_path / "c.obj", F, "rest")
    with pytest.raises(LieshapeError, match="unknown method"):
        Interpolator(V, V1, F, "nope")


def test_cli_gui_refuses_bad_input(tmp_path, capsys):
    from lieshape.cli.main import main

    assert main(["gui", str(tmp_path / "missing.obj"), "--no-browser"]) == 2
    assert "no such file" in capsys.readouterr().err
    assert main(["gui", "--port", "70000", "--no-browser"]) == 2
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    assert main(["gui", "--handles", str(bad), "--no-browser", "--port", "0"]) == 2
    err = capsys.readouterr().err
    assert "not valid JSON" in err and "Traceback" not in err


class _Event:
    client = None

    def __init__(self, target=None):
        self.target = target


def _ray_at(V, F, f):
    """A ray from outside straight at face f's centroid."""
    c = V[F[f]].mean(axis=0)
    n = np.cross(V[F[f][1]] - V[F[f][0]], V[F[f][2]] - V[F[f][0]])
    o = c + n / np.linalg.norm(n)
    return o, c - o


def test_app_wiring_without_a_browser(tmp_path):
    from viser._gui_handles import UploadedFile

    from lieshape.gui.app import GuiApp
    from lieshape.io.meshes import read_mesh, write_mesh

    V, F = bar(length=2.0, segments=(6, 1, 1))
    z = V[F].mean(axis=1)[:, 2]
    fa, fb = int(np.argmin(z)), int(np.argmax(z))
    app = GuiApp(V, F, name="bar", port=0, transfer=lambda S0, S1, FS, T0, FT: T0 + (S1 - S0).mean(axis=0))
    deform, files, interp, transfer = app.deform_tab, app.files_tab, app.interpolate_tab, app.transfer_tab
    try:
        assert app.click(*_ray_at(V, F, fa)) == fa
        deform.click_mode.value = "new moving handle"
        assert app.click(*_ray_at(V, F, fb)) == fb
        assert [h.fixed for h in app.session.handles] == [True, False]
        assert app.click([9, 9, 9], [1, 0, 0]) is None  # a miss changes nothing
        deform.angle_in.value = 540.0
        deform.translate_in.value = (0.0, 0.0, 0.3)
        deform._on_apply_motion(_Event())
        assert app.wait_idle(60)
        want = Deformer(V, F, app.session.element_sets(), DEFAULT_HANDLE_WEIGHTS).update(app.session.motions())
        np.testing.assert_array_equal(app.vertices, want)
        assert "handles: 2 (1 fixed, 1 moving)" in app.status_text
        assert set(deform._gizmos) == {1}
        # handles JSON out and back in
        files.handles_path.value = str(tmp_path / "h.json")
        files._on_save_handles(_Event())
        saved = json.loads((tmp_path / "h.json").read_text())
        app.session.clear()
        files._on_load_handles(_Event())
        assert app.session.to_json() == saved
        # errors become messages; the app goes on
        files.mesh_path.value = str(tmp_path / "missing.obj")
        app.guard("open")(files._on_open)(_Event())
        assert "no such file" in app.message
        up = UploadedFile(name="junk.obj", content=b"v 0 0 0\nf 1 2 3\n")
        app.guard("upload")(files._on_upload)(_Event(type("T", (), {"value": up})()))
        assert "junk.obj" in app.message and "tmp" not in app.message.split("junk.obj")[0]
        files.handles_path.value = str(tmp_path / "missing.json")
        app.guard("load")(files._on_load_handles)(_Event())
        assert "cannot read" in app.message and len(app.session.handles) == 2
        # interpolation between the rest mesh and the pose
        interp.method.value = "linear"
        interp._on_prepare(_Event())
        assert app.wait_idle(60) and app.view.value == "interpolation"
        interp.t_slider.value = 1.5
        assert app.wait_idle(60)
        np.testing.assert_allclose(interp.result_mesh.node.vertices, V + 1.5 * (want - V), atol=1e-5)
        interp._on_play(_Event())
        t0 = interp.t_slider.value
        time.sleep(0.5)
        interp._on_play(_Event())
        assert interp.t_slider.value != t0
        # transfer: the given callable's result, shown and saved
        write_mesh(tmp_path / "s0.obj", V, F)
        write_mesh(tmp_path / "s1.obj", V + [0, 0, 1], F)
        transfer.source_rest.value, transfer.source_pose.value = str(tmp_path / "s0.obj"), str(tmp_path / "s1.obj")
        transfer._on_transfer(_Event())
        assert app.wait_idle(60) and app.view.value == "transfer"
        np.testing.assert_allclose(transfer.result, V + [0, 0, 1], atol=1e-12)
        transfer.out_path.value = str(tmp_path / "t.obj")
        transfer._on_save(_Event())
        np.testing.assert_allclose(read_mesh(tmp_path / "t.obj")[0], V + [0, 0, 1], atol=1e-12)
        # another mesh: a fresh session
        V2, F2 = tet_bar()
        write_mesh(tmp_path / "tets.vtu", V2, F2)
        files.mesh_path.value = str(tmp_path / "tets.vtu")
        files._on_open(_Event())
        assert app.wait_idle(60)
        assert app.F.shape[1] == 4 and app.session.handles == [] and app.view.value == "deformation"
        deform.click_mode.value = "new fixed handle"
        tris, owner = app.tris, app.owner
        assert app.click(*_ray_at(V2, tris, 0)) == owner[0]
    finally:
        app.stop()


def test_app_without_transfer_says_so():
    from lieshape.gui.app import GuiApp

    V, F = bar(segments=(2, 1, 1))
    app = GuiApp(V, F, port=0, transfer=None)
    try:
        assert app.transfer is None and "no deformation transfer" in app.transfer_why
    finally:
        app.stop()


def test_up_axis_guessed_switched_and_followed_by_new_handles():
    """A y-up mesh is guessed y up; new handles turn about the up axis; the switch changes it at any time."""
    from lieshape.gui.app import GuiApp
    from lieshape.io.up_axis import rotate

    V, F = bar(segments=(6, 1, 1))
    app = GuiApp(rotate(V, "+z", "+y"), F, port=0, transfer=None)
    try:
        assert app.up == "+y" and app.up_pick.value == "+y"
        assert tuple(app.deform_tab.axis_in.value) == (0.0, 1.0, 0.0)
        app.session.add_handle([0], fixed=False)
        np.testing.assert_array_equal(app.session.snapshot()[0].axis, [0, 1, 0])
        app.session.selected = None
        app.up_pick.value = "-x"  # the switch in the page
        app.wait_idle()
        assert app.up == "-x" and tuple(app.deform_tab.axis_in.value) == (-1.0, 0.0, 0.0)
        top = int(np.argmax(V[F].mean(axis=1)[:, 2]))
        app.session.add_handle([top], fixed=False)
        np.testing.assert_array_equal(app.session.snapshot()[1].axis, [-1, 0, 0])
        np.testing.assert_array_equal(app.session.snapshot()[0].axis, [0, 1, 0])  # existing handles keep theirs
        app.set_up("z")
        assert app.up == "+z" and app.up_pick.value == "+z"
    finally:
        app.stop()
    app = GuiApp(V, F, port=0, transfer=None, up="-y")
    try:
        assert app.up == "-y" and tuple(app.deform_tab.axis_in.value) == (0.0, -1.0, 0.0)
    finally:
        app.stop()


def test_save_fields_refuse_paths_no_file_can_be_written_to(tmp_path):
    from lieshape.gui.tab import file_path
    from lieshape.io.meshes import MESH_FORMATS

    (tmp_path / "file.txt").write_text("x")
    (tmp_path / "dir.obj").mkdir()
    for name, words in [("dir.obj", "this is a folder"), ("file.txt/a.obj", "is not a folder"), ("a.abc", "end in")]:
        with pytest.raises(LieshapeError, match=words):
            file_path(str(tmp_path / name), "mesh", MESH_FORMATS)
    assert file_path(str(tmp_path / "new" / "a.obj"), "mesh", MESH_FORMATS) == tmp_path / "new" / "a.obj"
