"""The carrier / rest split of element rotations (meshes/carrier.py, experimental)."""

import numpy as np

from lieshape import shapes
from lieshape.groups.se3 import so3_exp
from lieshape.meshes.carrier import CarrierInterpolation, best_angle_about
from lieshape.meshes.interpolate import MeshInterpolation

TIMES = (0.25, 0.5, 0.75, -0.25, 1.25)


def _max_pct(path, V, deform, angle):
    diag = np.linalg.norm(V.max(0) - V.min(0))
    return 100 * max(np.linalg.norm(path(t) - deform(V, t * angle), axis=1).max() for t in TIMES) / diag


def test_best_angle_about_recovers_the_angle_and_leaves_the_smallest_rest():
    rng = np.random.default_rng(0)
    n = rng.normal(size=(50, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    alpha = rng.uniform(-np.pi + 1e-3, np.pi - 1e-3, 50)
    assert np.allclose(best_angle_about(so3_exp(n * alpha[:, None]), n), alpha)
    W = so3_exp(n * alpha[:, None]) @ so3_exp(rng.normal(scale=0.2, size=(50, 3)))
    psi = best_angle_about(W, n)
    tr = lambda a: np.trace(np.swapaxes(so3_exp(n * a[:, None]), 1, 2) @ W, axis1=1, axis2=2)  # noqa: E731
    assert np.all(tr(psi) >= tr(psi + 1e-3) - 1e-12) and np.all(tr(psi) >= tr(psi - 1e-3) - 1e-12)


def test_carrier_path_ends_at_both_meshes():
    V, F = shapes.tet_bar()
    V1 = shapes.twist(V, 2 * np.pi)
    path = CarrierInterpolation(V, V1, F)
    assert np.allclose(path(0.0), V, atol=1e-9)
    assert np.allclose(path(1.0), V1, atol=1e-9)


def test_known_axis_carrier_follows_a_3pi_twist_of_the_tet_bar():
    # lie-unwrap loses the branch at the 2 pi band (tilted element frames): 17.7 %; the carrier about z: ~1.8 %
    V, F = shapes.tet_bar()
    angle = 3 * np.pi
    V1 = shapes.twist(V, angle)
    assert _max_pct(MeshInterpolation(V, V1, F, "lie-unwrap"), V, shapes.twist, angle) > 10.0
    assert _max_pct(CarrierInterpolation(V, V1, F, axes=[0.0, 0.0, 1.0]), V, shapes.twist, angle) < 2.5
