"""Fuzzing the public library calls that read or take untrusted input (hypothesis, derandomized so CI is
deterministic, a bounded number of examples): each either returns a valid, finite result or raises a
LieshapeError (a one-line message) -- never another exception."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lieshape.affine import interpolate_maps
from lieshape.affine.sampling import random_affine_maps
from lieshape.cli.options import count, real
from lieshape.deform.handles import parse_handles
from lieshape.errors import LieshapeError
from lieshape.io.arrays import load_array
from lieshape.io.json_files import MAX_INT, parse_json
from lieshape.transfer.markers import read_markers

FUZZ = settings(
    max_examples=80, deadline=None, derandomize=True, database=None, suppress_health_check=list(HealthCheck)
)

json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(2**80), 2**80)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=5),
    lambda inner: st.lists(inner, max_size=5) | st.dictionaries(st.text(max_size=8), inner, max_size=5),
    max_leaves=30,
)
handle_keys = st.sampled_from(["faces", "elements", "fixed", "rotate", "translate", "matrix", "tangent", "name"])
handle_objects = st.dictionaries(handle_keys, json_values, max_size=4) | st.fixed_dictionaries(
    {"faces": st.lists(st.integers(-3, 30) | st.floats(0, 30), min_size=0, max_size=4)},
    optional={
        "fixed": json_values,
        "translate": st.lists(st.floats() | st.integers(), max_size=4),
        "rotate": st.fixed_dictionaries(
            {"axis": st.lists(st.floats() | st.integers(), max_size=4), "angle_deg": st.floats() | st.integers()}
        ),
        "tangent": st.lists(st.floats(-1e3, 1e3), min_size=9, max_size=9),
    },
)


def _dumps(value) -> str:
    return json.dumps(value, allow_nan=True)


@FUZZ
@given(st.text(max_size=200))
def test_parse_json_on_any_text_is_a_value_or_one_error(text):
    try:
        parse_json(text, "f.json")
    except LieshapeError as exc:
        assert "\n" not in str(exc) and str(exc).startswith("f.json: ")


@FUZZ
@given(json_values)
def test_parse_json_bounds_every_number(value):
    """Whatever parses has only finite floats and integers of at most 2**53 in it."""
    try:
        parsed = parse_json(_dumps(value))
    except LieshapeError:
        return

    def walk(v):
        if isinstance(v, bool) or v is None or isinstance(v, str):
            return
        if isinstance(v, int):
            assert abs(v) <= MAX_INT
        elif isinstance(v, float):
            assert np.isfinite(v)
        elif isinstance(v, list):
            for x in v:
                walk(x)
        else:
            for x in v.values():
                walk(x)

    walk(parsed)


@pytest.mark.parametrize("depth", [65, 1000, 100_000])
def test_parse_json_deep_nesting_is_one_error(depth):
    with pytest.raises(LieshapeError, match="nested"):
        parse_json("[" * depth + "]" * depth, "deep.json")


@FUZZ
@given(st.lists(handle_objects, max_size=3))
def test_parse_handles_valid_or_one_error(handles):
    """Parsed handles have integer indices in range and motions whose matrices are finite."""
    try:
        out = parse_handles(parse_json(_dumps({"handles": handles})), 30, 9, lambda el: np.zeros(3), "h.json")
    except LieshapeError as exc:
        assert "\n" not in str(exc)
        return
    for h, raw in zip(out, handles, strict=True):
        assert h.elements.dtype == np.int64 and h.elements.min() >= 0 and h.elements.max() < 30
        assert all(isinstance(x, int) and not isinstance(x, bool) for x in raw.get("faces", raw.get("elements")))
        if h.motion.tangent is None:
            assert np.isfinite(h.motion.matrix(1.0)).all()
        assert h.motion.fixed == (raw.get("fixed") is True)


@FUZZ
@given(st.binary(max_size=300), st.sampled_from([".npy", ".json"]))
def test_load_array_any_bytes(tmp_path_factory, data, suffix):
    path = tmp_path_factory.mktemp("arr") / f"a{suffix}"
    path.write_bytes(data)
    try:
        a = load_array(path)
    except LieshapeError as exc:
        assert "\n" not in str(exc)
        return
    assert a.dtype == float and a.size > 0


@FUZZ
@given(json_values)
def test_load_array_any_json(tmp_path_factory, value):
    path = tmp_path_factory.mktemp("arr") / "a.json"
    path.write_text(_dumps(value))
    try:
        a = load_array(path)
    except LieshapeError:
        return
    assert a.size > 0 and np.isfinite(a).all()


@FUZZ
@given(st.text(alphabet="0123456789, -#\n\t.x", max_size=120), st.sampled_from([".cons", ".json"]))
def test_read_markers_any_text(tmp_path_factory, text, suffix):
    path = tmp_path_factory.mktemp("m") / f"m{suffix}"
    path.write_text(text if suffix == ".cons" else _dumps({"pairs": [text.split()[:2]]}))
    try:
        m = read_markers(path)
    except LieshapeError as exc:
        assert "\n" not in str(exc)
        return
    assert m.pairs.dtype == np.int64 and (m.pairs >= 0).all() and (m.pairs <= MAX_INT).all()
    assert len(np.unique(m.pairs[:, 0])) == len(m.pairs) == len(np.unique(m.pairs[:, 1]))


@FUZZ
@given(st.text(max_size=30) | st.from_regex(r"-?[0-9]{1,25}(\.[0-9]*)?(e-?[0-9]{1,4})?", fullmatch=True))
def test_option_types_in_range_or_argparse_error(text):
    for parse, lo, hi in ((count(1, 1000), 1, 1000), (real(-5.0, 5.0), -5.0, 5.0)):
        try:
            x = parse(text)
        except argparse.ArgumentTypeError as exc:
            assert "\n" not in str(exc)
            continue
        assert lo <= x <= hi and np.isfinite(x)


@FUZZ
@given(
    st.integers(0, 2**31),
    st.floats(-1e4, 1e4),
    st.sampled_from([(np.pi, 1.0, 0.5), (np.pi, 1e6, 0.5), (3.0, 1.0, np.log(1e8)), (np.pi - 1e-9, 1e-3, 1e-3)]),
)
def test_interpolate_maps_finite_or_flagged(seed, t, family):
    """Random maps (rotations near pi, shears 1e6, scales 1e+-8), any t in [-1e4, 1e4]: each result is finite
    with ok=True, or NaN with ok=False -- never NaN reported as fine."""
    angle, shear, log_scale = family
    T = random_affine_maps(np.random.default_rng(seed), 4, max_angle=angle, shear=shear, log_scale=log_scale)
    try:
        out, ok = interpolate_maps(T, [t])
    except LieshapeError as exc:  # a sampled map too ill-conditioned to be accepted: refused in one line
        assert "\n" not in str(exc)
        return
    finite = np.isfinite(out[0]).all(axis=(1, 2))
    assert (finite == ok).all() if ok.shape == finite.shape else np.array_equal(finite, ok.ravel())
