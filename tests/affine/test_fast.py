"""The fused numba kernels of ``lieshape.affine.fast`` agree with the numpy reference ``lieshape.affine.lie``.

Agreement is measured per map and per time as max |fast - reference| / ||reference||_F (the Frobenius norm of
a 4x4 affine map is >= 1), and must be below 1e-12 on random maps and on maps placed on every branch and series
threshold of the closed forms (small angles, angles at and near pi, equal or nearly equal shear diagonals,
diagonals equal or nearly equal to 1, large shear near pi).
"""

from __future__ import annotations

import numpy as np
import pytest

from lieshape.affine.fast import lie_from_identity_fast, lie_path_fast
from lieshape.affine.lie import lie_from_identity, lie_path
from lieshape.groups.se3 import so3_exp

# The reference evaluates both sides of its np.where (w = 0 at exactly pi): harmless, but it warns.
pytestmark = pytest.mark.filterwarnings("ignore:divide by zero encountered:RuntimeWarning")

TOL = 1e-12
TIMES = np.array([-1.5, -0.25, 0.0, 1e-7, 0.3, 0.5, 0.999, 1.0, 1.7, 3.0])


def _deviation(fast_out: np.ndarray, ref: np.ndarray) -> float:
    assert fast_out.shape == ref.shape
    assert np.isfinite(fast_out).all()
    err = np.abs(fast_out - ref).max(axis=(-2, -1))
    return float((err / np.linalg.norm(ref, axis=(-2, -1))).max())


def _from_parts(R, A, s, e) -> np.ndarray:
    """The affine map T = A S E of rotation R, unit shear A, scale s and E-translation e."""
    L = s[..., None, None] * A
    T = np.zeros(R.shape[:-2] + (4, 4))
    T[..., :3, :3] = L @ R
    T[..., :3, 3] = np.einsum("...ij,...j->...i", L, e)
    T[..., 3, 3] = 1.0
    return T


def _compose(p, q):
    """p q in M = SE(3) x G_A x G_S, on parts (R, A, s, e)."""
    (Rp, Ap, sp, ep), (Rq, Aq, sq, eq) = p, q
    return Rp @ Rq, Ap @ Aq, sp * sq, np.einsum("...ij,...j->...i", Rp, eq) + ep


def _unit(rng, n):
    u = rng.normal(size=(n, 3))
    return u / np.linalg.norm(u, axis=-1, keepdims=True)


def _random_shears(rng, n):
    A = np.zeros((n, 3, 3))
    A[:, 0, 0] = 1.0
    A[:, [0, 0, 1], [1, 2, 2]] = rng.normal(size=(n, 3))
    A[:, [1, 2], [1, 2]] = np.exp(0.5 * rng.normal(size=(n, 2)))
    return A


def _random_parts(rng, n: int, R=None):
    """Rotation angle uniform in [0, pi] (the first few exactly pi), shear ~ N(0, 1), diagonals and scale
    exp(N(0, 0.5^2)), translation ~ N(0, 3^2)."""
    if R is None:
        angle = rng.uniform(0.0, np.pi, size=n)
        angle[:5] = np.pi
        R = so3_exp(_unit(rng, n) * angle[:, None])
    return R, _random_shears(rng, n), np.exp(0.5 * rng.normal(size=n)), 3.0 * rng.normal(size=(n, 3))


def _random_maps(rng, n: int) -> np.ndarray:
    return _from_parts(*_random_parts(rng, n))


def _adversarial_rotations(rng, with_exact_pi: bool = True) -> list[np.ndarray]:
    """Stacks of rotations on the thresholds of the SE(3) closed forms."""
    out = [np.eye(3)[None]]
    for angle in (0.0, 1e-12, 1e-8, 1e-4, 0.1, 1.0, np.pi - 1e-6, np.pi - 1e-9, np.pi - 1e-10):
        out.append(so3_exp(_unit(rng, 3) * angle))
    if with_exact_pi:
        axes = np.vstack([np.eye(3), [[1.0, 1.0, 0.0]] / np.sqrt(2.0), _unit(rng, 2)])
        out.append(2.0 * axes[:, :, None] * axes[:, None, :] - np.eye(3))  # exactly symmetric
        out.append(so3_exp(axes[3:] * np.pi))
    return out


