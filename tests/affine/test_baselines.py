"""Baseline affine interpolations: polar (Shoemake & Duff), sumner, alexa, sam (Rossignac & Vinacua)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import scipy.linalg
from scipy.spatial.transform import Rotation, Slerp

from _maps import affine, rz, shear_xy
from lieshape.affine.baselines import (
    BASELINES,
    alexa_path,
    polar_decomposition,
    polar_path,
    rotation_exp,
    rotation_log,
    sam_path,
    sumner_path,
)

TOL = 1e-10
I4 = np.eye(4)


# Rotation by pi - 1e-3 about z after a large xy shear. With shear +10 the 2x2 block has trace
# 2 cos(th) + 10 sin(th) = -1.99 > -2 (a complex pair, the log exists); with shear -10 the trace is -2.01 < -2,
# so both eigenvalues of the block are real and negative (-0.905, -1.105): no real logarithm.
BAD_LINEAR = rz(np.pi - 1e-3) @ shear_xy(-10.0)
BAD = affine(BAD_LINEAR, (1.0, -2.0, 0.5))


def random_maps(rng, n: int) -> np.ndarray:
    """General affine maps with det > 0 (they may have negative eigenvalues)."""
    L = rng.normal(size=(n, 3, 3))
    L[np.linalg.det(L) < 0] *= -1.0
    return np.stack([affine(L[i], rng.normal(size=3)) for i in range(n)])


def log_friendly_maps(rng, n: int, scale: float = 0.35) -> np.ndarray:
    """expm of small matrices: no eigenvalue near the negative real axis, so every log exists."""
    X = scale * rng.normal(size=(n, 3, 3))
    return np.stack([affine(scipy.linalg.expm(X[i]), rng.normal(size=3)) for i in range(n)])


def identities(n: int) -> np.ndarray:
    return np.tile(I4, (n, 1, 1))


# ---------------------------------------------------------------------------------------------------------------
# conventions and endpoints


@pytest.mark.parametrize("name", sorted(BASELINES))
def test_shapes_dtype_and_affine_last_row(name):
    rng = np.random.default_rng(1)
    T0, T1 = log_friendly_maps(rng, 5), log_friendly_maps(rng, 5)
    t = np.linspace(-0.5, 1.5, 7)
    paths, ok = BASELINES[name](T0, T1, t)
    assert paths.shape == (7, 5, 4, 4) and paths.dtype == np.float64
    assert ok.shape == (5,) and ok.dtype == bool and ok.all()
    assert np.array_equal(paths[..., 3, :], np.broadcast_to([0.0, 0.0, 0.0, 1.0], (7, 5, 4)))


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("name", ["polar", "sumner"])
def test_polar_sumner_reproduce_endpoints_of_general_maps(name, seed):
    rng = np.random.default_rng(seed)
    T0, T1 = random_maps(rng, 30), random_maps(rng, 30)
    paths, ok = BASELINES[name](T0, T1, np.array([0.0, 1.0]))
    assert ok.all()
    np.testing.assert_allclose(paths[0], T0, rtol=0, atol=TOL)
    np.testing.assert_allclose(paths[1], T1, rtol=0, atol=TOL)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("name", sorted(BASELINES))
def test_every_baseline_reproduces_endpoints(name, seed):
    rng = np.random.default_rng(10 + seed)
    T0, T1 = log_friendly_maps(rng, 20), log_friendly_maps(rng, 20)
    paths, ok = BASELINES[name](T0, T1, np.array([1.0, 0.0, 0.5]))
    assert ok.all()
    np.testing.assert_allclose(paths[1], T0, rtol=0, atol=TOL)
    np.testing.assert_allclose(paths[0], T1, rtol=0, atol=TOL)
    # and from the identity
    paths, ok = BASELINES[name](identities(20), T1, np.array([0.0, 1.0]))
    assert ok.all()
    np.testing.assert_allclose(paths[0], identities(20), rtol=0, atol=TOL)
    np.testing.assert_allclose(paths[1], T1, rtol=0, atol=TOL)


# ---------------------------------------------------------------------------------------------------------------
# rotations: polar / sumner against scipy


def test_rotation_log_exp_match_scipy_including_near_pi():
    rng = np.random.default_rng(2)
    axes = rng.normal(size=(200, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = np.concatenate([rng.uniform(0, np.pi, 150), np.pi - 10.0 ** -rng.uniform(3, 12, 45), [0.0] * 5])
    rotvecs = axes * angles[:, None]
    R = Rotation.from_rotvec(rotvecs).as_matrix()
    np.testing.assert_allclose(rotation_exp(rotvecs), R, atol=1e-14)
    logs = rotation_log(R)
    np.testing.assert_allclose(np.linalg.norm(logs, axis=1), angles, atol=1e-9)
    np.testing.assert_allclose(rotation_exp(logs), R, atol=1e-13)


def test_polar_decomposition_factors():
    rng = np.random.default_rng(3)
    L = random_maps(rng, 50)[:, :3, :3]
    Q, S = polar_decomposition(L)
    np.testing.assert_allclose(Q @ S, L, atol=1e-12)
    np.testing.assert_allclose(np.swapaxes(Q, 1, 2) @ Q, np.broadcast_to(np.eye(3), Q.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(Q), 1.0, atol=1e-12)
    np.testing.assert_array_equal(S, np.swapaxes(S, 1, 2))
    assert (np.linalg.eigvalsh(S) > 0).all()


def test_polar_and_sumner_match_scipy_slerp_for_rotations_from_identity():
    rng = np.random.default_rng(4)
    rots = Rotation.random(40, random_state=5)
    # include rotations close to pi, where the short way matters
    axes = rng.normal(size=(5, 3))
    near_pi = Rotation.from_rotvec(axes / np.linalg.norm(axes, axis=1, keepdims=True) * (np.pi - 1e-6))
    rots = Rotation.concatenate([rots, near_pi])
    T1 = np.stack([affine(R) for R in rots.as_matrix()])
    T0 = identities(len(T1))
    t = np.linspace(0.0, 1.0, 11)
    polar, ok_p = polar_path(T0, T1, t)
    sumner, ok_s = sumner_path(T0, T1, t)
    assert ok_p.all() and ok_s.all()
    np.testing.assert_allclose(polar, sumner, atol=TOL)
    for i, R in enumerate(rots):
        expected = Slerp([0.0, 1.0], Rotation.concatenate([Rotation.identity(), R]))(t).as_matrix()
        np.testing.assert_allclose(polar[:, i, :3, :3], expected, atol=TOL)
    # extrapolation: R^t = exp(t log R)
    t_out = np.array([-0.7, 1.4, 2.5])
    polar, _ = polar_path(T0, T1, t_out)
    expected = Rotation.from_rotvec(t_out[:, None, None] * rots.as_rotvec()[None]).as_matrix()
    np.testing.assert_allclose(polar[..., :3, :3], expected, atol=TOL)
    np.testing.assert_allclose(polar[..., :3, 3], 0.0, atol=TOL)


def test_polar_matches_slerp_between_two_rotations_and_sumner_blends_rotation_vectors():
    R0, R1 = Rotation.random(30, random_state=6), Rotation.random(30, random_state=7)
    T0 = np.stack([affine(R, d) for R, d in zip(R0.as_matrix(), np.ones((30, 3)), strict=True)])
    T1 = np.stack([affine(R) for R in R1.as_matrix()])
    t = np.linspace(0.0, 1.0, 9)
    polar, _ = polar_path(T0, T1, t)
    sumner, _ = sumner_path(T0, T1, t)
    for i in range(30):
        pair = Rotation.concatenate([R0[i], R1[i]])
        np.testing.assert_allclose(polar[:, i, :3, :3], Slerp([0.0, 1.0], pair)(t).as_matrix(), atol=TOL)
    blended = (1 - t)[:, None, None] * R0.as_rotvec()[None] + t[:, None, None] * R1.as_rotvec()[None]
    np.testing.assert_allclose(sumner[..., :3, :3], Rotation.from_rotvec(blended).as_matrix(), atol=TOL)
    # translation linear in both
    np.testing.assert_allclose(polar[..., :3, 3], np.broadcast_to((1 - t)[:, None, None], (9, 30, 3)), atol=TOL)
    np.testing.assert_allclose(sumner[..., :3, 3], polar[..., :3, 3], atol=TOL)
    # away from the identity the two methods really differ
    assert np.abs(polar[4] - sumner[4]).max() > 1e-2


def test_polar_interpolates_stretch_linearly():
    rng = np.random.default_rng(8)
    A = rng.normal(size=(10, 3, 3))
    S1 = A @ np.swapaxes(A, 1, 2) + 0.5 * np.eye(3)  # symmetric positive definite: Q = I
    T1 = np.stack([affine(S, d) for S, d in zip(S1, rng.normal(size=(10, 3)), strict=True)])
    t = np.array([-0.25, 0.3, 0.8])
    for f in (polar_path, sumner_path):
        paths, ok = f(identities(10), T1, t)
        assert ok.all()
        expected = (1 - t)[:, None, None, None] * np.eye(4) + t[:, None, None, None] * T1
        np.testing.assert_allclose(paths, expected, atol=TOL)


def test_exact_half_turn_is_handled():
    T1 = affine(rz(np.pi), (1.0, 2.0, 3.0))[None]
    for f in (polar_path, sumner_path):
        paths, ok = f(identities(1), T1, np.array([0.0, 0.5, 1.0]))
        assert ok.all() and np.isfinite(paths).all()
        np.testing.assert_allclose(paths[2], T1, atol=TOL)
        half = paths[1, 0, :3, :3]
        assert abs(np.trace(half) - 1.0) < 1e-12  # a quarter turn (trace 1 + 2 cos(pi/2)), either direction
    # the principal log does not exist at exactly pi (eigenvalue -1 twice)
    for f in (alexa_path, sam_path):
        paths, ok = f(identities(1), T1, np.array([0.5]))
        assert not ok[0] and np.isnan(paths).all()


# ---------------------------------------------------------------------------------------------------------------
# alexa and sam


@pytest.mark.parametrize("seed", range(3))
def test_alexa_and_sam_from_identity_equal_fractional_matrix_power(seed):
    rng = np.random.default_rng(20 + seed)
    T1 = np.concatenate(
        [
            log_friendly_maps(rng, 6, scale=0.6),
            # rotation + shear with a complex pair near the negative axis (trace -1.99): still fine
            affine(rz(np.pi - 1e-3) @ shear_xy(10.0), (0.5, 0.0, 1.0))[None],
            affine(np.diag([3.0, 0.5, 1.2]), (1.0, 1.0, 1.0))[None],
        ]
    )
    t = np.array([0.0, 0.25, 0.5, 1.0, -0.5, 1.75])
    alexa, ok_a = alexa_path(identities(len(T1)), T1, t)
    sam, ok_s = sam_path(identities(len(T1)), T1, t)
    assert ok_a.all() and ok_s.all()
    np.testing.assert_allclose(alexa, sam, atol=1e-9)
    for i, T in enumerate(T1):
        for j, tj in enumerate(t):
            expected = np.real(scipy.linalg.fractional_matrix_power(T, tj))
            np.testing.assert_allclose(sam[j, i], expected, atol=1e-9 * max(1.0, np.abs(expected).max()))


def test_sam_is_steady():
    rng = np.random.default_rng(30)
    T1 = log_friendly_maps(rng, 8, scale=0.6)
    a, b = 0.3, 0.45
    paths, ok = sam_path(identities(8), T1, np.array([a, b, a + b, 2.0]))
    assert ok.all()
    np.testing.assert_allclose(paths[0] @ paths[1], paths[2], atol=1e-12)  # T^a T^b = T^(a+b)
    np.testing.assert_allclose(paths[3], T1 @ T1, atol=1e-10)
    # from an arbitrary start: M(s + u) = D^u M(s) = M(u) T0^-1 M(s)
    T0 = log_friendly_maps(rng, 8, scale=0.4)
    s, u = 0.2, 0.65
    paths, ok = sam_path(T0, T1, np.array([s, u, s + u]))
    assert ok.all()
    np.testing.assert_allclose(paths[1] @ np.linalg.inv(T0) @ paths[0], paths[2], atol=1e-11)


def test_alexa_is_not_steady_between_non_commuting_maps():
    """Alexa's blend of logs differs from SAM unless the maps commute (a property SAM has and alexa lacks)."""
    T0 = affine(rz(1.0), (1.0, 0.0, 0.0))[None]
    T1 = affine(shear_xy(1.5) @ np.diag([1.5, 0.8, 1.0]))[None]
    t = np.linspace(0, 1, 5)
    alexa, _ = alexa_path(T0, T1, t)
    sam, _ = sam_path(T0, T1, t)
    assert np.abs(alexa[2] - sam[2]).max() > 1e-2


