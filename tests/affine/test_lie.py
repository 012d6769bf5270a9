"""Issue 15, numerics: the Lie interpolation of affine maps and elements is finite wherever its exact result is
representable in float64, NaN with ok False where it is not, refuses t = NaN / inf, is scale-invariant in its
checks, and round-trips exp(log T) on ill-conditioned maps at least as well as scipy's expm(logm(T)).

"Representable" is judged by an independent long-double reference (``examples/affine_robustness.py``, exponent range
1e+-4932); ``examples/affine_robustness.py --maps 125000`` runs the same checks over 10^6 maps.
"""

from __future__ import annotations

import importlib.util
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from _maps import affine
from lieshape.affine.fast import lie_from_identity_fast, lie_path_fast
from lieshape.affine.interpolate import interpolate_elements, interpolate_maps
from lieshape.affine.lie import lie_from_identity, lie_path
from lieshape.affine.sampling import random_affine_maps
from lieshape.elements import check_affine
from lieshape.errors import NonFiniteError
from lieshape.groups.se3 import so3_exp

_spec = importlib.util.spec_from_file_location(
    "affine_robustness", Path(__file__).resolve().parents[2] / "examples" / "affine_robustness.py"
)
robust = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(robust)

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")


def _check_finite_where_representable(T: np.ndarray, t: float) -> None:
    with np.errstate(all="ignore"):
        ref = robust.representable(robust.reference_from_identity(T, t))
    paths, ok = interpolate_maps(T, [t])
    fast = np.isfinite(paths[0]).all(axis=(-2, -1))
    numpy_ = np.isfinite(lie_from_identity(T, [t])[0]).all(axis=(-2, -1))
    assert not (ref & ~fast).any(), np.flatnonzero(ref & ~fast)
    assert not (ref & ~numpy_).any(), np.flatnonzero(ref & ~numpy_)
    np.testing.assert_array_equal(ok, fast)
    assert np.isnan(paths[0][~fast]).all()  # not representable: NaN throughout, never a half-finite map


@pytest.mark.parametrize("t", [90.0, 100.0, 300.0, 1000.0, 1e4, -1e4])
def test_generic_maps_finite_at_large_t(t):
    """Regression: NaN with ok=True for 6/3000 maps at t = 100, 424 at 300, 2248 at 1000, all at >= 1e4."""
    _check_finite_where_representable(random_affine_maps(np.random.default_rng(15), 3000), t)


def test_shear_overflow_times_scale_underflow_is_finite():
    """The mechanism: A^t overflows, s^t underflows, s^t A^t = 1 (diag(0.5, 1, 1): s = 1/2, A = diag(1, 2, 2))."""
    T = affine(np.diag([0.5, 1.0, 1.0]) @ so3_exp(np.array([0.0, 0.0, 0.3])))
    for t in (1100.0, 3000.0):
        for out in (interpolate_maps(T, [t])[0][0, 0], lie_from_identity(T, [t])[0, 0]):
            assert np.isfinite(out[1:3]).all()
            assert np.isnan(out).all() or np.isfinite(out).all()


def test_not_representable_is_nan_with_ok_false():
    T = affine(np.diag([2.0, 2.0, 2.0]))
    paths, ok = interpolate_maps(T, [0.5, 2000.0])  # 2^2000 does not exist in float64
    assert not ok[0] and np.isnan(paths[1]).all() and np.isfinite(paths[0]).all()
    p, ok = lie_path(np.eye(4)[None], T[None], [2000.0])
    assert not ok[0] and np.isnan(p).all()


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_t_is_refused(bad):
    T = random_affine_maps(np.random.default_rng(0), 2)
    P = np.array([[[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 0, 1]]])
    calls = [
        lambda: interpolate_maps(T, [0.5, bad]),
        lambda: interpolate_maps(T, bad, to=T),
        lambda: interpolate_elements(P, 2 * P, [bad]),
        lambda: interpolate_elements(P, 2 * P, [bad], method="polar"),
        lambda: lie_path(T, T, [bad]),
        lambda: lie_from_identity(T, bad),
        lambda: lie_path_fast(T, T, [bad]),
        lambda: lie_from_identity_fast(T, [bad]),
    ]
    for call in calls:
        with pytest.raises(NonFiniteError, match="t must be finite"):
            call()


