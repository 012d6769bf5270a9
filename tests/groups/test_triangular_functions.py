"""Divided differences of exp and log and the triangular exponential without overflow before they shrink (issue 15):
numpy references in ``groups.triangular_functions`` / ``groups.shear`` and the numba scalars of
``groups.shear_kernels``, checked against long-double direct formulas at points where the old forms gave inf or NaN."""

from __future__ import annotations

import numpy as np
import pytest

from lieshape.groups.shear import ShearTet
from lieshape.groups.shear_kernels import exp_dd1, triangular_exp
from lieshape.groups.triangular_functions import EXP, LOG, triangular_function

LD = np.longdouble


def _dd1_ld(a: float, b: float) -> float:
    a, b = LD(a), LD(b)
    return float((np.exp(b) - np.exp(a)) / (b - a))


@pytest.mark.parametrize(
    "a, b", [(-1000.0, 700.0), (700.0, -1000.0), (-800.0, -790.0), (-1500.0, -0.5), (650.0, 708.0), (-3.0, 4.0)]
)
def test_exp_dd1_is_finite_and_accurate_where_representable(a, b):
    ref = _dd1_ld(a, b)
    got = float(EXP.dd1(np.array(a), np.array(b)))
    assert np.isfinite(got)
    assert abs(got - ref) <= 1e-13 * abs(ref) * max(1.0, abs(a), abs(b)) / 10
    assert exp_dd1(a, b) == pytest.approx(got, rel=1e-12)


def test_exp_dd2_far_points_finite():
    # exp[-1000, 0, 705] = (exp[0, 705] - exp[-1000, 0]) / 1705 ~ e^705 / (705 * 1705): representable, though
    # exp[0, 705] e^0 alone is fine and e^((a+b)/2) sinh(u) of the old form overflowed at |u| > 710
    x = np.array([-1000.0, 0.0, 705.0])
    ref = float((LD(_dd1_ld(0.0, 705.0)) - LD(_dd1_ld(-1000.0, 0.0))) / LD(1705.0))
    got = float(EXP.dd2(*x))
    assert np.isfinite(got) and got == pytest.approx(ref, rel=1e-12)


def test_log_dd1_of_huge_points_does_not_overflow():
    got = float(LOG.dd1(np.array(1e308), np.array(1.5e308)))
    ref = float((np.log(LD(1.5e308)) - np.log(LD(1e308))) / (LD(1.5e308) - LD(1e308)))
    assert got == pytest.approx(ref, rel=1e-12)


def test_scaled_exp_shift_instead_of_product():
    """s A = exp(X + sigma I): shear e^800 times scale e^-800 is 1, where exp(X) e^sigma is inf * 0 = NaN."""
    x = np.array([3.0, 800.0, 2.0, -1.0, 800.0])
    sigma = -800.0
    L = ShearTet.scaled_exp(x, sigma)
    assert np.isfinite(L).all()
    assert L[1, 1] == pytest.approx(1.0) and L[2, 2] == pytest.approx(1.0)
    with np.errstate(over="ignore", invalid="ignore"):
        assert not np.isfinite(ShearTet.exp(x) * np.exp(sigma)).all()  # the product form
    k = triangular_exp(sigma, 800.0 + sigma, 800.0 + sigma, 3.0, 2.0, -1.0)
    np.testing.assert_allclose(k, [L[0, 0], L[0, 1], L[0, 2], L[1, 1], L[1, 2], L[2, 2]], rtol=1e-12, atol=0)


@pytest.mark.parametrize("spread", [0.02, 0.5, 3.0, 50.0])
def test_triangular_exp_kernel_matches_reference(spread):
    rng = np.random.default_rng(int(spread * 100))
    for _ in range(50):
        lam = rng.normal(scale=spread, size=3) + rng.normal(scale=200.0)
        off = rng.normal(size=3)
        T = np.array([[lam[0], off[0], off[1]], [0.0, lam[1], off[2]], [0.0, 0.0, lam[2]]])
        F = triangular_function(T, EXP)
        k = triangular_exp(lam[0], lam[1], lam[2], off[0], off[1], off[2])
        ref = np.array([F[0, 0], F[0, 1], F[0, 2], F[1, 1], F[1, 2], F[2, 2]])
        assert np.isfinite(ref).all()
        np.testing.assert_allclose(k, ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())