def test_bad_map_has_negative_real_eigenvalues():
    lam = np.linalg.eigvals(BAD_LINEAR)
    real_negative = lam[(np.abs(lam.imag) < 1e-12) & (lam.real < 0)]
    assert len(real_negative) == 2


def test_bad_map_not_ok_for_alexa_and_sam_but_fine_for_polar_and_sumner():
    t = np.linspace(-0.2, 1.2, 8)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no warnings leak out either
        for f in (alexa_path, sam_path):
            for T0, T1 in ((I4, BAD), (BAD, I4)):
                paths, ok = f(T0[None], T1[None], t)
                assert paths.shape == (8, 1, 4, 4) and not ok[0]
                assert np.isnan(paths).all()
        for f in (polar_path, sumner_path):
            paths, ok = f(I4[None], BAD[None], t)
            assert ok[0] and np.isfinite(paths).all()
            paths, _ = f(I4[None], BAD[None], np.array([0.0, 1.0]))
            np.testing.assert_allclose(paths[:, 0], [I4, BAD], atol=TOL)


def test_sam_exists_where_alexa_does_not():
    """D = T1 T0^-1 = BAD X BAD^-1 is similar to a harmless X, so SAM exists although logm(BAD) does not."""
    X = affine(rz(0.3) @ np.diag([1.2, 0.9, 1.0]), (0.1, 0.2, 0.3))
    T0, T1 = BAD[None], (X @ BAD)[None]
    t = np.array([0.0, 0.5, 1.0])
    _, ok_a = alexa_path(T0, T1, t)
    sam, ok_s = sam_path(T0, T1, t)
    assert not ok_a[0] and ok_s[0]
    np.testing.assert_allclose(sam[0, 0], BAD, atol=TOL)
    np.testing.assert_allclose(sam[2, 0], T1[0], atol=1e-9)
    np.testing.assert_allclose(sam[1, 0], np.real(scipy.linalg.fractional_matrix_power(X, 0.5)) @ BAD, atol=1e-9)


