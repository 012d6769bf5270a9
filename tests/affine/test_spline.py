"""C1 interpolation through keyframe maps (thesis sec. 2.4.1, eqs. 2.5-2.6) and its subdivision variant."""

from __future__ import annotations

import numpy as np
import pytest

from lieshape.affine.lie import lie_path
from lieshape.affine.spline import affine_spline
from lieshape.elements import compose_affine
from lieshape.errors import DegenerateElementError, LieshapeError
from lieshape.groups import SE3, TET, Element, ShearTet

PI = np.pi
HS = np.array([1e-2, 1e-3, 1e-4])
SCHEMES = ["bezier", "thesis"]


def random_keys(rng, k, n, rot=1.5, off=0.5, diag=0.3, sigma=0.3, translation=2.0):
    """k keyframe maps for each of n curves: (k, n, 4, 4), orientation preserving."""
    axis = rng.normal(size=(k, n, 3))
    axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
    angle = rng.uniform(0, rot, (k, n))
    E = SE3.exp(np.concatenate([angle[..., None] * axis, translation * rng.normal(size=(k, n, 3))], axis=-1))
    x = np.zeros((k, n, 5))
    x[..., [0, 2, 3]] = off * rng.normal(size=(k, n, 3))
    x[..., [1, 4]] = diag * rng.normal(size=(k, n, 2))
    A = ShearTet.exp(x)
    s = np.exp(sigma * rng.normal(size=(k, n)))
    return compose_affine(Element(E, A, s))


def rel_err(a, b):
    return np.linalg.norm(a - b, axis=(-2, -1)) / np.linalg.norm(b, axis=(-2, -1))


def one_sided_derivatives(curve, joints, h):
    """Second-order one-sided differences at each joint: (left, right), each (len(joints), n, 4, 4)."""
    offsets = np.array([-2, -1, 0, 1, 2]) * h
    u = (joints[:, None] + offsets[None]).ravel()
    f = curve(u).reshape((len(joints), 5) + curve(u[:1]).shape[1:])
    left = (3 * f[:, 2] - 4 * f[:, 1] + f[:, 0]) / (2 * h)
    right = (-3 * f[:, 2] + 4 * f[:, 3] - f[:, 4]) / (2 * h)
    return left, right


def derivative_jumps(curve, joints):
    """Relative jump |D+ - D-| / |D| at each joint and curve, for each h in HS: (len(HS), joints, n)."""
    out = []
    for h in HS:
        left, right = one_sided_derivatives(curve, joints, h)
        size = np.maximum(np.linalg.norm(left, axis=(-2, -1)), np.linalg.norm(right, axis=(-2, -1)))
        out.append(np.linalg.norm(right - left, axis=(-2, -1)) / size)
    return np.array(out)


def assert_c1(curve, joints, values_at_joints, c0_tol=1e-10):
    # C0: the value just left of the joint, less the left slope times delta, matches the value at the joint
    f_at = curve(joints)
    assert rel_err(f_at, values_at_joints).max() <= 1e-12
    delta = 1e-7
    left_slope, _ = one_sided_derivatives(curve, joints, 1e-4)
    left = curve(joints - delta) + delta * left_slope  # O(delta h^2 + delta^2) from f(joint-)
    assert rel_err(left, f_at).max() <= c0_tol
    # C1: jump of one-sided derivatives shrinks like h^2 and is tiny at h = 1e-4
    J = derivative_jumps(curve, joints)
    assert J[-1].max() < 1e-5
    ratio = J[1] / np.maximum(J[0], 1e-300)  # h: 1e-2 -> 1e-3 should give ~1e-2
    big = J[0] > 1e-8  # where rounding does not dominate
    assert np.median(ratio[big]) < 0.02 and ratio[big].max() < 0.2


# --------------------------------------------------------------------------------------------------------------
# Keyframes and shapes
# --------------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("levels", [0, 1, 2])
@pytest.mark.parametrize("scheme", SCHEMES)
def test_spline_hits_keyframes(levels, scheme):
    rng = np.random.default_rng(levels)
    K = random_keys(rng, 5, 300)
    out = affine_spline(K, np.arange(5.0), subdivide_levels=levels, scheme=scheme)
    assert out.shape == (5, 300, 4, 4)
    assert np.isfinite(out).all()
    assert rel_err(out[:-1], K[:-1]).max() <= 1e-14  # reached at t = 0 of their segment
    assert rel_err(out[-1], K[-1]).max() <= 1e-12  # reached at t = 1 of the last segment


