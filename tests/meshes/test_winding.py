"""lie-winding (meshes.winding) and the quaternion helpers it uses, against scipy and analytic shapes."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from lieshape import shapes
from lieshape.groups import SE3
from lieshape.groups.quaternions import quaternion_matrix, quaternion_multiply, shortest_arc, trace_form
from lieshape.meshes.methods import interpolation
from lieshape.meshes.winding import WindingInterpolation, least_swing_rotations

RNG = np.random.default_rng(7)
TIMES = (0.25, 0.5, 0.75, -0.25, 1.25)


def _random_quaternions(n):
    q = RNG.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def test_quaternion_matrix_and_product_match_scipy():
    a, b = _random_quaternions(50), _random_quaternions(50)
    np.testing.assert_allclose(quaternion_matrix(a), Rotation.from_quat(a).as_matrix(), atol=1e-13)
    expected = (Rotation.from_quat(a) * Rotation.from_quat(b)).as_matrix()
    np.testing.assert_allclose(quaternion_matrix(quaternion_multiply(a, b)), expected, atol=1e-13)


def test_shortest_arc_maps_a_onto_b_by_the_angle_between_them():
    a = RNG.normal(size=(40, 3))
    b = RNG.normal(size=(40, 3))
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    b /= np.linalg.norm(b, axis=1, keepdims=True)
    b[0] = -a[0]  # opposite: a half turn
    b[1] = a[1]  # equal: the identity
    q = shortest_arc(a, b)
    np.testing.assert_allclose(np.einsum("mij,mj->mi", quaternion_matrix(q), a), b, atol=1e-12)
    angle = Rotation.from_quat(q).magnitude()
    np.testing.assert_allclose(angle, np.arccos(np.clip(np.sum(a * b, axis=1), -1, 1)), atol=1e-7)


def test_trace_form_is_horns_quadratic_form():
    q = _random_quaternions(30)
    M = RNG.normal(size=(30, 3, 3))
    lhs = np.einsum("mi,mij,mj->m", q, trace_form(M), q)
    rhs = np.einsum("mij,mij->m", Rotation.from_quat(q).as_matrix(), M)
    np.testing.assert_allclose(lhs, rhs, atol=1e-12)


def test_least_swing_picks_the_pure_turn_about_the_axis():
    # rotations taking b = x onto c = R_z(angle) x: the pure turn about z is one of them, with zero swing
    angle = np.linspace(0.1, 3.0, 12)
    b = np.tile([1.0, 0.0, 0.0], (12, 1))
    c = np.stack([np.cos(angle), np.sin(angle), 0 * angle], axis=1)
    q0 = shortest_arc(b, c)
    tilt = Rotation.from_rotvec(0.7 * c).as_quat()  # another member of the family: q0 turned about c
    q0 = quaternion_multiply(tilt, q0)
    basis = np.stack([q0, quaternion_multiply(np.concatenate([c, np.zeros((12, 1))], 1), q0)], axis=-1)
    q = least_swing_rotations(basis, np.zeros((12, 2, 2)), np.tile([0.0, 0.0, 1.0], (12, 1)))
    np.testing.assert_allclose(Rotation.from_quat(q).as_rotvec(), angle[:, None] * [0, 0, 1], atol=1e-12)


@pytest.mark.parametrize("maker", [shapes.bar, shapes.tet_bar])
def test_ends_and_rigid_motions_are_exact(maker):
    V, F = maker()
    diag = np.linalg.norm(np.ptp(V, axis=0))
    twisted = shapes.twist(V, 3 * np.pi)
    path = WindingInterpolation(V, twisted, F)
    assert np.abs(path(0.0) - V).max() < 1e-10 * diag
    assert np.abs(path(1.0) - twisted).max() < 1e-10 * diag
    # a rigid motion turning by 2.5 rad: every in-between is the screw motion's
    g = np.eye(4)
    g[:3, :3] = Rotation.from_rotvec(2.5 * np.array([0.3, -0.5, 0.81]) / np.linalg.norm([0.3, -0.5, 0.81])).as_matrix()
    g[:3, 3] = [0.4, -1.0, 2.0]
    V1 = V @ g[:3, :3].T + g[:3, 3]
    path = WindingInterpolation(V, V1, F)
    xi = SE3.log(g[None])[0]
    for t in TIMES:
        gt = SE3.exp(t * xi[None])[0]
        assert np.abs(path(t) - (V @ gt[:3, :3].T + gt[:3, 3])).max() < 1e-9 * diag


@pytest.mark.parametrize(
    "maker, kind, angle, bound_pct",
    [
        (shapes.bar, "twist", 3 * np.pi, 0.15),  # measured 0.072
        (shapes.cylinder, "twist", 3 * np.pi, 0.05),  # 0.012
        (shapes.tet_bar, "twist", 3 * np.pi, 0.3),  # 0.209
        (shapes.cylinder, "bend", 1.5 * np.pi, 0.1),  # 0.039
        (shapes.tet_bar, "bend", 1.5 * np.pi, 0.4),  # 0.246
    ],
)
def test_analytic_in_betweens(maker, kind, angle, bound_pct):
    V, F = maker()
    deform = getattr(shapes, kind)
    diag = np.linalg.norm(np.ptp(V, axis=0))
    path = interpolation(V, deform(V, angle), F, "lie-winding")
    err = max(np.linalg.norm(path(t) - deform(V, t * angle), axis=1).max() for t in TIMES) / diag
    assert 100 * err < bound_pct
    if kind == "twist":
        assert path.wound.all()


def test_lie_unwrap_fails_where_winding_holds():
    # the reason for the method: a 3 pi twist of the bar, the previous best method is off by ~2 %
    V, F = shapes.bar()
    diag = np.linalg.norm(np.ptp(V, axis=0))
    twisted = shapes.twist(V, 3 * np.pi)
    truth = shapes.twist(V, 1.5 * np.pi)
    assert np.linalg.norm(interpolation(V, twisted, F, "lie-unwrap")(0.5) - truth, axis=1).max() > 0.01 * diag
    assert np.linalg.norm(interpolation(V, twisted, F, "lie-winding")(0.5) - truth, axis=1).max() < 0.002 * diag


def test_anchor_chooses_the_end_that_stays():
    # twisted by 2 pi both ends are unchanged; anchored at the far end, the far end stays and the near end turns
    V, F = shapes.bar()
    diag = np.linalg.norm(np.ptp(V, axis=0))
    far = np.flatnonzero(V[F].mean(axis=1)[:, 2] > 3.99)
    path = WindingInterpolation(V, shapes.twist(V, 2 * np.pi), F, anchor=far[:1])
    for t in (0.25, 0.5):
        spun = shapes.twist(V, 2 * np.pi * t) @ Rotation.from_rotvec([0, 0, -2 * np.pi * t]).as_matrix().T
        assert np.linalg.norm(path(t) - spun, axis=1).max() < 0.005 * diag


def test_no_windings_without_a_consistent_twist():
    # a crumpled target (random vertex noise as large as the elements): no smooth twist field, so no windings,
    # and every element follows its geodesic; ends still exact
    V, F = shapes.bar(segments=(12, 3, 3))
    V1 = V + 0.08 * RNG.normal(size=V.shape)
    path = WindingInterpolation(V, V1, F)
    assert not path.wound.any()
    assert np.abs(path(1.0) - V1).max() < 1e-9
    assert np.isfinite(path(0.5)).all()


@pytest.mark.parametrize("maker", [shapes.bar, shapes.tet_bar])
def test_fused_kernel_matches_the_numpy_reference(maker):
    V, F = maker()
    path = WindingInterpolation(V, shapes.bend(shapes.twist(V, 3 * np.pi), 0.5 * np.pi), F)
    assert path.placed.any() and not path.placed.all() and (path.delta != 0).any()  # every branch of the kernel
    assert path._fused
    for t in (0.3, -0.25, 1.25):
        np.testing.assert_allclose(path.corners(t), path.corners_reference(t), atol=1e-12)
        np.testing.assert_allclose(
            path(t),
            path.reconstructor(path.corners_reference(t), translation_weights=path.translation_weights),
            atol=1e-11,
        )


@pytest.mark.parametrize("maker", [shapes.bar, shapes.tet_bar])
def test_fused_frame_gives_the_same_bits_at_any_thread_count(maker):
    from _threads import same_bits_at_1_and_more_threads

    V, F = maker(segments=(40, 5, 5)) if maker is shapes.bar else maker(segments=(40, 3, 3))
    V1 = shapes.bend(shapes.twist(V, 3 * np.pi), 0.5 * np.pi)
    shift = np.array([0.0, 3.0, 0.0])  # two components to place
    V2, V12, F2 = np.vstack([V, V + shift]), np.vstack([V1, V1 + shift]), np.vstack([F, F + len(V)])
    path = WindingInterpolation(V2, V12, F2)
    assert path._fused and len(F2) > 2 * 1024  # several chunks of the kernel
    same_bits_at_1_and_more_threads(lambda: (path(0.3), path.corners(1.25)))


@pytest.mark.data("meshes/armadillo-86k.obj")
def test_real_mesh_twisted_one_and_a_half_turns():
    # the armadillo (86k faces) twisted by 3 pi about its vertical axis: its faces have every orientation, so the
    # rotations must come from directions perpendicular to the axis (an edge off the cross-section turns by up to a
    # radian more); lie-unwrap is off by 66 % here
    from lieshape.io.data import data_dir
    from lieshape.io.meshes import read_mesh

    V, F = read_mesh(data_dir() / "meshes" / "armadillo-86k.obj")
    V = V - V.mean(axis=0)
    diag = np.linalg.norm(np.ptp(V, axis=0))
    interp = WindingInterpolation(V, shapes.twist(V, 3 * np.pi, axis="y"), F)
    assert interp.wound.all()
    for t in (0.5, 1.25):  # measured 0.127 % at worst over t = 0.25 ... 1.25
        assert np.linalg.norm(interp(t) - shapes.twist(V, 3 * np.pi * t, axis="y"), axis=1).max() < 0.003 * diag


def test_a_few_garbage_elements_do_not_cost_the_windings():
    # six vertices of a 3 pi twisted bar thrown about: their faces' twist angles are garbage and the first
    # unwrapping jumps there; unwrapped again around them and filled in, the rest keeps its one and a half turns
    # (before: no windings at all, 17.7 % off)
    rng = np.random.default_rng(3)
    V, F = shapes.bar(segments=(60, 6, 6))
    diag = np.linalg.norm(np.ptp(V, axis=0))
    V1 = shapes.twist(V, 3 * np.pi)
    bad = rng.choice(np.flatnonzero(np.abs(V[:, 2] - 2.6) < 0.3), 6, replace=False)
    V1[bad] += 0.15 * rng.normal(size=(len(bad), 3))
    path = WindingInterpolation(V, V1, F)
    assert path.wound.all()
    clean = np.setdiff1d(np.arange(len(V)), bad)
    for t in (0.25, 0.5, 0.75):  # measured 0.88 % at worst, next to the thrown vertices
        assert np.linalg.norm(path(t)[clean] - shapes.twist(V, 3 * np.pi * t)[clean], axis=1).max() < 0.015 * diag


@pytest.mark.data("sumner/horse-poses/horse_ref.obj", "sumner/horse-poses/horse-10.obj")
def test_large_pose_change_folds_no_face_on_the_way():
    # horse_ref -> horse-10 (Sumner's poses): the second-order term's twist model does not apply there (corners would
    # "turn" by up to 9 rad); before it was bounded, the smallest face shrank to 64 % of its area at t = 0.1 and 17 %
    # at t = 0.5 (the target keeps 15.5 %). Now it shrinks steadily: never more than 0.12 below the straight line
    # from 1 to the target's 15.5 % (measured 0.89, 0.79, ..., 0.22; lie's path: 0.40 at t = 0.5, below that line)
    from lieshape.io.data import data_dir
    from lieshape.io.meshes import read_mesh

    folder = data_dir() / "sumner" / "horse-poses"
    V0, F = read_mesh(folder / "horse_ref.obj")
    V1, _ = read_mesh(folder / "horse-10.obj")
    path = WindingInterpolation(V0, V1, F)

    def smallest_area_ratio(X):
        a0 = np.linalg.norm(np.cross(V0[F[:, 1]] - V0[F[:, 0]], V0[F[:, 2]] - V0[F[:, 0]]), axis=1)
        a1 = np.linalg.norm(np.cross(X[F[:, 1]] - X[F[:, 0]], X[F[:, 2]] - X[F[:, 0]]), axis=1)
        return (a1 / a0).min()

    target = smallest_area_ratio(V1)
    for t in np.linspace(0.1, 0.9, 9):
        assert smallest_area_ratio(path(t)) >= (1 - t) + t * target - 0.12


def test_inverted_target_elements_are_refused_by_name():
    from lieshape.errors import DegenerateElementError

    V, T = shapes.tet_bar(segments=(4, 2, 2))
    V1 = V.copy()
    V1[T[5, 0]] = 2 * V[T[5]].mean(axis=0)[None] - V[T[5, 0]]  # push one corner through its opposite face region
    bad = np.flatnonzero(np.einsum("ij,ij->i", np.cross(V1[T[:, 1]] - V1[T[:, 0]], V1[T[:, 2]] - V1[T[:, 0]]),
                                   V1[T[:, 3]] - V1[T[:, 0]]) <= 0)  # fmt: skip
    assert 5 in bad
    with pytest.raises(DegenerateElementError, match=rf"{len(bad)} of {len(T)} tetrahedra"):
        WindingInterpolation(V, V1, T)


def test_bend_past_two_pi_is_held_at_its_end():
    # a thin cylinder bent into 1.5 turns: the rotation axis is across the tube, so "the ends along the axis" would be
    # the tube's sides, where the band bent by exactly 2 pi is as still as the held end; the held end is looked for
    # along the direction the angle grows (the tube's length) instead
    V, F = shapes.cylinder(rings=80, radius=0.2)
    diag = np.linalg.norm(np.ptp(V, axis=0))
    path = WindingInterpolation(V, shapes.bend(V, 3 * np.pi), F)
    for t in (0.25, 0.5, 1.25):  # measured 0.02 %; with the anchor at the 2 pi band: 85 %
        assert np.linalg.norm(path(t) - shapes.bend(V, 3 * np.pi * t), axis=1).max() < 0.002 * diag


def test_a_lone_element():
    # no neighbours: no angle gradient, and the straight stretch of one scaled and moved triangle is linear blending
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    path = WindingInterpolation(V, 2 * V + 1, np.array([[0, 1, 2]]))
    np.testing.assert_allclose(path(0.5), 1.5 * V + 0.5, atol=1e-12)


@pytest.mark.parametrize(
    "mesh",
    [
        lambda: shapes.bar(segments=(30, 3, 3)),
        lambda: shapes.capsule(rings=12),
        lambda: shapes.tet_bar(segments=(8, 2, 2)),
    ],
)
def test_angle_gradient_kernel_matches_the_scatter_add_reference(mesh):
    """The compiled 2-ring moments give the numpy scatter-add reference's gradients bit for bit."""
    from lieshape.meshes.dual_graph import dual_graph
    from lieshape.meshes.winding import angle_gradient, angle_gradient_reference

    V, F = mesh()
    C = V[F].mean(axis=1)
    values = np.sin(3 * C[:, 2]) + C[:, 0] * C[:, 1]
    A = dual_graph(F)
    got = angle_gradient(values, C, A)
    assert np.array_equal(got, angle_gradient_reference(values, C, A))
    assert np.abs(got).max() > 0.1