def _adversarial_shears(rng) -> list[np.ndarray]:
    """Unit upper-triangular-(0, 0) shears with diagonals equal or nearly equal to each other and to 1."""
    diags = [(1.7, 1.7), (0.6, 0.6), (1.0, 1.0), (np.e, np.e), (2.0, 1.0 / 3.0), (1.0, 0.1)]
    for gap in (1e-14, 1e-10, 1e-6, 1e-3, 2e-3):
        diags += [(1.7 + gap, 1.7), (1.0 + gap, 1.0), (1.0, 1.0 - gap), (1.0 + gap, 1.0 + 2 * gap)]
        diags += [(1.0 + gap, 1.0 - gap), (1.0 + gap, 1.3)]
    out = []
    for a2, a5 in diags:
        for off in (np.zeros(3), rng.normal(size=3)):
            A = np.eye(3)
            A[1, 1], A[2, 2] = a2, a5
            A[0, 1], A[0, 2], A[1, 2] = off
            out.append(A)
    return out


def _adversarial_parts(rng, with_exact_pi: bool = True):
    """Every adversarial rotation with every adversarial shear, plus rotation pi - 1e-9 with shear 100."""
    Rs = np.concatenate(_adversarial_rotations(rng, with_exact_pi))
    As = np.stack(_adversarial_shears(rng))
    big = np.eye(3) + np.triu(np.full((3, 3), 100.0), 1)
    big2 = np.diag([1.0, 1.0 + 1e-10, 1.0]) + np.array([[0, -100.0, 100.0], [0, 0, 100.0], [0, 0, 0]])
    big3 = np.diag([1.0, 1.0, 1.0]) + np.array([[0, 100.0, -30.0], [0, 0, -100.0], [0, 0, 0]])
    R = np.concatenate([np.repeat(Rs, len(As), axis=0), so3_exp(_unit(rng, 6) * (np.pi - 1e-9))])
    A = np.concatenate([np.tile(As, (len(Rs), 1, 1)), np.stack([big, big2, big3] * 2)])
    n = len(R)
    s = np.exp(rng.normal(size=n))
    s[: n // 4] = 1.0
    return R, A, s, rng.normal(size=(n, 3))


def _signed_permutations(rng, n: int) -> np.ndarray:
    """Random proper signed permutation matrices: decomposed exactly, and R0^T R1 is exact for them."""
    out = np.zeros((n, 3, 3))
    for k in range(n):
        P = np.eye(3)[rng.permutation(3)] * rng.choice([-1.0, 1.0], size=3)[:, None]
        if np.linalg.det(P) < 0:
            P[0] = -P[0]
        out[k] = P
    return out


@pytest.mark.parametrize("seed", [0, 1])
def test_random_maps_from_identity(seed):
    T = _random_maps(np.random.default_rng(seed), 2000)
    assert _deviation(lie_from_identity_fast(T, TIMES), lie_from_identity(T, TIMES)) < TOL


@pytest.mark.parametrize("seed", [0, 1])
def test_random_maps_path(seed):
    rng = np.random.default_rng(100 + seed)
    T0, T1 = _random_maps(rng, 2000), _random_maps(rng, 2000)
    assert _deviation(lie_path_fast(T0, T1, TIMES), lie_path(T0, T1, TIMES)[0]) < TOL


def test_adversarial_from_identity():
    T = _from_parts(*_adversarial_parts(np.random.default_rng(2)))
    assert _deviation(lie_from_identity_fast(T, TIMES), lie_from_identity(T, TIMES)) < TOL


def test_adversarial_path_from_identity_map():
    """T0 = I: the relative element is T1's decomposition itself, exact pi and exact equalities included."""
    T1 = _from_parts(*_adversarial_parts(np.random.default_rng(3)))
    T0 = np.broadcast_to(np.eye(4), T1.shape)
    fast_out = lie_path_fast(T0, T1, TIMES)
    assert _deviation(fast_out, lie_path(T0, T1, TIMES)[0]) < TOL
    assert _deviation(fast_out, lie_from_identity(T1, TIMES)) < TOL


def test_adversarial_path_relative():
    """p1 = p0 q with q adversarial and R0 a signed permutation, so that R0^T R1 is formed exactly in both codes
    and the relative rotation sits on the thresholds, exact pi included."""
    rng = np.random.default_rng(4)
    q = _adversarial_parts(rng)
    n = len(q[0])
    p0 = _random_parts(rng, n, R=_signed_permutations(rng, n))
    p0[1][: n // 3] = np.eye(3)  # also A0 = I: relative shear exactly the decomposed one
    T0, T1 = _from_parts(*p0), _from_parts(*_compose(p0, q))
    assert _deviation(lie_path_fast(T0, T1, TIMES), lie_path(T0, T1, TIMES)[0]) < TOL


def test_adversarial_path_general():
    """p1 = p0 q with q adversarial under random p0. Exact pi is left out: with a generic R0 the relative
    rotation is pi only up to rounding, and the sign of its axis is then a coin flip in either code."""
    rng = np.random.default_rng(5)
    q = _adversarial_parts(rng, with_exact_pi=False)
    p0 = _random_parts(rng, len(q[0]))
    T0, T1 = _from_parts(*p0), _from_parts(*_compose(p0, q))
    assert _deviation(lie_path_fast(T0, T1, TIMES), lie_path(T0, T1, TIMES)[0]) < TOL
    assert _deviation(lie_path_fast(T0, T0, TIMES), lie_path(T0, T0, TIMES)[0]) < TOL


@pytest.mark.parametrize("t", [0.5, -2.0, [0.0], [1.0, 0.25]])
def test_shapes_and_scalar_times(t):
    rng = np.random.default_rng(6)
    T = _random_maps(rng, 7)
    assert _deviation(lie_from_identity_fast(T[0], t), lie_from_identity(T[0], t)) < TOL
    assert _deviation(lie_path_fast(T[0], T[1], t), lie_path(T[0], T[1], t)[0]) < TOL
    assert _deviation(lie_path_fast(T[:1], T, t), lie_path(T[:1], T, t)[0]) < TOL
    assert _deviation(lie_from_identity_fast(T, t), lie_from_identity(T, t)) < TOL


def test_endpoints():
    rng = np.random.default_rng(7)
    T0, T1 = _random_maps(rng, 50), _random_maps(rng, 50)
    out = lie_path_fast(T0, T1, [0.0, 1.0])
    assert np.allclose(out[0], T0, rtol=0, atol=1e-11 * np.abs(T0).max())
    assert np.allclose(out[1], T1, rtol=0, atol=1e-11 * np.abs(T1).max())


# ---- the scalar helpers of groups.kernels, one by one, at and across their thresholds ----------------------------

HELPER_ANGLES = [0.0, 1e-12, 1e-8, 1e-4 - 1e-12, 1e-4, 0.1 - 1e-12, 0.1, 0.5 - 1e-12, 0.5, 0.5 + 1e-12]
HELPER_ANGLES += [1.0 - 1e-12, 1.0, 1.0 + 1e-12, 2.0, np.pi - 1e-6, np.pi - 1e-9, np.pi]


def _helper_cases(rng):
    axes = np.vstack([np.eye(3), _unit(rng, 3)])
    return [(a * axis, rng.normal(size=3)) for a in HELPER_ANGLES for axis in axes]


def test_helpers_se3_exp_log_match_the_reference():
    from lieshape.groups import SE3
    from lieshape.groups import kernels as K

    cases = _helper_cases(np.random.default_rng(9))
    xi = np.array([np.concatenate(c) for c in cases])
    ref = SE3.exp(xi)
    for x, g in zip(xi, ref, strict=True):
        out = np.array(K.se3_exp(*x))
        assert np.abs(out[:9] - g[:3, :3].ravel()).max() < TOL * np.linalg.norm(g)
        assert np.abs(out[9:] - g[:3, 3]).max() < TOL * np.linalg.norm(g)
        R = g[:3, :3].ravel()
        np.testing.assert_allclose(np.array(K.so3_exp(*x[:3])), R, rtol=0, atol=TOL)
    logs = SE3.log(ref)
    for g, lg in zip(ref, logs, strict=True):
        out = np.array(K.se3_log(*g[:3, :3].ravel(), *g[:3, 3]))
        if np.linalg.norm(lg[:3]) < np.pi - 1e-3:  # at pi the axis sign is a coin flip in either code
            assert np.abs(out - lg).max() < TOL * max(1.0, np.linalg.norm(lg))


def test_helpers_quaternions_and_sines_match_the_reference():
    from lieshape.groups import kernels as K
    from lieshape.groups.quaternions import quaternion_matrix

    for w, _ in _helper_cases(np.random.default_rng(10)):
        q = np.array(K.quaternion_exp(*w))
        np.testing.assert_allclose(np.array(K.quaternion_matrix(*q)), so3_exp(w).ravel(), rtol=0, atol=TOL)
        np.testing.assert_allclose(quaternion_matrix(q).ravel(), so3_exp(w).ravel(), rtol=0, atol=TOL)
        theta = float(np.linalg.norm(w))
        if theta > 0:
            qa = np.array(K.quaternion_about(theta, *(w / theta)))
            np.testing.assert_allclose(qa, q, rtol=0, atol=TOL)
    for x in HELPER_ANGLES + [-a for a in HELPER_ANGLES]:
        s, c1 = K.sin_cos1(x)
        assert abs(s - np.sin(x)) <= 1e-16 + 1e-15 * abs(np.sin(x))
        assert abs(c1 - (-2.0 * np.sin(0.5 * x) ** 2)) <= 1e-16 + 1e-15 * abs(c1)
        a, b, c = K.so3_coefficients(abs(x))
        ap, bp = K.so3_coefficients_polynomial(abs(x))
        assert abs(a - ap) <= 1e-15 and abs(b - bp) <= 1e-15


def test_results_near_the_float64_maximum_are_finite():
    """issue 15: T^1000 of this map has entries up to 5.8e306 (representable), but the terms of L d overflowed
    in the composition [L 0; 0 1] E before their sum cancelled: NaN with ok False in both paths. L is now scaled by
    a power of 2 around the products (exact); both paths give the same finite map."""
    T = np.eye(4)
    T[:3] = [
        [1.1119321913796523, 0.00516772400184633, 0.3756669662128042, -0.1459204861844434],
        [-0.7518152418070149, -1.9177263794159185, -1.5168450676905343, -0.10727656018391574],
        [0.3344552157272492, -0.21207181516728982, -1.1607034362134585, 0.23873715236656814],
    ]
    fast = lie_from_identity_fast(T[None], [1000.0])[0, 0]
    slow = lie_from_identity(T[None], [1000.0])[0, 0]
    assert np.isfinite(fast).all() and np.isfinite(slow).all()
    assert 1e306 < np.abs(fast).max() < 1e307
    np.testing.assert_allclose(fast, slow, rtol=1e-10, atol=1e-10 * np.abs(slow).max())
    assert np.allclose(lie_from_identity_fast(T[None], [1.0])[0, 0], T, atol=1e-14)  # the path is still T's


def test_compose_linear_scales_near_the_range_exactly():
    """[L 0; 0 1] E where L d's terms overflow (1e306 x 1e3) and cancel to 0: the scaled product gives 0, and
    away from the range the scaling changes no bit."""
    from lieshape.groups.product import affine_compose_linear

    L = np.array([[1e306, 1e306, 0.0], [0.0, 1e306, 0.0], [0.0, 0.0, 1.0]])
    E = np.eye(4)
    E[:3, 3] = [1e3, -1e3, 0.0]
    with np.errstate(over="ignore"):  # row 1's -1e309 overflows, as it must
        out = affine_compose_linear(L, E)
    assert abs(out[0, 3]) <= 1e-15 * 1e309  # 1e309 - 1e309: cancelled after the scaled products (to rounding)
    assert np.isinf(out[1, 3])  # -1e309 itself: not representable, still overflows
    rng = np.random.default_rng(1)
    L2, E2 = rng.normal(size=(50, 3, 3)), np.tile(np.eye(4), (50, 1, 1))
    E2[:, :3, 3] = rng.normal(size=(50, 3))
    np.testing.assert_array_equal(affine_compose_linear(L2, E2)[:, :3], L2 @ E2[:, :3])