def long_keys():
    """20 keyframes (rotations up to 2 rad, shear off-diagonals ~N(0, 1)) on 100 curves."""
    return random_keys(np.random.default_rng(20), 20, 100, rot=2.0, off=1.0, diag=0.5, sigma=0.5, translation=3.0)


def test_bezier_long_sequence_hits_keyframes_and_is_c1():
    K = long_keys()
    k = len(K)
    assert rel_err(affine_spline(K, np.arange(float(k))), K).max() <= 1e-12
    assert rel_err(affine_spline(K, np.arange(1.0, k) - 1e-12), K[1:]).max() <= 1e-6
    assert_c1(lambda u: affine_spline(K, u), np.arange(1.0, k - 1), K[1:-1])


def test_thesis_scheme_refuses_when_its_recurrence_is_unstable():
    """Eq. 2.6 makes B_i grow geometrically here (shear part to ~1e5): the segment ends would miss their keyframes
    by O(1) (2.9 relative on the worst curve), so the thesis scheme raises instead of returning a wrong curve."""
    with pytest.raises(LieshapeError, match="numerically unstable"):
        affine_spline(long_keys(), np.arange(20.0), scheme="thesis")
    # whatever the thesis scheme returns hits its keyframes (here the subdivision variant happens to be stable)
    K = long_keys()
    out = affine_spline(K, np.arange(20.0), subdivide_levels=1, scheme="thesis")
    assert rel_err(out, K).max() <= 1e-9


@pytest.mark.parametrize("scheme", SCHEMES)
def test_spline_medium_sequence_last_keyframe(scheme):
    """With small motions between keyframes 20 keyframes are fine for both schemes."""
    k = 20
    K = random_keys(np.random.default_rng(k), k, 100, rot=0.3, off=0.2, diag=0.1, sigma=0.1, translation=0.3)
    out = affine_spline(K, np.arange(float(k)), scheme=scheme)
    assert rel_err(out, K).max() <= 1e-12


@pytest.mark.parametrize("scheme", SCHEMES)
def test_spline_single_curve_shape_and_keyframes(scheme):
    K = random_keys(np.random.default_rng(3), 4, 1)[:, 0]
    u = np.linspace(-0.5, 3.5, 17)
    out = affine_spline(K, u, scheme=scheme)
    assert out.shape == (17, 4, 4)
    assert np.isfinite(out).all()
    assert rel_err(affine_spline(K, [0.0, 1.0, 2.0, 3.0], scheme=scheme), K).max() <= 1e-12
    assert rel_err(affine_spline(K, 2.0, scheme=scheme)[0], K[2]) <= 1e-12


def test_spline_rejects_bad_keyframes():
    K = random_keys(np.random.default_rng(4), 3, 2)
    with pytest.raises(LieshapeError):
        affine_spline(K[:1], [0.0])
    with pytest.raises(LieshapeError):
        affine_spline(np.zeros((3, 3, 3)), [0.0])
    bad = K.copy()
    bad[1, 1, :3, :3] *= -1
    with pytest.raises(DegenerateElementError, match=r"1 of 6 keyframes"):
        affine_spline(bad, [0.0])


@pytest.mark.parametrize("scheme", SCHEMES)
def test_two_keyframes_give_the_geodesic(scheme):
    """With two keyframes C_0 = log(exp(-B_0) K_0^-1 K_1) = 0: the curve is the geodesic of eq. 2.4."""
    K = random_keys(np.random.default_rng(5), 2, 300)
    u = np.linspace(-1, 2, 13)
    ref, _ = lie_path(K[0], K[1], u)
    assert rel_err(affine_spline(K, u, scheme=scheme), ref).max() <= 1e-12


@pytest.mark.parametrize("scheme", SCHEMES)
def test_keyframes_on_one_geodesic_give_that_geodesic(scheme):
    """K_i = K_0 exp(i x): every C_i vanishes and B_i = x, so the spline is the geodesic itself."""
    rng = np.random.default_rng(6)
    n = 200
    x = rng.normal(size=(n, 12)) * 0.3
    K0 = TET.exp(rng.normal(size=(n, 12)) * 0.5)
    keys = [compose_affine(TET.compose(K0, TET.exp(i * x))) for i in range(5)]
    K = np.stack(keys)
    u = np.linspace(0, 4, 33)
    ref = compose_affine(TET.geodesic(K0, x, u))
    assert rel_err(affine_spline(K, u, scheme=scheme), ref).max() <= 1e-11


