"""SE(3) exp at large angles (issue 15): |w| without overflow and the coefficients on the unit axis, numpy
``groups.se3`` and numba ``groups.kernels`` together."""

from __future__ import annotations

import numpy as np
import pytest

from lieshape.groups.kernels import se3_exp as se3_exp_kernel
from lieshape.groups.se3 import SE3, rotation_angle, so3_exp


@pytest.mark.parametrize("w", [[1e200, 1e200, 0.0], [3e160, -1e160, 2e160], [1e5, 2e5, -3e5], [1e-200, 0.0, 0.0]])
def test_rotation_is_finite_and_orthonormal_at_any_angle(w):
    w = np.array(w)
    assert np.isfinite(rotation_angle(w))
    R = so3_exp(w)
    assert np.isfinite(R).all()
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(R @ w / np.abs(w).max(), w / np.abs(w).max(), atol=1e-12)  # the axis is kept


def test_rotation_angle_scaled_norm():
    assert rotation_angle(np.array([1e308, 1e308, 0.0])) == pytest.approx(np.sqrt(2) * 1e308)


@pytest.mark.parametrize("angle", [0.3, 1.0, 2.5, 40.0, 1e4, 1e7])
def test_se3_exp_translation_bounded_and_kernel_agrees(angle):
    rng = np.random.default_rng(3)
    n = rng.normal(size=3)
    n /= np.linalg.norm(n)
    x = np.concatenate([angle * n, rng.normal(size=3)])
    g = SE3.exp(x)
    assert np.isfinite(g).all()
    v = x[3:]
    assert np.linalg.norm(g[:3, 3]) <= 3.0 * np.linalg.norm(v) + 1e-12  # |V v| <= (1 + 2/th + 1 + 1/th) |v|
    k = np.array(se3_exp_kernel(*x))
    np.testing.assert_allclose(k[:9], g[:3, :3].ravel(), atol=1e-12)
    np.testing.assert_allclose(k[9:], g[:3, 3], atol=1e-12 * max(1.0, np.abs(g[:3, 3]).max()))
