"""The properties of the interpolation proved in the thesis (Lemmas 2.4.1-2.4.5, Theorem 2.5.1), each on >= 1000
random cases (fixed seeds, batched), plus finiteness of lie_path on hard maps and extrapolation."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import scipy.linalg

from lieshape.affine.lie import interpolate_elements, lie_from_identity, lie_path
from lieshape.elements import Canonical, compose_affine, decompose_affine
from lieshape.groups import SE3, TET, Element, ShearTet

N = 1000
PI = np.pi
T_GRID = np.linspace(0.0, 1.0, 11)
T_WIDE = np.array([-2.0, -1.0, -0.5, 0.0, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0])


# --------------------------------------------------------------------------------------------------------------
# Random maps
# --------------------------------------------------------------------------------------------------------------
def rotations(rng, n, max_angle=PI - 1e-3, translation=5.0):
    axis = rng.normal(size=(n, 3))
    axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
    angle = rng.uniform(0, max_angle, n)
    x = np.concatenate([angle[:, None] * axis, translation * rng.normal(size=(n, 3))], axis=-1)
    return SE3.exp(x)


def shears(rng, n, off=1.0, diag=0.7):
    x = np.zeros((n, 5))
    x[:, [0, 2, 3]] = off * rng.normal(size=(n, 3))
    x[:, [1, 4]] = diag * rng.normal(size=(n, 2))
    return ShearTet.exp(x)


def scales(rng, n):
    return np.exp(rng.uniform(-2, 2, n))


def element(E=None, A=None, s=None, n=N):
    E = np.broadcast_to(np.eye(4), (n, 4, 4)) if E is None else E
    A = np.broadcast_to(np.eye(3), (n, 3, 3)) if A is None else A
    s = np.ones(n) if s is None else s
    return Element(E, A, s)


def general_maps(rng, n):
    return compose_affine(element(rotations(rng, n), shears(rng, n), scales(rng, n), n))


def rel_err(a, b):
    """Per-map relative Frobenius error, broadcasting over leading axes."""
    return np.linalg.norm(a - b, axis=(-2, -1)) / np.linalg.norm(b, axis=(-2, -1))


def matrix_power_scipy(T, t):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        P = scipy.linalg.fractional_matrix_power(T, t)
    assert np.abs(np.imag(P)).max() <= 1e-12
    return np.real(P)


# --------------------------------------------------------------------------------------------------------------
# Lemma 2.4.1: steady interpolation, T_t = T^t
# --------------------------------------------------------------------------------------------------------------
def steady_cases(rng):
    return {
        "A": compose_affine(element(A=shears(rng, N))),
        "S": compose_affine(element(s=scales(rng, N))),
        "E": compose_affine(element(E=rotations(rng, N))),
        "AS": compose_affine(element(A=shears(rng, N), s=scales(rng, N))),
        "A-large-shear": compose_affine(element(A=shears(rng, N, off=20.0, diag=2.0))),
    }


@pytest.mark.parametrize("kind", ["A", "S", "E", "AS", "A-large-shear"])
def test_lemma_2_4_1_steady_semigroup(kind):
    """T_a T_b = T_(a+b) for all real a, b (batched over 1000 maps), T_0 = I, T_1 = T, T_-1 = T^-1."""
    T = steady_cases(np.random.default_rng(1))[kind]
    a = np.array([-1.3, -0.5, 0.2, 0.5, 0.7, 1.0, 2.0])
    b = np.array([0.4, 0.5, -0.2, 0.5, 0.3, 1.0, -3.0])
    Ta, Tb, Tab = lie_from_identity(T, a), lie_from_identity(T, b), lie_from_identity(T, a + b)
    # rounding in the product is relative to |T_a| |T_b|, which exceeds |T_(a+b)| for large shears
    size = np.linalg.norm(Ta, axis=(-2, -1)) * np.linalg.norm(Tb, axis=(-2, -1))
    assert (np.linalg.norm(Ta @ Tb - Tab, axis=(-2, -1)) / size).max() <= 1e-13
    tol = 1e-12 if kind != "A-large-shear" else 1e-10
    ends = lie_from_identity(T, [0.0, 1.0, -1.0, 2.0])
    np.testing.assert_allclose(ends[0], np.broadcast_to(np.eye(4), T.shape), atol=1e-15)
    assert rel_err(ends[1], T).max() <= tol
    assert rel_err(ends[2], np.linalg.inv(T)).max() <= tol
    assert rel_err(ends[3], T @ T).max() <= tol


@pytest.mark.parametrize("kind", ["A", "S", "E", "AS", "A-large-shear"])
def test_lemma_2_4_1_matches_matrix_power(kind):
    """T_t = T^t with T^t from scipy (fractional_matrix_power and expm(t logm T)) on a subset."""
    T = steady_cases(np.random.default_rng(2))[kind][:40]
    t = np.array([-0.7, 0.3, 0.5, 1.7])
    Tt = lie_from_identity(T, t)
    logs = [np.real(scipy.linalg.logm(Ti)) for Ti in T]  # once per map, for every t
    for k, tk in enumerate(t):
        for i in range(len(T)):
            ref = matrix_power_scipy(T[i], tk)
            ref2 = scipy.linalg.expm(tk * logs[i])
            assert rel_err(ref, ref2) <= 1e-9  # the two references agree
            assert rel_err(Tt[k, i], ref2) <= 1e-10, (kind, tk, i)


def test_lemma_2_4_1_is_not_true_for_general_maps():
    """The steady-semigroup test can fail: for T = A S E with both shear and rotation, T_a T_b != T_(a+b)."""
    T = general_maps(np.random.default_rng(3), N)
    Ta, Tb, Tab = (lie_from_identity(T, [v])[0] for v in (0.5, 0.5, 1.0))
    err = rel_err(Ta @ Tb, Tab)
    assert np.median(err) > 1e-3


# --------------------------------------------------------------------------------------------------------------
# Lemmas 2.4.2 and 2.4.3: volume
# --------------------------------------------------------------------------------------------------------------
def test_lemma_2_4_2_volume_preservation():
    rng = np.random.default_rng(4)
    A = shears(rng, N, off=3.0, diag=1.0)
    s = (A[:, 1, 1] * A[:, 2, 2]) ** (-1.0 / 3.0)  # det(A) s^3 = 1
    T = compose_affine(element(rotations(rng, N), A, s))
    np.testing.assert_allclose(np.linalg.det(T), 1.0, rtol=1e-12)
    dets = np.linalg.det(lie_from_identity(T, T_GRID)[..., :3, :3])
    np.testing.assert_allclose(dets, 1.0, rtol=1e-11)


def test_lemma_2_4_3_monotone_volume():
    rng = np.random.default_rng(5)
    T = general_maps(rng, N)
    det1 = np.linalg.det(T[:, :3, :3])
    grid = np.linspace(0.0, 1.0, 41)
    dets = np.linalg.det(lie_from_identity(T, grid)[..., :3, :3])  # (41, N)
    np.testing.assert_allclose(dets, det1[None, :] ** grid[:, None], rtol=1e-11)
    steps = np.diff(dets, axis=0)
    sign = np.sign(np.log(det1))
    assert (steps * sign > 0).all()  # strictly increasing if det T > 1, decreasing if < 1
    assert ((det1 > 1).mean() > 0.2) and ((det1 < 1).mean() > 0.2)  # both cases are exercised
    # det T_t = det(T)^t for extrapolation too
    wide = np.linalg.det(lie_from_identity(T, T_WIDE)[..., :3, :3])
    np.testing.assert_allclose(wide, det1[None, :] ** T_WIDE[:, None], rtol=1e-10)


def test_volume_along_lie_path_between_two_maps():
    """Along p0 exp(t log(p0^-1 p1)) the volume is det(T0)^(1-t) det(T1)^t (no overshoot, monotone)."""
    rng = np.random.default_rng(6)
    T0, T1 = general_maps(rng, N), general_maps(rng, N)
    path, ok = lie_path(T0, T1, T_GRID)
    assert ok.all()
    d0, d1 = np.linalg.det(T0[:, :3, :3]), np.linalg.det(T1[:, :3, :3])
    ref = d0[None] ** (1 - T_GRID[:, None]) * d1[None] ** T_GRID[:, None]
    np.testing.assert_allclose(np.linalg.det(path[..., :3, :3]), ref, rtol=1e-10)


# --------------------------------------------------------------------------------------------------------------
# Lemma 2.4.4: isometries stay isometries
# --------------------------------------------------------------------------------------------------------------
def test_lemma_2_4_4_isometry():
    rng = np.random.default_rng(7)
    T = compose_affine(element(E=rotations(rng, N, max_angle=PI - 1e-6)))
    Tt = lie_from_identity(T, T_GRID)
    L = Tt[..., :3, :3]
    np.testing.assert_allclose(L @ np.swapaxes(L, -1, -2), np.broadcast_to(np.eye(3), L.shape), atol=1e-13)
    np.testing.assert_allclose(np.linalg.det(L), 1.0, atol=1e-13)
    x, y = rng.normal(size=(2, N, 3)) * 10
    dist = np.linalg.norm(np.einsum("tnij,nj->tni", L, x - y), axis=-1)
    np.testing.assert_allclose(dist, np.broadcast_to(np.linalg.norm(x - y, axis=-1), dist.shape), rtol=1e-12)
    # and T_t is the SE(3) geodesic E^t
    ref = SE3.exp(T_GRID[:, None, None] * SE3.log(T)[None])
    assert rel_err(Tt, ref).max() <= 1e-12


def test_lemma_2_4_4_fails_with_shear():
    """Control: a map with shear is not an isometry, so the isometry check above can fail."""
    rng = np.random.default_rng(8)
    T = general_maps(rng, 50)
    L = lie_from_identity(T, [0.5])[0, :, :3, :3]
    assert np.abs(L @ np.swapaxes(L, -1, -2) - np.eye(3)).max() > 1e-2


# --------------------------------------------------------------------------------------------------------------
# Lemma 2.4.5 (reversibility) and Theorem 2.5.1 (invariance to the canonical element)
# --------------------------------------------------------------------------------------------------------------
def random_elements(rng, n, k):
    """Positively oriented tets (k = 4) or triangles (k = 3) of sizes ~1, rotated anywhere."""
    V = rng.normal(size=(n, k, 3))
    if k == 4:
        vol = np.einsum("ni,ni->n", np.cross(V[:, 1] - V[:, 0], V[:, 2] - V[:, 0]), V[:, 3] - V[:, 0])
        V[vol < 0] = V[vol < 0][:, [0, 2, 1, 3]]
        keep = np.abs(vol) > 0.05
    else:
        keep = np.linalg.norm(np.cross(V[:, 1] - V[:, 0], V[:, 2] - V[:, 0]), axis=-1) > 0.05
    return V[keep][:n]


def size_of(V):
    return np.abs(V - V.mean(axis=-2, keepdims=True)).max(axis=(-2, -1))


@pytest.mark.parametrize("k", [4, 3], ids=["tets", "triangles"])
def test_lemma_2_4_5_reversibility(k):
    rng = np.random.default_rng(9 + k)
    P = random_elements(rng, 1300, k)
    Q = random_elements(rng, len(P) * 2, k)[: len(P)]
    assert len(P) >= N
    t = np.linspace(0, 1, 6)
    forward = interpolate_elements(P, Q, t)
    backward = interpolate_elements(Q, P, 1 - t)
    scale = np.maximum(size_of(P), size_of(Q))
    err = np.abs(forward - backward).max(axis=(-2, -1)) / scale
    assert err.max() <= 1e-10
    np.testing.assert_allclose(forward[0], P, atol=1e-12 * scale.max())
    np.testing.assert_allclose(forward[-1], Q, atol=1e-10 * scale.max())


# Canonical elements of different shapes, sizes and placements.
CANONICAL_TETS = [
    np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 0, 1]]),
    np.array([[0.2, -0.1, 0.3], [1.5, 0.2, -0.4], [0.4, 1.3, 0.1], [0.1, 0.6, 1.4]]),
    np.array([[3.0, 1.0, -2.0], [3.0, 4.0, -2.0], [0.5, 2.0, -1.0], [2.0, 2.0, 1.0]]) * 0.1,
]
CANONICAL_TRIANGLES = [
    np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0]]),
    np.array([[0.5, 0.1, -0.2], [1.2, 0.9, 0.3], [-0.4, 1.1, 0.6]]),
    np.array([[2.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 1.0]]),
]


@pytest.mark.parametrize("k", [4, 3], ids=["tets", "triangles"])
def test_theorem_2_5_1_canonical_invariance(k):
    rng = np.random.default_rng(20 + k)
    P = random_elements(rng, 1300, k)
    Q = random_elements(rng, len(P) * 2, k)[: len(P)]
    assert len(P) >= N
    t = np.array([0.0, 0.3, 0.5, 0.8, 1.0, 1.5])
    verts = CANONICAL_TETS if k == 4 else CANONICAL_TRIANGLES
    results = [interpolate_elements(P, Q, t, canonical=Canonical.from_vertices(v)) for v in verts]
    results.append(interpolate_elements(P, Q, t))  # default canonical
    scale = np.maximum(size_of(P), size_of(Q))
    for r in results[1:]:
        err = np.abs(r - results[0]).max(axis=(-2, -1)) / scale
        assert err.max() <= 1e-10
    # the representations themselves do depend on the canonical element (the theorem is not vacuous)
    from lieshape.elements import encode

    e1 = encode(P, Canonical.from_vertices(verts[1]))
    e0 = encode(P)
    assert np.abs(e1.A - e0.A).max() > 1e-2


# --------------------------------------------------------------------------------------------------------------
# lie_path: finite everywhere, correct endpoints
# --------------------------------------------------------------------------------------------------------------
def hard_maps(rng, n):
    """Pairs (T0, T1) whose relative rotation is pi - 1e-9, with shears up to 100 and scales e^-3 .. e^3."""
    axis = rng.normal(size=(n, 3))
    axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
    E0 = rotations(rng, n, max_angle=PI)
    rel = SE3.exp(np.concatenate([(PI - 1e-9) * axis, rng.normal(size=(n, 3))], axis=-1))
    E1 = E0 @ rel
    A0 = shears(rng, n, off=30.0, diag=1.0)
    x = np.zeros((n, 5))
    x[:, [0, 2, 3]] = rng.uniform(-100, 100, (n, 3))
    x[:, [1, 4]] = rng.uniform(-3, 3, (n, 2))
    A1 = ShearTet.exp(x)
    s0, s1 = np.exp(rng.uniform(-3, 3, (2, n)))
    return compose_affine(element(E0, A0, s0, n)), compose_affine(element(E1, A1, s1, n))


def test_lie_path_finite_on_hard_maps_and_extrapolation():
    rng = np.random.default_rng(30)
    T0, T1 = hard_maps(rng, N)
    path, ok = lie_path(T0, T1, T_WIDE)
    assert ok.all()
    assert path.shape == (len(T_WIDE), N, 4, 4)
    assert np.isfinite(path).all()
    assert (np.linalg.det(path[..., :3, :3]) > 0).all()
    i0, i1 = list(T_WIDE).index(0.0), list(T_WIDE).index(1.0)
    assert rel_err(path[i0], T0).max() <= 1e-12
    assert rel_err(path[i1], T1).max() <= 1e-9


@pytest.mark.parametrize("angle", [PI - 1e-9, PI - 1e-6, PI, 1e-9, 0.0])
def test_lie_path_finite_at_special_rotations(angle):
    """Pure rotations by angle about random axes, shear up to 100: finite, with the right endpoints."""
    rng = np.random.default_rng(31)
    n = 200
    axis = rng.normal(size=(n, 3))
    axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
    E = SE3.exp(np.concatenate([angle * axis, np.zeros((n, 3))], axis=-1))
    x = np.zeros((n, 5))
    x[:, [0, 2, 3]] = rng.uniform(-100, 100, (n, 3))
    T1 = compose_affine(element(E, ShearTet.exp(x), np.ones(n), n))
    T0 = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
    path, _ = lie_path(T0, T1, T_WIDE)
    assert np.isfinite(path).all()
    assert rel_err(path[list(T_WIDE).index(1.0)], T1).max() <= 1e-10
    np.testing.assert_array_equal(path[list(T_WIDE).index(0.0)], T0)


def test_lie_path_finite_on_random_orientation_preserving_maps():
    """Random maps with condition numbers up to 1e6 (any rotation, any shear): always finite, det > 0."""
    rng = np.random.default_rng(32)
    n = N
    Q1 = np.linalg.qr(rng.normal(size=(n, 3, 3)))[0]
    Q2 = np.linalg.qr(rng.normal(size=(n, 3, 3)))[0]
    sv = 10.0 ** rng.uniform(-3, 3, (n, 3))
    L = Q1 @ (sv[:, :, None] * Q2)
    L[np.linalg.det(L) < 0] *= -1
    T1 = np.zeros((n, 4, 4))
    T1[:, :3, :3] = L
    T1[:, :3, 3] = rng.normal(size=(n, 3)) * 100
    T1[:, 3, 3] = 1
    T0 = general_maps(rng, n)
    path, _ = lie_path(T0, T1, T_WIDE)
    assert np.isfinite(path).all()
    inside = (T_WIDE >= 0) & (T_WIDE <= 1)  # outside, cond reaches 1e18 and a floating-point det means nothing
    assert (np.linalg.det(path[inside][..., :3, :3]) > 0).all()
    assert rel_err(path[list(T_WIDE).index(0.0)], T0).max() <= 1e-12
    assert rel_err(path[list(T_WIDE).index(1.0)], T1).max() <= 1e-8


def test_lie_from_identity_is_lie_path_from_identity():
    rng = np.random.default_rng(33)
    T = general_maps(rng, N)
    I4 = np.broadcast_to(np.eye(4), T.shape).copy()
    a = lie_from_identity(T, T_WIDE)
    b, _ = lie_path(I4, T, T_WIDE)
    assert rel_err(a, b).max() <= 1e-12
    # eq. 2.2: T_t = exp(t log A) exp(t log S) exp(t log E), factor by factor
    e = decompose_affine(T)
    t = 0.37
    ref = compose_affine(TET.exp(t * TET.log(e)))
    assert rel_err(lie_from_identity(T, [t])[0], ref).max() <= 1e-13