def _maps_and_directions(m):
    """Per element a linear map J (rotations about random axes, up to pi, times stretches near the identity), a unit
    direction b and a unit axis a; the first rows are the edge cases: J b = -b (the shortest arc's half turn, for b
    along x and along y), b along a (no swing criterion), J the identity."""
    from lieshape.groups.se3 import so3_exp

    w = RNG.normal(size=(m, 3))
    w *= (RNG.uniform(0, np.pi, m) / np.linalg.norm(w, axis=1))[:, None]
    J = so3_exp(w) @ (np.eye(3) + 0.2 * RNG.normal(size=(m, 3, 3)))
    b = RNG.normal(size=(m, 3))
    a = RNG.normal(size=(m, 3))
    b[:2] = [[1.0, 0, 0], [0, 1.0, 0]]
    J[:2] = so3_exp(np.array([[0, 0, np.pi], [np.pi, 0, 0]]))  # half turns taking b onto -b
    b[2], a[2] = [0, 0, 1.0], [0, 0, 1.0]
    J[3] = np.eye(3)
    return J, b / np.linalg.norm(b, axis=1, keepdims=True), a / np.linalg.norm(a, axis=1, keepdims=True)


def test_least_swing_kernel_matches_the_numpy_reference():
    """The compiled least-swing pass gives the numpy reference's rotations (q and -q are one rotation: compared as
    matrices) on generic maps and at the shortest arc's half turn."""
    from lieshape.meshes._winding_kernel import least_swing
    from lieshape.meshes.winding import TIE_WEIGHT, least_swing_reference

    J, b, a = _maps_and_directions(400)
    want = least_swing_reference(b, J, a)
    got = least_swing(b, J, a, TIE_WEIGHT, np.empty((len(b), 4)))
    assert np.allclose(np.linalg.norm(got, axis=1), 1.0, atol=1e-14) and (got[:, 3] >= 0).all()
    np.testing.assert_allclose(quaternion_matrix(got), quaternion_matrix(want), atol=1e-12)
    c = np.einsum("mij,mj->mi", J, b)
    c /= np.linalg.norm(c, axis=1, keepdims=True)
    np.testing.assert_allclose(np.einsum("mij,mj->mi", quaternion_matrix(got), b), c, atol=1e-12)  # b onto c


