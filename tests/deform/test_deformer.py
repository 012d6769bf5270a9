"""The deformer of Alg. 1: handles land exactly, angles past 180 degrees are kept, the handles JSON schema."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lieshape import shapes
from lieshape.deform.deformer import Deformer
from lieshape.deform.handles import Motion, parse_handles
from lieshape.errors import LieshapeError


def bar_with_end_handles():
    V, F = shapes.bar(segments=(30, 4, 4))
    z = V[F].mean(axis=1)[:, 2]
    bottom, top = np.flatnonzero(z < 0.02), np.flatnonzero(z > 3.98)
    w = np.clip(z / 4.0, 0.0, 1.0)
    return V, F, bottom, top, np.stack([1.0 - w, w], axis=1)  # weights linear along the bar (independent of BBW)


def twist_motion(angle_deg):
    return Motion(rotation=np.radians(angle_deg) * np.array([0.0, 0.0, 1.0]), center=np.array([0.0, 0.0, 4.0]))


def ring_angle(V, X, z0):
    """Mean turn (radians, unwrapped relative to the rest) of the vertices at height z0."""
    sel = np.abs(V[:, 2] - z0) < 1e-9
    a0 = np.arctan2(V[sel, 1], V[sel, 0])
    a1 = np.arctan2(X[sel, 1], X[sel, 0])
    return np.angle(np.mean(np.exp(1j * (a1 - a0))))


@pytest.mark.parametrize("angle", [90, 360, 540])
def test_handles_land_exactly_and_whole_turns_are_kept(angle):
    V, F, bottom, top, W = bar_with_end_handles()
    d = Deformer(V, F, [bottom, top], weights=W)
    X = d.update([Motion(fixed=True), twist_motion(angle)])
    diag = np.linalg.norm(V.max(0) - V.min(0))
    T = twist_motion(angle).matrix()
    top_v = np.unique(F[top])
    assert np.abs(X[top_v] - (V[top_v] @ T[:3, :3].T + T[:3, 3])).max() <= 1e-9 * diag
    bottom_v = np.unique(F[bottom])
    assert np.abs(X[bottom_v] - V[bottom_v]).max() <= 1e-9 * diag
    # the bar follows the analytic twist by the whole angle (not the short way round)
    assert np.linalg.norm(X - shapes.twist(V, np.radians(angle)), axis=1).max() <= 0.04 * diag
    # the middle section has turned by half the angle: 270 degrees for 540 (the short way would give -90)
    half = np.radians(angle) / 2
    assert abs(np.angle(np.exp(1j * (ring_angle(V, X, 2.0) - half)))) < np.radians(10)


def test_fraction_of_the_motion_and_direct_tangent():
    V, F, bottom, top, W = bar_with_end_handles()
    d = Deformer(V, F, [bottom, top], weights=W)
    np.testing.assert_allclose(d.update([Motion(fixed=True), twist_motion(540)], t=0.0), V, atol=1e-12)
    X = d.update([Motion(fixed=True), twist_motion(540)], t=0.5)
    assert np.linalg.norm(X - shapes.twist(V, np.radians(270)), axis=1).max() < 0.04 * np.linalg.norm(np.ptp(V, 0))
    # a tangent given directly (footnote 2 of sec. 3.4): rotation part -angle * axis
    tangent = np.zeros(9)
    tangent[2] = -np.radians(540)
    Xt = d.update([Motion(fixed=True), Motion(tangent=tangent)])
    assert abs(np.angle(np.exp(1j * (ring_angle(V, Xt, 2.0) - np.radians(270))))) < np.radians(10)


def test_translation_only_handle_and_refinement_keeps_handles():
    V, F = shapes.spiky_plane()
    x = V[F].mean(axis=1)[:, 0]
    left, right = np.flatnonzero(x < -0.9), np.flatnonzero(x > 0.9)
    s = np.clip((x + 1.0) / 2.0, 0, 1)
    d = Deformer(V, F, [left, right], weights=np.stack([1 - s, s], 1))
    lift = [Motion(fixed=True), Motion(translation=np.array([0.0, 0.0, 0.8]))]
    X0 = d.update(lift)
    X2 = d.update(lift, refine=2)
    hv = np.unique(F[right])
    np.testing.assert_allclose(X2[hv], V[hv] + [0, 0, 0.8], atol=1e-9)
    assert np.abs(X2 - X0).max() > 1e-3  # refinement changes the free part


def test_handles_json_schema_errors_name_the_field():
    turn = {"faces": [5], "rotate": {"axis": [0, 0, 1], "angle_deg": 540}, "translate": [0, 0, 1]}
    good = {"handles": [{"faces": [0, 1], "fixed": True}, turn]}
    hs = parse_handles(good, 10, 9, centroid=lambda el: np.zeros(3))
    assert hs[0].motion.fixed and np.isclose(np.linalg.norm(hs[1].motion.rotation), 3 * np.pi)
    cases = [
        ({"handles": []}, "at least one"),
        (
            {"handles": [{"faces": [99], "fixed": True}]},
            "handles[0].faces: face indices are out of range for this mesh",
        ),
        ({"handles": [{"faces": [2.7], "fixed": True}]}, "handles[0].faces: expected a non-empty list of integer"),
        ({"handles": [{"faces": [1], "fixed": "no"}]}, "handles[0].fixed: expected true or false"),
        (
            {"handles": [{"faces": [1], "rotate": {"axis": [1, 0, 0], "angle_deg": 1e300}}]},
            "angle_deg: 1e.300 out of range",
        ),
        ({"handles": [{"faces": [1], "rotate": {"axis": [0, 0, 0], "angle_deg": 5}}]}, "rotate.axis"),
        ({"handles": [{"faces": [1], "rotate": {"axis": [0, 0, 1]}}]}, "handles[0].rotate"),
        ({"handles": [{"faces": [1], "matrix": [[1, 0], [0, 1]]}]}, "handles[0].matrix"),
        ({"handles": [{"faces": [1], "tangent": [0, 1]}]}, "handles[0].tangent"),
        ({"handles": [{"faces": [1], "spin": 3}]}, "unknown field 'spin'"),
        ({"handles": [{"faces": [1]}]}, "no motion"),
    ]
    for data, needle in cases:
        with pytest.raises(LieshapeError, match=needle.replace("[", r"\[").replace("]", r"\]")):
            parse_handles(json.loads(json.dumps(data)), 10, 9)


def test_cli_deform_file_frames_and_arap(tmp_path, capsys):
    from lieshape.cli.main import main
    from lieshape.io.meshes import read_mesh, write_mesh

    V, F = shapes.bar(segments=(20, 3, 3))
    write_mesh(tmp_path / "bar.obj", V, F)
    z = V[F].mean(axis=1)[:, 2]
    spec = {"handles": [{"faces": np.flatnonzero(z < 0.05).tolist(), "fixed": True},
                        {"faces": np.flatnonzero(z > 3.95).tolist(),
                         "rotate": {"axis": [0, 0, 1], "angle_deg": 540, "center": [0, 0, 4]}}]}  # fmt: skip
    (tmp_path / "h.json").write_text(json.dumps(spec))
    base = ["deform", str(tmp_path / "bar.obj"), "--handles", str(tmp_path / "h.json")]
    assert main(base + ["-o", str(tmp_path / "out.obj"), "--weights-cache", str(tmp_path / "cache")]) == 0
    X, F2 = read_mesh(tmp_path / "out.obj")
    np.testing.assert_array_equal(F2, F)
    top = np.unique(F[spec["handles"][1]["faces"]])
    T = twist_motion(540).matrix()
    np.testing.assert_allclose(X[top], V[top] @ T[:3, :3].T + T[:3, 3], atol=1e-9)
    assert len(list((tmp_path / "cache").iterdir())) == 1  # weights cached per (mesh, handles)
    assert main(base + ["--frames", "3", "-o", str(tmp_path / "frames")]) == 0
    listing = json.loads((tmp_path / "frames" / "frames.json").read_text())["frames"]
    assert [f["t"] for f in listing] == [0.0, 0.5, 1.0]
    np.testing.assert_allclose(read_mesh(tmp_path / "frames" / "frame_0000.obj")[0], V, atol=1e-9)
    assert main(base + ["--method", "arap", "-o", str(tmp_path / "arap.obj")]) == 0
    write_mesh(tmp_path / "ex1.obj", shapes.bend(V, 0.4), F)
    write_mesh(tmp_path / "ex2.obj", shapes.bend(V, 0.8), F)
    dd = ["--data-driven", str(tmp_path / "ex1.obj"), str(tmp_path / "ex2.obj"), "--components", "1", "--blend", "0.5"]
    assert main(base + dd + ["--method", "lie-refined", "-o", str(tmp_path / "dd.obj")]) == 0
    too_many = ["--data-driven", str(tmp_path / "ex1.obj"), "--components", "3", "-o", str(tmp_path / "y.obj")]
    assert main(base + too_many) == 2
    assert "--components" in capsys.readouterr().err
    (tmp_path / "bad.json").write_text('{"handles": [{"faces": [0], "rotate": {"axis": [0, 0, 1]}}]}')
    assert main(["deform", str(tmp_path / "bar.obj"), "--handles", str(tmp_path / "bad.json"), "-o",
                 str(tmp_path / "x.obj")]) == 2  # fmt: skip
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bad.json" in err[0] and "handles[0].rotate" in err[0]
    assert not (tmp_path / "x.obj").exists()


def test_tet_mesh_deformation_with_tet_handles():
    V, T = shapes.tet_bar(segments=(16, 3, 3))
    z = V[T].mean(axis=1)[:, 2]
    bottom, top = np.flatnonzero(z < 0.15), np.flatnonzero(z > 3.85)
    d = Deformer(V, T, [bottom, top], weights="biharmonic")
    X = d.update([Motion(fixed=True), twist_motion(540)])
    tv = np.unique(T[top])
    M = twist_motion(540).matrix()
    np.testing.assert_allclose(X[tv], V[tv] @ M[:3, :3].T + M[:3, 3], atol=1e-9)
    vol = np.einsum("ni,ni->n", np.cross(X[T[:, 1]] - X[T[:, 0]], X[T[:, 2]] - X[T[:, 0]]), X[T[:, 3]] - X[T[:, 0]])
    assert (vol > 0).all()  # no inverted tets
    assert abs(np.angle(np.exp(1j * (ring_angle(V, X, 2.0) - np.radians(270))))) < np.radians(15)


def test_data_driven_projection_pulls_towards_the_examples():
    from lieshape.deform.data_driven import DeformationSpace

    V, F, bottom, top, W = bar_with_end_handles()
    examples = [shapes.bend(V, a) for a in (0.3, 0.6, 0.9)]  # bending only
    space = DeformationSpace.learn(V, F, examples, components=1)
    D = space.mean + 0.7 * space.directions[0].reshape(space.mean.shape)
    np.testing.assert_allclose(space.project(D), D, atol=1e-9)  # inside the space: unchanged
    d = Deformer(V, F, [bottom, top], weights=W)
    twist = [Motion(fixed=True), twist_motion(90)]
    X_free = d.update(twist)
    X_proj = d.update(twist, space=space, blend=1.0)
    X_half = d.update(twist, space=space, blend=0.5)
    assert np.abs(X_proj - X_free).max() > 1e-3 and np.abs(X_half - X_free).max() > 1e-4
    hv = np.unique(F[top])
    np.testing.assert_allclose(X_proj[hv], X_free[hv], atol=1e-9)  # handles stay hard constraints
    np.testing.assert_allclose(d.update(twist, space=space, blend=0.0), X_free, atol=1e-12)


# ---- the fused real-time path (deform._fast_update) against Alg. 1 from the group operations ----------------------


def group_reference(d: Deformer, motions, t: float = 1.0) -> np.ndarray:
    """Alg. 1 built from the group operations: every element's tangent (a handle's elements their own, the others
    D = W d with d_k the mean over handle k), exp from the base element, decode, Poisson with the handle vertices
    at their targets (a tangent handle's vertices at the mean of its elements' corners)."""
    from lieshape.elements import decode
    from lieshape.meshes import MeshTangent, PoissonReconstructor

    tangents = d.handle_tangents(motions, t)
    D = d.W @ np.stack([x.mean(axis=0) for x in tangents])
    for h, x in zip(d.handles, tangents, strict=True):
        D[h] = x
    corners = decode(MeshTangent(d.group, d.base, D).at(1.0))
    target = np.zeros((len(d.V), 3))
    for h, m in zip(d.handles, motions, strict=True):
        hv = np.unique(d.F[h])
        if m.tangent is not None:
            acc = np.zeros((len(d.V), 3))
            np.add.at(acc, d.F[h].ravel(), corners[h].reshape(-1, 3))
            target[hv] = acc[hv] / np.bincount(d.F[h].ravel(), minlength=len(d.V))[hv, None]
        else:
            T = np.eye(4) if m.fixed else m.matrix(t)
            target[hv] = d.V[hv] @ T[:3, :3].T + T[:3, 3]
    constrained = np.unique(np.concatenate([np.unique(d.F[h]) for h in d.handles]))
    return PoissonReconstructor(d.V, d.F, constrained)(corners, target[constrained])


def _three_handle_bar(kind, fine=False):
    if fine:  # colours of more than one chunk (_fast_update._CHUNK): the kernels' parallel loops
        V, F = shapes.bar(segments=(200, 6, 6)) if kind == "tri" else shapes.tet_bar(segments=(80, 6, 6))
    else:
        V, F = shapes.bar(segments=(30, 4, 4)) if kind == "tri" else shapes.tet_bar(segments=(16, 3, 3))
    z = V[F].mean(axis=1)[:, 2]
    handles = [np.flatnonzero(z < 0.15), np.flatnonzero(np.abs(z - 2.0) < 0.1), np.flatnonzero(z > 3.85)]
    return V, F, Deformer(V, F, handles, weights="biharmonic")


def _motion_sets(dim):
    shear = np.zeros(dim)
    shear[:3] = [0.4, -0.3, 4.0]  # past 180 degrees, with shear and scale parts: the general kernel
    shear[6:] = np.linspace(-0.2, 0.25, dim - 6)
    A = np.eye(4)
    A[:3] = [[1.1, 0.2, 0.0, 0.1], [0.0, 0.9, 0.1, 0.0], [0.05, 0.0, 1.2, 0.3]]
    return {
        "rigid": [Motion(fixed=True), Motion(translation=np.array([0.3, 0.0, 0.1])), twist_motion(540)],
        "tangent": [Motion(fixed=True), Motion(tangent=shear), twist_motion(-400)],
        "matrix": [Motion(fixed=True), Motion(affine=A), twist_motion(200)],
        "huge-angle": [Motion(fixed=True), twist_motion(90), Motion(rotation=np.array([0.0, 3e6, 0.0]))],
    }


@pytest.mark.parametrize("kind", ["tri", "tet"])
@pytest.mark.parametrize("case", ["rigid", "tangent", "matrix", "huge-angle"])
def test_fast_update_equals_the_group_reference(kind, case):
    V, F, d = _three_handle_bar(kind)
    diag = np.linalg.norm(np.ptp(V, axis=0))
    motions = _motion_sets(d.group.dim)[case]
    for t in (1.0, 0.4):
        X = d.update(motions, t)
        assert np.abs(X - group_reference(d, motions, t)).max() <= 1e-12 * diag
        assert np.abs(X - d.update_reference(motions, t)).max() <= 1e-12 * diag
        for h, m in zip(d.handles, motions, strict=True):  # rigidly moved handles land exactly
            if m.tangent is None:
                hv = np.unique(F[h])
                T = np.eye(4) if m.fixed else m.matrix(t)
                np.testing.assert_array_equal(X[hv], V[hv] @ T[:3, :3].T + T[:3, 3])


@pytest.mark.parametrize("kind", ["tri", "tet"])
def test_fast_rigid_and_general_kernels_agree(kind):
    pytest.importorskip("numba")
    V, F, d = _three_handle_bar(kind)
    assert d._fast is not None
    motions = _motion_sets(d.group.dim)["rigid"]
    dk = d._fast_dk(motions, 1.0)
    values = d._handle_values(motions, 1.0, None, dk)
    rigid, general = d._fast.rhs(dk, values, "rigid"), d._fast.rhs(dk, values, "general")
    assert np.abs(rigid - general).max() <= 1e-13 * np.abs(general).max()
    with pytest.raises(ValueError):
        d._fast.rhs(_motion_sets(d.group.dim)["tangent"][1].tangent[None].repeat(3, 0), values, "rigid")


@pytest.mark.parametrize("kind", ["tri", "tet"])
@pytest.mark.parametrize("case", ["rigid", "tangent"])
def test_fast_update_gives_the_same_bits_at_any_thread_count(kind, case):
    from _threads import same_bits_at_1_and_more_threads
    from lieshape.deform._fast_update import _CHUNK

    V, F, d = _three_handle_bar(kind, fine=True)
    assert np.diff(d._fast._bounds).max() > _CHUNK and np.diff(d._fast._chunks).max() >= 2
    motions = _motion_sets(d.group.dim)[case]
    dk = d._fast_dk(motions, 1.0)
    values = d._handle_values(motions, 1.0, None, dk)
    kernels = ("rigid", "general") if case == "rigid" else ("general",)
    same_bits_at_1_and_more_threads(lambda: (*(d._fast.rhs(dk, values, k) for k in kernels), d.update(motions)))


def test_fast_rotation_coefficients_match_libm():
    pytest.importorskip("numba")
    from lieshape.deform import _fast_update as fu

    rng = np.random.default_rng(0)
    n = fu._CHUNK
    special = np.pi / 2 * np.arange(0, 40)  # the quadrant boundaries of the reduction, and the branch at 1
    theta = np.concatenate([special, special + 1e-12, [0.0, 1e-9, 1.0 - 1e-15, 1.0, 1.0 + 1e-15, 9e4]])
    theta = np.concatenate([theta, rng.uniform(0, 20, n - len(theta) - 100), rng.uniform(0, 2e5, 100)])
    axis = rng.normal(size=(n, 3))
    w = theta[:, None] * axis / np.linalg.norm(axis, axis=1, keepdims=True)
    fast, libm = np.zeros(6 * n), np.zeros(6 * n)
    fast[: 3 * n] = libm[: 3 * n] = w.T.ravel()
    fu._rot_coeffs(fast)
    fu._rot_coeffs_libm(libm)
    assert np.abs(fast[3 * n :] - libm[3 * n :]).max() <= 1e-15


def test_component_without_handle_takes_the_generic_path():
    V, F, bottom, top, W = bar_with_end_handles()
    V2, F2 = np.concatenate([V, V + [3.0, 0.0, 0.0]]), np.concatenate([F, F + len(V)])
    d = Deformer(V2, F2, [bottom, top], weights=np.concatenate([W, W]))
    assert d._fast is None  # the second bar's translation is placed by the reconstructor, not pinned
    motions = [Motion(fixed=True), twist_motion(540)]
    np.testing.assert_array_equal(d.update(motions), d.update_reference(motions))
    np.testing.assert_allclose(d.update(motions)[: len(V)], Deformer(V, F, [bottom, top], W).update(motions), atol=1e-9)


def test_handles_doctests():
    import doctest

    from lieshape.deform import handles

    result = doctest.testmod(handles, raise_on_error=False)
    assert result.attempted > 0 and result.failed == 0


def test_handles_holding_every_vertex_are_refused_before_the_solver():
    from lieshape.deform.deformer import Deformer
    from lieshape.errors import LieshapeError
    from lieshape.shapes import bar

    V, F = bar(segments=(4, 1, 1))
    with pytest.raises(LieshapeError, match="every vertex"):
        Deformer(V, F, [np.arange(len(F) // 2), np.arange(len(F) // 2, len(F))], weights="biharmonic")


def test_extreme_handle_motions_finite_or_one_clear_error():
    """issue 15: an angle of 1e300 degrees, a translation of 1e308 or a shear/scale tangent of norm 800 gave NaN
    vertices with exit 0. Now: finite where the kernels can represent the result, a LieshapeError otherwise."""
    from lieshape.errors import UnrepresentableError

    V, F, bottom, top, W = bar_with_end_handles()
    d = Deformer(V, F, [bottom, top], weights=W)
    fixed = Motion(fixed=True)
    with pytest.raises(LieshapeError, match="rotation angle"):
        d.update([fixed, twist_motion(1e300)])
    big_turn = d.update([fixed, twist_motion(1e12)])  # ~2.8e9 turns: a rotation still, and finite
    assert np.isfinite(big_turn).all()
    with pytest.raises(UnrepresentableError):
        d.update([fixed, Motion(translation=np.array([1e308, 0.0, 0.0]))])
    assert np.isfinite(d.update([fixed, Motion(translation=np.array([1e150, 0.0, 0.0]))])).all()
    shear = np.zeros(9)
    shear[6] = 800.0  # an off-diagonal shear of 800: entries 800, representable
    assert np.isfinite(d.update([fixed, Motion(tangent=shear)])).all()
    scale = np.zeros(9)
    scale[8] = -800.0  # the handle's elements scaled by e^800: not representable
    with pytest.raises(UnrepresentableError):
        d.update([fixed, Motion(tangent=scale)])
    with pytest.raises(LieshapeError):
        d.update([fixed, twist_motion(90)], t=float("nan"))
