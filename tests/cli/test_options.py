"""The bounded argparse types every numeric option uses (cli.options.count / real / time_value)."""

from __future__ import annotations

import argparse

import pytest

from lieshape.cli.options import MAX_COUNT, count, real, time_value


@pytest.mark.parametrize("text, value", [("7", 7), ("1e8", 10**8), ("100.0", 100), (" 3 ", 3), ("0", 0)])
def test_count_takes_integers_written_any_way(text, value):
    assert count()(text) == value


@pytest.mark.parametrize("text", ["-5", "2.5", "nan", "inf", "1e400", "99999999999999999999", "abc", "", "0x10"])
def test_count_refuses(text):
    with pytest.raises(argparse.ArgumentTypeError):
        count(0, MAX_COUNT)(text) if text != "99999999999999999999" else count(0, 10**12)(text)


def test_count_bounds_are_inclusive():
    c = count(2, 5)
    assert c("2") == 2 and c("5") == 5
    for text in ("1", "6"):
        with pytest.raises(argparse.ArgumentTypeError, match=r"\[2, 5\]"):
            c(text)


def test_real_ranges_and_open_low():
    assert real(0, 1)("0") == 0.0 and real(0, 1)("1") == 1.0
    with pytest.raises(argparse.ArgumentTypeError, match=r"\(0, 1000\]"):
        real(0, 1000, open_low=True)("0")
    for text in ("nan", "-inf", "1.0000001", "x"):
        with pytest.raises(argparse.ArgumentTypeError):
            real(0, 1)(text)


def test_time_value_range():
    assert time_value("-1e4") == -1e4 and time_value("0.5") == 0.5
    for text in ("1e308", "nan", "10000.5"):
        with pytest.raises(argparse.ArgumentTypeError):
            time_value(text)