@pytest.mark.parametrize("tri", [True, False])
def test_winding_frames_kernel_matches_the_group_operations(tri):
    """Steps 3, 4, 6 of lie-winding in one compiled pass against numpy's so3_exp / so3_log / SE3.log: the swing
    log(R_a(-phi) R(q)), the stretch Q^T J (normal column replaced for triangles), the centroid's screw."""
    from lieshape.groups.se3 import so3_exp, so3_log
    from lieshape.meshes._winding_kernel import winding_frames

    m = 300
    J, n, a = _maps_and_directions(m)
    q = _random_quaternions(m)
    q = np.where(q[:, 3:4] < 0, -q, q)
    phi, shift = RNG.uniform(-np.pi, np.pi, m), RNG.uniform(-0.3, 0.3, m)
    c0, c1 = RNG.normal(size=(m, 3)), RNG.normal(size=(m, 3))
    normals = n if tri else np.empty((0, 3))
    swing, U, xi = winding_frames(q, a, phi, shift, J, normals, c0, c1, np.empty((m, 3)), np.empty((m, 3, 3)),
                                  np.empty((m, 6)))  # fmt: skip
    Q = so3_exp(shift[:, None] * a) @ quaternion_matrix(q)
    np.testing.assert_allclose(swing, so3_log(so3_exp(-(phi + shift)[:, None] * a) @ Q), atol=1e-12)
    if tri:
        J = J + np.einsum("mi,mj->mij", np.einsum("mij,mj->mi", Q - J, n), n)
    np.testing.assert_allclose(U, np.swapaxes(Q, 1, 2) @ J, atol=1e-12)
    g = np.zeros((m, 4, 4))
    g[:, :3, :3], g[:, :3, 3], g[:, 3, 3] = Q, c1 - np.einsum("mij,mj->mi", Q, c0), 1.0
    np.testing.assert_allclose(xi, SE3.log(g), atol=1e-12)
