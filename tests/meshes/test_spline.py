"""lie-spline (meshes.spline): keys reproduced, C1 at the keys, lie-winding for two keys, analytic twists and bends
sampled at K keys, uneven times, extrapolation."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from lieshape import shapes
from lieshape.elements import decode
from lieshape.errors import LieshapeError
from lieshape.meshes.base import reconstruct_elements
from lieshape.meshes.spline import MODELS, MeshSpline, hermite_velocities, key_velocities
from lieshape.meshes.winding import WindingInterpolation


def _diag(V):
    return float(np.linalg.norm(np.ptp(V, axis=0)))


def _max_pct(A, B, diag):
    return 100 * float(np.linalg.norm(A - B, axis=1).max()) / diag


# an uneven motion: a bar twisted by angles that do not grow steadily, at uneven times
TIMES = np.array([0.0, 0.5, 1.5, 2.0, 3.0])
ANGLES = np.array([0.0, 0.4, 1.6, 1.7, 3.0])


def _bar_spline(model):
    V, F = shapes.bar(segments=(12, 3, 3))
    keys = [shapes.twist(V, a) for a in ANGLES]
    return V, F, keys, MeshSpline(keys, F, TIMES, model=model)


@pytest.fixture(scope="module", params=MODELS)
def bar_spline(request):
    return _bar_spline(request.param)


@pytest.fixture(scope="module")
def bar_algebra():
    return _bar_spline("algebra")


def test_key_velocities_are_the_parabolas_derivatives_at_uneven_times():
    t = np.array([0.0, 0.3, 1.0, 1.2, 2.5])
    p = 1.5 - 2.0 * t + 0.7 * t**2  # a quadratic: every three-key parabola is p itself
    W = key_velocities(np.diff(p), np.diff(t))
    np.testing.assert_allclose(W, -2.0 + 1.4 * t, atol=1e-12)
    assert key_velocities(np.array([[3.0]]), np.array([2.0])).tolist() == [[1.5], [1.5]]  # two keys: the slope


def test_hermite_velocities_keep_segments_that_already_join_smoothly():
    rng = np.random.default_rng(3)
    d = np.array([0.5, 1.0, 0.25, 2.0])
    joints = rng.normal(size=(5, 7, 3))  # velocities at the keys, shared by the segments meeting there
    starts, ends = joints[:-1], joints[1:]
    np.testing.assert_allclose(hermite_velocities(starts, ends, d), joints, atol=1e-14)
    # straight segments: the parabola's velocities
    X = rng.normal(size=(4, 2))
    slope = X / d[:, None]
    np.testing.assert_allclose(hermite_velocities(slope, slope, d), key_velocities(X, d), atol=1e-14)


@pytest.mark.parametrize("model", MODELS)
def test_full_tension_stops_at_the_keys(model):
    # Kochanek-Bartels tension 1: zero velocity at every key, keys still reproduced
    V, F, keys, spline = _bar_spline(model)
    tense = MeshSpline(keys, F, TIMES, model=model, tension=1.0)
    eps, diag = 1e-5, _diag(V)
    for t, key in zip(TIMES, keys, strict=True):
        assert _max_pct(tense(t), key, diag) < 1e-10
        speed = np.abs(spline(t + eps) - spline(t - eps)).max() / (2 * eps)
        assert np.abs(tense(t + eps) - tense(t - eps)).max() / (2 * eps) < 1e-3 * speed


def test_every_key_is_reproduced(bar_spline):
    V, F, keys, spline = bar_spline
    for t, key in zip(TIMES, keys, strict=True):
        assert _max_pct(spline(t), key, _diag(V)) < 1e-10


def test_element_path_is_c1_at_the_keys(bar_algebra):
    V, F, keys, spline = bar_algebra
    G, eps = spline.group, 1e-6
    for t in TIMES[1:-1]:
        at = spline.elements(t)
        right = G.between(at, spline.elements(t + eps)) / eps
        left = G.between(spline.elements(t - eps), at) / eps
        scale = np.abs(right).max()
        assert np.abs(right - left).max() < 1e-4 * scale  # O(eps) from the second derivative
        # per-interval geodesics (C0 only) differ at the same keys by O(1)
        k = int(np.searchsorted(TIMES, t))
        chords = spline.X[k] / (TIMES[k + 1] - TIMES[k]) - spline.X[k - 1] / (TIMES[k] - TIMES[k - 1])
        assert np.abs(chords).max() > 0.1 * scale


def test_vertex_path_is_c1_at_the_keys(bar_spline):
    V, F, keys, spline = bar_spline
    eps = 1e-5
    for t in TIMES[1:-1]:
        right = (spline(t + eps) - spline(t)) / eps
        left = (spline(t) - spline(t - eps)) / eps
        assert np.abs(right - left).max() < 1e-3 * np.abs(right).max()


@pytest.mark.parametrize("shape", ["bar", "tet_bar"])
def test_fused_frames_match_the_numpy_reference(shape):
    # the kernel's corners against decode(elements(t)), and the fast reconstruction (with the placement weights of
    # t) against the reconstructor's own, inside segments, at keys and beyond both ends
    V, F = getattr(shapes, shape)()
    spline = MeshSpline([shapes.twist(V, a) for a in ANGLES], F, TIMES, model="algebra")
    diag = _diag(V)
    for t in (-0.7, 0.0, 0.2, 1.0, 1.9, 2.5, 3.0, 4.0):
        reference = spline.elements(t)
        assert np.abs(spline.corners(t) - decode(reference)).max() < 1e-12 * diag
        slow = reconstruct_elements(reference, spline.reconstructor, None, spline.placement(t))
        assert np.abs(spline(t) - slow).max() < 1e-12 * diag


class _Linear:
    """Linear blending as a two-key path, called as the spline calls a segment."""

    def __init__(self, V0, V1, F, reconstruct):
        self.V0, self.V1 = V0, V1

    def __call__(self, t):
        return (1.0 - t) * self.V0 + t * self.V1


def test_straight_segments_make_the_catmull_rom_spline():
    # the paths model with linear blending per segment: the cubic Hermite spline with the parabola's key velocities
    rng = np.random.default_rng(7)
    V, F = shapes.bar(segments=(4, 2, 2))
    keys = V + rng.normal(scale=0.3, size=(5,) + V.shape)
    spline = MeshSpline(keys, F, TIMES, segment=_Linear)
    W = key_velocities(np.diff(keys, axis=0), np.diff(TIMES))
    for t in (0.1, 0.5, 1.2, 1.9, 2.7):
        k = int(np.searchsorted(TIMES, t)) - 1
        d = TIMES[k + 1] - TIMES[k]
        tau = (t - TIMES[k]) / d
        h00, h01 = 2 * tau**3 - 3 * tau**2 + 1, 3 * tau**2 - 2 * tau**3
        h10, h11 = tau**3 - 2 * tau**2 + tau, tau**3 - tau**2
        hermite = h00 * keys[k] + h10 * d * W[k] + h01 * keys[k + 1] + h11 * d * W[k + 1]
        np.testing.assert_allclose(spline(t), hermite, rtol=0, atol=1e-9)
    for t in (-0.5, 3.5):  # beyond the ends: along the end velocity
        end = 0 if t < 0 else -1
        np.testing.assert_allclose(spline(t), keys[end] + (t - TIMES[end]) * W[end], rtol=0, atol=1e-9)


def test_two_keys_are_the_lie_winding_path():
    V, F = shapes.cylinder(rings=12, sectors=10)
    V1 = shapes.twist(V, 2.5 * np.pi)
    pair = WindingInterpolation(V, V1, F)
    spline = MeshSpline([V, V1], F)
    later = MeshSpline([V, V1], F, times=[2.0, 5.0])
    for t in (-0.5, 0.0, 0.3, 0.5, 1.0, 1.4):
        np.testing.assert_array_equal(spline(t), pair(t))
        np.testing.assert_allclose(later(2.0 + 3.0 * t), pair(t), rtol=0, atol=1e-12 * _diag(V))


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize(
    "shape, kind, total, k, bound",
    [
        ("cylinder", "twist", 2 * np.pi, 5, 0.5),
        ("bar", "twist", 2 * np.pi, 5, 0.5),
        ("tet_bar", "twist", 2 * np.pi, 5, 0.5),
        ("cylinder", "twist", 3 * np.pi, 4, 0.5),  # 1.5 pi a segment: branches past pi kept along the sequence
        ("cylinder", "twist", 3 * np.pi, 3, 0.5),  # 1.5 pi a segment, three keys
        ("cylinder", "bend", np.pi, 4, 0.5),
    ],
)
def test_analytic_motion_sampled_at_keys_is_reproduced_between_them(model, shape, kind, total, k, bound):
    V, F = getattr(shapes, shape)()
    deform = getattr(shapes, kind)
    times = np.linspace(0.0, 1.0, k)
    spline = MeshSpline([deform(V, t * total) for t in times], F, times, model=model)
    errors = [_max_pct(spline(t), deform(V, t * total), _diag(V)) for t in np.linspace(0.0, 1.0, 4 * (k - 1) + 1)]
    if model == "algebra" and k == 3 and total > 2 * np.pi:  # the geodesics of M tilt the faces of a steep twist
        bound = 1.0
    assert max(errors) < bound
    if model == "paths":  # lie-winding's per-element model: its twists and bends are exact to 0.05 %
        assert max(errors) < 0.05


@pytest.mark.parametrize("model", MODELS)
def test_uneven_times_of_a_steady_twist(model):
    V, F = shapes.cylinder()
    times = np.array([0.0, 0.15, 0.6, 0.7, 1.0])
    spline = MeshSpline([shapes.twist(V, 2 * np.pi * t) for t in times], F, times, model=model)
    for t in (0.07, 0.3, 0.45, 0.65, 0.85):
        assert _max_pct(spline(t), shapes.twist(V, 2 * np.pi * t), _diag(V)) < 0.5


@pytest.mark.parametrize("model", MODELS)
def test_extrapolation_is_finite_and_continues_a_steady_twist(model):
    V, F = shapes.cylinder()
    times = np.linspace(0.0, 1.0, 4)
    spline = MeshSpline([shapes.twist(V, 1.5 * np.pi * t) for t in times], F, times, model=model)
    for t in (-0.25, 1.25):
        assert _max_pct(spline(t), shapes.twist(V, 1.5 * np.pi * t), _diag(V)) < 0.5
    for t in (-50.0, 60.0):
        assert np.isfinite(spline(t)).all()


def test_pickles(bar_spline):
    V, F, keys, spline = bar_spline
    again = pickle.loads(pickle.dumps(spline))
    np.testing.assert_array_equal(again(0.8), spline(0.8))


def test_bad_input():
    V, F = shapes.bar(segments=(4, 2, 2))
    with pytest.raises(LieshapeError, match="at least two"):
        MeshSpline([V], F)
    with pytest.raises(LieshapeError, match="2 times for 3 frames"):
        MeshSpline([V, V, V], F, times=[0.0, 1.0])
    with pytest.raises(LieshapeError, match="strictly increasing"):
        MeshSpline([V, V, V], F, times=[0.0, 1.0, 1.0])
    with pytest.raises(LieshapeError, match="vertex count"):
        MeshSpline([V, V[:-1], V], F)
    with pytest.raises(LieshapeError, match="finite"):
        MeshSpline([V, V, V], F)(np.nan)
    with pytest.raises(LieshapeError, match="unknown spline model"):
        MeshSpline([V, V, V], F, model="cubic")
    with pytest.raises(LieshapeError, match="tension must be a finite"):
        MeshSpline([V, V, V], F, tension=np.inf)