# --------------------------------------------------------------------------------------------------------------
# C1 continuity
# --------------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("scheme", SCHEMES)
def test_spline_is_c1_at_every_joint(seed, scheme):
    rng = np.random.default_rng(10 + seed)
    k = 7
    K = random_keys(rng, k, 150)
    joints = np.arange(1.0, k - 1)
    assert_c1(lambda u: affine_spline(K, u, scheme=scheme), joints, K[1:-1])


@pytest.mark.parametrize("scheme", SCHEMES)
def test_spline_is_c1_with_large_rotations(scheme):
    """Rotations up to 3 rad between keyframes: still C1 (the construction never needs log to be injective: C_i
    may wrap, B_(i+1) follows eq. 2.6)."""
    rng = np.random.default_rng(12)
    k = 5
    K = random_keys(rng, k, 150, rot=3.0)
    joints = np.arange(1.0, k - 1)
    assert_c1(lambda u: affine_spline(K, u, scheme=scheme), joints, K[1:-1])
    assert rel_err(affine_spline(K, [k - 1.0], scheme=scheme)[0], K[-1]).max() <= 1e-12


def test_spline_is_c1_with_large_shear():
    """Five keyframes with shear off-diagonals ~N(0, 4), diagonals ~N(0, 1) in the algebra. Bezier: exact and C1.
    Thesis: its recurrence misses the last keyframe by 3.8e-5 here, so it must refuse."""
    rng = np.random.default_rng(12)
    k = 5
    K = random_keys(rng, k, 150, rot=3.0, off=4.0, diag=1.0)
    joints = np.arange(1.0, k - 1)
    assert rel_err(affine_spline(K, [k - 1.0])[0], K[-1]).max() <= 1e-12
    assert_c1(lambda u: affine_spline(K, u), joints, K[1:-1])
    with pytest.raises(LieshapeError, match="numerically unstable"):
        affine_spline(K, [0.0], scheme="thesis")


def test_piecewise_geodesic_has_a_derivative_jump():
    """Control (lie_path per segment, no C1 construction): continuous, but the derivative jumps at the joints, and
    the jump does not shrink with h, so the C1 check above can fail."""
    rng = np.random.default_rng(13)
    k = 5
    K = random_keys(rng, k, 150)

    def piecewise(u):
        u = np.atleast_1d(u)
        i = np.clip(np.floor(u).astype(int), 0, k - 2)
        out = np.empty((len(u),) + K.shape[1:])
        for seg in range(k - 1):
            sel = i == seg
            if sel.any():
                out[sel] = lie_path(K[seg], K[seg + 1], u[sel] - seg)[0]
        return out

    joints = np.arange(1.0, k - 1)
    assert rel_err(piecewise(joints - 1e-9), piecewise(joints)).max() <= 1e-7  # continuous
    J = derivative_jumps(piecewise, joints)
    assert np.median(J[-1]) > 1e-2  # a real jump, h-independent
    assert np.median(J[-1] / J[0]) > 0.5
    with pytest.raises(AssertionError):
        assert_c1(piecewise, joints, K[1:-1])


@pytest.mark.parametrize("levels", [1, 2])
@pytest.mark.parametrize("scheme", SCHEMES)
def test_subdivision_spline_is_c1_and_hits_keyframes(levels, scheme):
    rng = np.random.default_rng(20 + levels)
    k = 5
    K = random_keys(rng, k, 120)
    curve = lambda u: affine_spline(K, u, subdivide_levels=levels, scheme=scheme)  # noqa: E731
    # original keyframes
    assert rel_err(curve(np.arange(float(k))), K).max() <= 1e-12
    # C1 at the original joints and at the inserted ones (geodesic midpoints at u = i + j / 2^levels)
    m = 2**levels
    joints = np.arange(1, (k - 1) * m) / m
    values = curve(joints)
    assert_c1(curve, joints, values)
    # the inserted keyframes are the geodesic midpoints (levels = 1)
    if levels == 1:
        mids = np.stack([lie_path(K[i], K[i + 1], [0.5])[0][0] for i in range(k - 1)])
        assert rel_err(curve(np.arange(k - 1) + 0.5), mids).max() <= 1e-12


@pytest.mark.parametrize("scheme", SCHEMES)
def test_subdivision_changes_the_curve(scheme):
    """The subdivision variant is a different C1 curve through the same keyframes (the option is not ignored)."""
    K = random_keys(np.random.default_rng(30), 5, 50)
    u = np.linspace(0.1, 3.9, 12)
    a, b = affine_spline(K, u, scheme=scheme), affine_spline(K, u, subdivide_levels=1, scheme=scheme)
    assert np.median(rel_err(a, b)) > 1e-4
