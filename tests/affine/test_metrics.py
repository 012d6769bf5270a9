"""Metrics of affine interpolation paths: ARA (Rossignac & Vinacua 2011), sample grids, volume ratio."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
from scipy.spatial.transform import Rotation

from _maps import affine, rz, shear_xy
from lieshape.affine.baselines import alexa_path, polar_path, sam_path, sumner_path
from lieshape.affine.metrics import average_relative_acceleration, tetrahedron_grid, triangle_grid, volume_ratio

I4 = np.eye(4)
TRIANGLE = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.35, 0.8, 0.0]])
TET = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.2, 0.3, 1.0]])
POSES = (np.arange(50) + 0.5) / 50


def baseline(f, T0, T1):
    T0, T1 = np.asarray(T0).reshape(-1, 4, 4), np.asarray(T1).reshape(-1, 4, 4)
    return lambda t: f(T0, T1, t)[0]


# Rotation by a quarter turn about z after an xy shear of 2. The polar path rotates at a constant rate but moves
# the stretch linearly, S(t) = (1 - t) I + t S1, so W(t) = w^ + Q(t) S1' S(t)^-1 Q(t)^T with S1' = S1 - I: the
# stretch-rate term turns with Q(t) and shrinks with S(t)^-1, W changes by O(|S1 - I| (theta + |S1 - I|)) ~ 1
# over [0, 1], and the ARA on the unit-size triangle is ~1.4 (far above 1e-3). SAM's path of the same map is
# steady, so its ARA is ~0.
ROT_SHEAR = affine(rz(np.pi / 2) @ shear_xy(2.0), (0.5, -1.0, 0.25))


# ---------------------------------------------------------------------------------------------------------------
# ARA


def test_ara_of_steady_paths_vanishes():
    rng = np.random.default_rng(0)
    grid = triangle_grid(TRIANGLE, 0.05)
    X = 0.8 * rng.normal(size=(5, 4, 4))
    X[:, 3] = 0.0
    M0 = affine(scipy.linalg.expm(0.3 * rng.normal(size=(3, 3))), (1.0, 2.0, 3.0))

    def steady(t):
        return scipy.linalg.expm(t[:, None, None, None] * X[None]) @ M0

    ara = average_relative_acceleration(steady, grid)
    assert ara.shape == (5,) and (ara < 1e-6).all()


def test_ara_of_sam_and_of_rigid_polar_paths_vanishes():
    grid = triangle_grid(TRIANGLE, 0.02)
    assert average_relative_acceleration(baseline(sam_path, I4, ROT_SHEAR), grid)[0] < 1e-6
    # slerp between two rotations turns at the constant angular velocity Q0 w^ Q0^T: steady
    R0 = affine(Rotation.from_rotvec([0.3, -0.2, 0.9]).as_matrix())
    R1 = affine(Rotation.from_rotvec([-1.0, 2.0, 0.5]).as_matrix())
    assert average_relative_acceleration(baseline(polar_path, R0, R1), grid)[0] < 1e-6
    translation = affine(np.eye(3), (3.0, -1.0, 2.0))
    assert average_relative_acceleration(baseline(polar_path, I4, translation), grid)[0] < 1e-6


def test_ara_of_polar_path_of_rotation_with_shear_is_large():
    grid = triangle_grid(TRIANGLE, 0.01)
    polar = average_relative_acceleration(baseline(polar_path, I4, ROT_SHEAR), grid)[0]
    sumner = average_relative_acceleration(baseline(sumner_path, I4, ROT_SHEAR), grid)[0]
    sam = average_relative_acceleration(baseline(sam_path, I4, ROT_SHEAR), grid)[0]
    assert polar > 1e-3 and 0.5 < polar < 5.0
    assert sumner == pytest.approx(polar, rel=1e-9)  # the same path from the identity
    assert polar > 1e6 * sam


@pytest.mark.parametrize("scale", [(2.0, 2.0, 2.0), (3.0, 0.5, 1.5)])
def test_ara_matches_closed_form_for_linear_scaling(scale):
    """M(t) = diag(1 + t c): W = diag(c / m), W' = -diag(c^2 / m^2), a(t, x) = -diag(c^2 / m) x exactly."""
    c = np.asarray(scale) - 1.0
    T1 = affine(np.diag(scale))
    grid = triangle_grid(TRIANGLE + [0.2, -0.4, 0.7], 0.05)
    m = 1.0 + POSES[:, None] * c[None]  # (50, 3)
    a = (c**2 / m)[:, None, :] * grid[None]  # (50, p, 3)
    expected = np.linalg.norm(a, axis=-1).mean()
    ara = average_relative_acceleration(baseline(polar_path, I4, T1), grid)[0]
    assert ara == pytest.approx(expected, rel=1e-7)


def test_ara_pose_count_and_per_path_points():
    """Fewer poses give the closed form over those poses; (n, p, 3) points act per path."""
    T1 = np.stack([affine(np.diag([2.0, 2.0, 2.0])), affine(np.diag([3.0, 3.0, 3.0]))])
    T0 = np.stack([I4, I4])
    x = np.array([[[1.0, 0.0, 0.0]], [[0.0, 2.0, 0.0]]])
    poses = (np.arange(7) + 0.5) / 7
    ara = average_relative_acceleration(baseline(polar_path, T0, T1), x, n_poses=7)
    np.testing.assert_allclose(ara, [np.mean(1 / (1 + poses)), np.mean(4 * 2 / (1 + 2 * poses))], rtol=1e-7)
    shared = average_relative_acceleration(baseline(polar_path, T0, T1), x[0], n_poses=7)
    np.testing.assert_allclose(shared, [np.mean(1 / (1 + poses)), np.mean(4 / (1 + 2 * poses))], rtol=1e-7)


