"""The long-double exponential reference against scipy's expm, and past the float64 range."""

import numpy as np
import scipy.linalg

from lieshape.linalg.long_double import LD, expm_long_double


def test_equals_scipy_expm_on_random_matrices():
    rng = np.random.default_rng(7)
    M = rng.normal(size=(20, 4, 4)) * rng.uniform(0.01, 3.0, size=(20, 1, 1))
    want = np.stack([scipy.linalg.expm(m) for m in M])
    np.testing.assert_allclose(expm_long_double(M).astype(float), want, rtol=1e-12, atol=1e-13)


def test_finite_where_float64_overflows():
    X = np.diag([800.0, -800.0, 0.0])[None]  # e^800 ~ 1e347: beyond float64, within long double
    E = expm_long_double(X)
    if np.finfo(LD).max > 1e400:  # x87 long double (not on platforms where it is float64)
        assert np.isfinite(E).all() and np.isclose(float(np.log(E[0, 0, 0])), 800.0)
        np.testing.assert_allclose(float(E[0, 1, 1] * E[0, 0, 0]), 1.0, rtol=1e-15)
