"""Bounded JSON parsing and the strict field types (io.json_files)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lieshape.errors import LieshapeError
from lieshape.io.json_files import MAX_DEPTH, boolean, index_list, nesting_depth, parse_json, read_json, real, reals


def _depth(v) -> int:  # the reference: recursion over the parsed value
    if isinstance(v, list):
        return 1 + max((_depth(x) for x in v), default=0)
    if isinstance(v, dict):
        return 1 + max((_depth(x) for x in v.values()), default=0)
    return 0


def test_nesting_depth_matches_the_parsed_structure():
    rng = np.random.default_rng(0)

    def make(d):
        if d == 0:
            return ["x[{", 1, 2.5, None, '"]]\\'][int(rng.integers(0, 5))]
        kids = [make(d - 1 - int(rng.integers(0, 2))) if d > 1 else make(0) for _ in range(int(rng.integers(1, 4)))]
        return kids if rng.random() < 0.5 else {f"k{i}[": k for i, k in enumerate(kids)}

    for d in range(1, 12):
        v = make(d)
        assert nesting_depth(json.dumps(v)) == _depth(v)


def test_depth_limit_is_one_error_not_recursion():
    ok = "[" * MAX_DEPTH + "]" * MAX_DEPTH
    assert _depth(parse_json(ok)) == MAX_DEPTH
    with pytest.raises(LieshapeError, match=f"nested {MAX_DEPTH + 1} deep"):
        parse_json("[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1), "f.json")
    with pytest.raises(LieshapeError, match="nested 100000 deep"):
        parse_json('{"a":' * 100_000 + "1" + "}" * 100_000)


@pytest.mark.parametrize(
    "text, match",
    [
        ("[" + "9" * 400 + "]", "400 digits"),
        ("[" + "9" * 5000 + "]", "5000 digits"),
        (f"[{2**70}]", "out of range"),
        (f"[{2**53 + 1}]", "out of range"),
        ("[NaN]", "NaN is not a number"),
        ("[-Infinity]", "-Infinity is not a number"),
        ("[1e999]", "overflows"),
        ('{"a": [1, 2', "not valid JSON"),
    ],
)
def test_numbers_out_of_bounds_are_refused(text, match):
    with pytest.raises(LieshapeError, match=match):
        parse_json(text, "f.json")


def test_bounds_accept_the_edges():
    assert parse_json(f"[{2**53}, {-(2**53)}, 1.7976931348623157e308, 5e-324]") == [
        2**53,
        -(2**53),
        1.7976931348623157e308,
        5e-324,
    ]


def test_read_json_not_utf8(tmp_path):
    p = tmp_path / "u.json"
    p.write_bytes('{"a": 1}'.encode("utf-16"))
    with pytest.raises(LieshapeError, match="not a text file"):
        read_json(p)


@pytest.mark.parametrize("bad", [[12.7], [12.0], ["3"], [True], [], 3, [[1]], None, [-1], [20]])
def test_index_list_refuses_anything_but_integers_in_range(bad):
    with pytest.raises(LieshapeError, match="h.faces"):
        index_list(bad, "h.faces", 20)


def test_index_list_keeps_order_and_dtype():
    idx = index_list([19, 0, 7], "h.faces", 20)
    assert idx.dtype == np.int64 and idx.tolist() == [19, 0, 7]


@pytest.mark.parametrize("bad", ["no", "true", 0, 1, None, [True]])
def test_boolean_refuses_non_booleans(bad):
    with pytest.raises(LieshapeError, match="true or false"):
        boolean(bad, "h.fixed")
    assert boolean(True, "h") is True and boolean(False, "h") is False


def test_real_and_reals_ranges():
    assert real(-1e6, "a", 1e6) == -1e6
    for bad in (1e6 * (1 + 1e-15), True, "1", None):
        with pytest.raises(LieshapeError):
            real(bad, "a", 1e6)
    assert reals([1, 2.5, -3], "t", 3, 10).tolist() == [1.0, 2.5, -3.0]
    for bad in ([1, 2], [1, 2, 11], [1, 2, False], "123"):
        with pytest.raises(LieshapeError, match="t:"):
            reals(bad, "t", 3, 10)