def test_ara_is_chunking_independent_for_many_maps():
    """Enough maps that the path is called several times, a few poses each: same values as one map at a time."""
    rng = np.random.default_rng(1)
    maps = np.stack([ROT_SHEAR, affine(np.diag([1.5, 0.7, 1.1])), affine(rz(2.0) @ shear_xy(-0.5))])
    T1 = maps[rng.integers(0, 3, size=3000)]
    T0 = np.tile(I4, (len(T1), 1, 1))
    grid = triangle_grid(TRIANGLE, 0.25)
    calls = []

    def path(t):
        calls.append(len(t))
        return polar_path(T0, T1, t)[0]

    ara = average_relative_acceleration(path, grid)
    assert len(calls) > 2 and sum(calls) == 50 * 13
    single = np.array([average_relative_acceleration(baseline(polar_path, I4, T), grid)[0] for T in maps])
    np.testing.assert_allclose(ara, single[[np.flatnonzero((maps == T).all(axis=(1, 2)))[0] for T in T1]])


def test_ara_is_nan_where_the_method_cannot_interpolate():
    bad = affine(rz(np.pi - 1e-3) @ shear_xy(-10.0))
    T1 = np.stack([ROT_SHEAR, bad])
    ara = average_relative_acceleration(baseline(alexa_path, np.stack([I4, I4]), T1), triangle_grid(TRIANGLE, 0.1))
    assert ara[0] < 1e-6 and np.isnan(ara[1])


def test_ara_rejects_bad_arguments():
    with pytest.raises(ValueError):
        average_relative_acceleration(baseline(polar_path, I4, ROT_SHEAR), np.zeros((4, 2)))
    with pytest.raises(ValueError):
        average_relative_acceleration(lambda t: np.zeros((len(t), 4, 4)), np.zeros((4, 3)))
    with pytest.raises(ValueError):
        average_relative_acceleration(baseline(polar_path, I4, ROT_SHEAR), np.zeros((4, 3)), n_poses=0)


# ---------------------------------------------------------------------------------------------------------------
# grids


def _barycentric(points, vertices):
    """Barycentric coordinates of points in a simplex (triangle in its plane, or tetrahedron)."""
    E = (vertices[1:] - vertices[0]).T  # (3, d)
    lam = np.linalg.lstsq(E, (points - vertices[0]).T, rcond=None)[0].T
    return np.concatenate([1.0 - lam.sum(axis=1, keepdims=True), lam], axis=1)


def test_triangle_grid():
    grid = triangle_grid(TRIANGLE, 0.01)
    assert grid.shape == (101 * 102 // 2, 3)
    bary = _barycentric(grid, TRIANGLE)
    np.testing.assert_allclose(bary @ TRIANGLE, grid, atol=1e-12)  # in the plane of the triangle
    assert (bary > -1e-12).all()
    np.testing.assert_allclose(bary * 100, np.round(bary * 100), atol=1e-9)  # on the lattice of spacing 1/100
    assert len(np.unique(np.round(bary, 9), axis=0)) == len(grid)
    for v in TRIANGLE:
        assert np.isclose(grid, v).all(axis=1).any()
    np.testing.assert_allclose(grid.mean(axis=0), TRIANGLE.mean(axis=0), atol=1e-12)
    coarse = triangle_grid(TRIANGLE, 0.5)
    expected = [TRIANGLE[i] for i in range(3)] + [(TRIANGLE[i] + TRIANGLE[j]) / 2 for i, j in ((0, 1), (0, 2), (1, 2))]
    assert sorted(map(tuple, np.round(coarse, 12))) == sorted(map(tuple, np.round(expected, 12)))


def test_tetrahedron_grid():
    grid = tetrahedron_grid(TET, 0.05)
    assert grid.shape == (21 * 22 * 23 // 6, 3)
    bary = _barycentric(grid, TET)
    assert (bary > -1e-12).all()
    assert len(np.unique(np.round(bary, 9), axis=0)) == len(grid)
    np.testing.assert_allclose(grid.mean(axis=0), TET.mean(axis=0), atol=1e-12)
    np.testing.assert_allclose(np.sort(tetrahedron_grid(TET, 1.0), axis=0), np.sort(TET, axis=0))
    with pytest.raises(ValueError):
        tetrahedron_grid(TET, 0.0)
    with pytest.raises(ValueError):
        triangle_grid(TET, 0.1)


# ---------------------------------------------------------------------------------------------------------------
# volume ratio


def test_volume_ratio_of_rotation_paths_is_one():
    R0, R1 = Rotation.random(20, random_state=2).as_matrix(), Rotation.random(20, random_state=3).as_matrix()
    T0 = np.stack([affine(R) for R in R0])
    T1 = np.stack([affine(R, (1.0, 2.0, 3.0)) for R in R1])
    t = np.linspace(-0.5, 1.5, 9)
    for f in (polar_path, sumner_path, sam_path, alexa_path):
        paths, ok = f(T0, T1, t)
        assert ok.all()
        vol = volume_ratio(paths)
        assert vol.shape == (9, 20)
        np.testing.assert_allclose(vol, 1.0, atol=1e-12)


def test_volume_ratio_values():
    paths, _ = polar_path(I4[None], affine(np.diag([2.0, 2.0, 2.0]))[None], np.array([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(volume_ratio(paths)[:, 0], [1.0, 1.5**3, 8.0])
    paths, _ = sam_path(I4[None], affine(np.diag([2.0, 3.0, 0.5]))[None], np.array([0.5]))
    np.testing.assert_allclose(volume_ratio(paths), [[np.sqrt(3.0)]])  # det(T^t) = det(T)^t
    nan_paths = np.full((2, 1, 4, 4), np.nan)
    assert np.isnan(volume_ratio(nan_paths)).all()