def test_det_one_shears_and_huge_or_tiny_maps_are_accepted():
    for k, entries in ((1e6, ([0, 1], [1, 2])), (1e10, ([0], [2])), (-1e12, ([1], [2]))):
        S = np.eye(4)
        S[entries] = k
        check_affine(S)
        paths, ok = interpolate_maps(S, [0.5, 1.0])
        assert ok[0]
        np.testing.assert_allclose(paths[1, 0], S, rtol=0, atol=1e-15 * abs(k))
    T = random_affine_maps(np.random.default_rng(2), 20)
    for scale in (1e200, 1e-200):
        Ts = T.copy()
        Ts[:, :3, :] *= scale
        paths, ok = interpolate_maps(Ts, [1.0])
        assert ok.all()
        np.testing.assert_allclose(paths[0][:, :3] / scale, T[:, :3], atol=1e-12)  # (eps * log(scale) relative)
    with pytest.raises(Exception, match="orientation"):
        check_affine(affine(np.diag([1.0, 1.0, -1.0])))
    with pytest.raises(Exception, match="orientation"):
        check_affine(affine(np.array([[1.0, 0, 0], [0, 1, 0], [1, 1, 1e-16]])))  # rows nearly dependent
    check_affine(affine(np.diag([1.0, 1.0, 1e-16])))  # an anisotropic scale: rows orthogonal, accepted


def _ill_conditioned(rng, n):
    T = random_affine_maps(rng, n, shear=0.5, log_scale=0.1)
    U, _, Vt = np.linalg.svd(T[:, :3, :3])
    T[:, :3, :3] = U @ (np.array([1.0, 1.0, 1e-13])[:, None] * Vt)
    return T


def test_exp_log_on_ill_conditioned_maps_at_least_as_good_as_scipy():
    """Regression: 2.2e-6 vs scipy's 2.4e-8 (relative, condition ~1e13); shears 1e6 likewise."""
    from scipy.linalg import expm, logm

    rng = np.random.default_rng(4)
    for T in (_ill_conditioned(rng, 40), random_affine_maps(rng, 40, shear=1e6, log_scale=0.1)):
        nrm = np.linalg.norm(T, axis=(-2, -1))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            scipy_err = np.array([np.linalg.norm(np.real(expm(logm(M))) - M) for M in T]) / nrm
        for out in (
            interpolate_maps(T, [1.0])[0][0],
            lie_from_identity(T, [1.0])[0],
            lie_path(T[::-1], T, [1.0])[0][0],
        ):
            err = np.linalg.norm(out - T, axis=(-2, -1)) / nrm
            assert np.median(err) <= np.median(scipy_err) and err.max() <= max(scipy_err.max(), 1e-15)


def test_scale_family_output_det_positive_at_1_5():
    """Regression (scale family): at t = 1.5 the output's determinant is positive (scales 1e+-8 per axis)."""
    rng = np.random.default_rng(5)
    T = random_affine_maps(rng, 500, shear=0.0, log_scale=0.0)
    T[:, :3, :3] *= np.exp(rng.uniform(-np.log(1e8), np.log(1e8), size=(500, 3, 1)))
    out = interpolate_maps(T, [1.5])[0][0]
    assert (robust._det_sign(out[:, :3, :3]) > 0).all()


def test_elements_shear_overflow_times_scale_underflow():
    """interpolate_elements: the element whose map is diag(2, 1, 1) has A^t -> 0 and s^t -> inf (NaN before)."""
    P = np.array([[[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 0, 1]]])
    Q = P @ np.diag([0.5, 1.0, 1.0])
    for method_out in (interpolate_elements(P, Q, [-1100.0, 1100.0, 3000.0]),):
        out, ok = method_out
        assert np.isfinite(out[1:]).all()
    out, ok = interpolate_elements(P, Q, [1.0])
    np.testing.assert_allclose(out[0], Q, atol=1e-14)


@st.composite
def _maps(draw):
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n = 8
    kind = draw(st.sampled_from(["random", "pi", "scales", "shears", "mixed"]))
    if kind == "random":
        return random_affine_maps(rng, n)
    if kind == "pi":
        T = random_affine_maps(rng, n, shear=0.3, log_scale=0.3)
        axis = rng.normal(size=(n, 3))
        axis /= np.linalg.norm(axis, axis=1, keepdims=True)
        T[:, :3, :3] = so3_exp(axis * (np.pi - draw(st.sampled_from([0.0, 1e-12, 1e-6])))) @ T[:, :3, :3]
        return T
    if kind == "scales":
        T = random_affine_maps(rng, n, shear=0.0, log_scale=0.0)
        T[:, :3, :3] *= np.exp(rng.uniform(-np.log(1e8), np.log(1e8), size=(n, 3, 1)))
        return T
    if kind == "shears":
        return random_affine_maps(rng, n, shear=draw(st.sampled_from([1e3, 1e6])), log_scale=0.1)
    return random_affine_maps(rng, n, shear=30.0, log_scale=4.0)


@settings(max_examples=40, deadline=None)
@given(T=_maps(), t=st.one_of(st.floats(-1e4, 1e4), st.sampled_from([0.0, 0.5, 1.0, 1.5, 100.0, 1e4])))
def test_property_finite_where_representable(T, t):
    _check_finite_where_representable(T, t)
    paths, ok = lie_path(T, T[::-1], [t])
    fast = lie_path_fast(T, T[::-1], [t])
    np.testing.assert_array_equal(np.isfinite(paths), np.isfinite(fast))
