"""lie-adaptive (meshes.adaptive): keys, rigid motions and analytic twists as lie-winding; linear blending's
accuracy on a simulated crumple, where lie-winding is worse."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.spatial.transform import Rotation

from lieshape import shapes
from lieshape.errors import LieshapeError
from lieshape.groups import SE3
from lieshape.meshes.adaptive import AdaptiveInterpolation, linear_weights, smoothstep, unfit_share, whole_components
from lieshape.meshes.methods import interpolation
from lieshape.registry import DEFAULT_MESH_INTERPOLATION

TIMES = (0.25, 0.5, 0.75, -0.25, 1.25)


@pytest.fixture(scope="module")
def crumple():
    """A small collapse (1280 faces, 24 frames; the benchmark's has 20480 faces and 53 frames)."""
    return shapes.collapse(level=3, frames=24, cache=False)


def _mean_error(frames, F, method, gap):
    diag = np.linalg.norm(np.ptp(frames[0], axis=0))
    errs = []
    for k in range(len(frames) - gap):
        path = interpolation(frames[k], frames[k + gap], F, method)
        errs += [np.linalg.norm(path(j / gap) - frames[k + j], axis=1).mean() / diag for j in range(1, gap)]
    return float(np.mean(errs))


def test_it_is_the_default():
    assert DEFAULT_MESH_INTERPOLATION == "lie-adaptive"
    V, F = shapes.bar(segments=(6, 2, 2))
    assert isinstance(interpolation(V, shapes.twist(V, 1.0), F), AdaptiveInterpolation)


@pytest.mark.parametrize("maker", [shapes.bar, shapes.tet_bar])
def test_keys_and_rigid_motions_are_exact(maker):
    V, F = maker()
    diag = np.linalg.norm(np.ptp(V, axis=0))
    twisted = shapes.twist(V, 3 * np.pi)
    path = AdaptiveInterpolation(V, twisted, F)
    assert np.abs(path(0.0) - V).max() < 1e-10 * diag
    assert np.abs(path(1.0) - twisted).max() < 1e-10 * diag
    g = np.eye(4)
    g[:3, :3] = Rotation.from_rotvec(2.5 * np.array([0.3, -0.5, 0.81]) / np.linalg.norm([0.3, -0.5, 0.81])).as_matrix()
    g[:3, 3] = [0.4, -1.0, 2.0]
    V1 = V @ g[:3, :3].T + g[:3, 3]
    path = AdaptiveInterpolation(V, V1, F)
    assert path.weights.max() < 1e-6  # every element path fits: no linear corners
    xi = SE3.log(g[None])[0]
    for t in TIMES:
        gt = SE3.exp(t * xi[None])[0]
        assert np.abs(path(t) - (V @ gt[:3, :3].T + gt[:3, 3])).max() < 1e-9 * diag


def test_keys_of_a_crumple_are_exact(crumple):
    frames, F = crumple
    diag = np.linalg.norm(np.ptp(frames[0], axis=0))
    path = AdaptiveInterpolation(frames[6], frames[10], F)
    assert path.weights.max() > 0.99  # folds: linear corners somewhere
    assert np.abs(path(0.0) - frames[6]).max() < 1e-10 * diag
    assert np.abs(path(1.0) - frames[10]).max() < 1e-10 * diag


@pytest.mark.parametrize(
    "maker, kind, angle",
    [
        (shapes.bar, "twist", 3 * np.pi),  # measured 0.114 % (lie-winding 0.118)
        (shapes.cylinder, "twist", 3 * np.pi),  # 0.119 (0.019)
        (shapes.tet_bar, "twist", 3 * np.pi),  # 0.225 (0.209)
        (shapes.tet_bar, "bend", 1.5 * np.pi),  # 0.193 (0.183)
    ],
)
def test_analytic_in_betweens_stay_within_half_a_percent(maker, kind, angle):
    V, F = maker()
    deform = getattr(shapes, kind)
    diag = np.linalg.norm(np.ptp(V, axis=0))
    path = AdaptiveInterpolation(V, deform(V, angle), F)
    err = max(np.linalg.norm(path(t) - deform(V, t * angle), axis=1).max() for t in TIMES) / diag
    assert 100 * err < 0.5


@pytest.mark.parametrize("gap", [2, 4])
def test_a_simulated_crumple_is_in_betweened_as_well_as_linear_blending(crumple, gap):
    # measured (level 3, 24 frames): gap 2 linear 0.10734 %, lie-winding 0.13304, lie-adaptive 0.10734;
    # gap 4: 0.24099, 0.27808, 0.24096
    frames, F = crumple
    linear = _mean_error(frames, F, "linear", gap)
    winding = _mean_error(frames, F, "lie-winding", gap)
    adaptive = _mean_error(frames, F, "lie-adaptive", gap)
    assert winding > 1.1 * linear  # the problem: constant-speed turns of folding faces
    assert adaptive < 1.001 * linear


def test_unfit_share_and_weights():
    rng = np.random.default_rng(3)
    own = rng.normal(size=(4, 3, 3))
    linear = own + rng.normal(size=(4, 3, 3))
    # followed exactly (up to a shift per element): 0; not at all (the mesh went linear): 1
    np.testing.assert_allclose(unfit_share(own, linear, own + [1.0, 2.0, 3.0]), 0.0, atol=1e-12)
    np.testing.assert_allclose(unfit_share(own, linear, linear), 1.0)
    assert unfit_share(own, own, linear).tolist() == [0.0] * 4  # no turn of its own: nothing to miss
    np.testing.assert_allclose(smoothstep(np.array([0.0, 0.1, 0.3, 0.5, 0.7]), (0.1, 0.5)), [0, 0, 0.5, 1, 1])
    chain = sp.diags([np.ones(4), np.ones(4)], [-1, 1], shape=(5, 5)).tocsr()  # 5 elements in a row
    rho = np.array([0.0, 0.0, 0.0, 0.0, 1.0])
    assert linear_weights(rho, chain, rings=0).tolist() == [0, 0, 0, 0, 1]
    assert linear_weights(rho, chain, rings=2).tolist() == [0, 0, 1, 1, 1]
    assert linear_weights(rho, chain, rings=0, floor=np.full(5, 0.25)).tolist() == [0.25] * 4 + [1]


def test_least_squares_reconstruction_is_refused():
    V, F = shapes.bar(segments=(6, 2, 2))
    with pytest.raises(LieshapeError, match="poisson only"):
        interpolation(V, shapes.twist(V, 1.0), F, "lie-adaptive", "ls")


def test_a_component_leaning_linear_goes_linear_as_a_whole():
    # two components of 10 elements each (chains): the first 9 of 10 lean linear, the second 3 of 10
    chain = sp.diags([np.ones(9), np.ones(9)], [-1, 1], shape=(10, 10))
    A = sp.block_diag([chain, chain]).tocsr()
    w = np.array([1.0] * 8 + [0.6, 0.0] + [1.0] * 3 + [0.0] * 7)
    out = whole_components(w, A)
    assert out[:10].tolist() == [1.0] * 10
    np.testing.assert_array_equal(out[10:], w[10:])