@pytest.mark.parametrize("name", sorted(BASELINES))
def test_mixed_batch_keeps_good_maps_correct(name):
    rng = np.random.default_rng(40)
    good = log_friendly_maps(rng, 3, scale=0.5)
    T1 = np.stack([good[0], BAD, good[1], BAD, good[2]])
    T0 = identities(5)
    t = np.linspace(-0.3, 1.3, 6)
    paths, ok = BASELINES[name](T0, T1, t)
    alone, ok_alone = BASELINES[name](identities(3), good, t)
    assert ok_alone.all()
    keep = [0, 2, 4]
    np.testing.assert_allclose(paths[:, keep], alone, atol=1e-12)
    if name in ("alexa", "sam"):
        assert ok.tolist() == [True, False, True, False, True]
        assert np.isnan(paths[:, [1, 3]]).all()
        for i, T in zip(keep, good, strict=True):
            expected = np.real(scipy.linalg.fractional_matrix_power(T, 0.7))
            np.testing.assert_allclose(BASELINES[name](T0, T1, np.array([0.7]))[0][0, i], expected, atol=1e-9)
    else:
        assert ok.all() and np.isfinite(paths).all()


@pytest.mark.parametrize("name", sorted(BASELINES))
def test_invalid_maps_are_reported_not_raised(name):
    flipped = affine(np.diag([-1.0, 1.0, 1.0]))
    nan_map = np.full((4, 4), np.nan)
    singular = affine(np.diag([1.0, 1.0, 0.0]))
    good = affine(rz(0.4) @ np.diag([1.1, 1.0, 0.9]), (1.0, 0.0, 0.0))
    T1 = np.stack([flipped, nan_map, singular, good])
    paths, ok = BASELINES[name](identities(4), T1, np.array([0.0, 0.5, 1.0]))
    assert ok.tolist() == [False, False, False, True]
    assert np.isnan(paths[:, :3]).all()
    np.testing.assert_allclose(paths[2, 3], good, atol=TOL)


@pytest.mark.parametrize("name", sorted(BASELINES))
def test_empty_batch_and_bad_shapes(name):
    paths, ok = BASELINES[name](np.zeros((0, 4, 4)), np.zeros((0, 4, 4)), np.array([0.5]))
    assert paths.shape == (1, 0, 4, 4) and ok.shape == (0,)
    with pytest.raises(ValueError):
        BASELINES[name](identities(2), identities(3), np.array([0.5]))
