"""gui.colours: handle colours, weight and area-distortion levels against values computed by hand."""

from __future__ import annotations

import numpy as np
import pytest

from lieshape.gui import colours
from lieshape.registry import HANDLE_COLORS


def test_handle_colours_are_the_renders_and_lighter_when_selected():
    assert colours.hex_rgb("#d62728") == (214, 39, 40)
    assert HANDLE_COLORS[0] == "#d62728"
    assert colours.handle_rgb(0) == (214, 39, 40)
    # 45 % towards white: 214 + 0.45 * 41 = 232.45, 39 + 0.45 * 216 = 136.2, 40 + 0.45 * 215 = 136.75
    assert colours.handle_rgb(0, selected=True) == (232, 136, 137)
    assert colours.handle_rgb(len(HANDLE_COLORS) + 1) == colours.hex_rgb(HANDLE_COLORS[1])  # wraps around


def test_ramp_and_level_colours():
    np.testing.assert_allclose(colours.ramp([(0, 0, 0), (255, 255, 255)], [0.25]), [[63.75] * 3])
    three = [(0, 0, 0), (100, 0, 0), (100, 200, 0)]
    want = [[0, 0, 0], [100, 0, 0], [100, 100, 0], [100, 200, 0], [100, 200, 0], [0, 0, 0]]
    np.testing.assert_allclose(colours.ramp(three, [0.0, 0.5, 0.75, 1.0, 7.0, -1.0]), want)
    # the first of 10 weight levels: the ramp at 0.05, 0.2 of the way from viridis' first stop to its second
    first = colours.level_colors(colours.WEIGHT_RAMP, 10)[0]
    assert first == (round(0.8 * 68 + 0.2 * 59), round(0.8 * 1 + 0.2 * 82), round(0.8 * 84 + 0.2 * 139))
    # an odd number of area levels: the middle one is the ramp's middle stop (white)
    assert colours.level_colors(colours.AREA_RAMP, 9)[4] == colours.AREA_RAMP[1]


def test_quantize_edges():
    got = colours.quantize([0.0, 0.05, 0.1, 0.999, 1.0, 1.5, -0.2, np.nan], 10)
    np.testing.assert_array_equal(got, [0, 0, 1, 9, 9, 9, 0, 5])


def test_weight_levels_follow_the_owner_of_each_triangle():
    level, cols = colours.weight_levels([0.0, 0.25, 1.0], owner=[2, 0, 1, 1], n=4)
    np.testing.assert_array_equal(level, [3, 0, 1, 1])
    assert len(cols) == 4


def test_handle_levels():
    level, cols = colours.handle_levels(owner=[0, 1, 2, 3, 3], n_elements=4, handle_sets=[[1], [3]], selected=1)
    np.testing.assert_array_equal(level, [0, 1, 0, 2, 2])
    assert cols == [colours.FREE_COLOR, colours.handle_rgb(0), colours.handle_rgb(1, True)]


def test_area_ratio_by_hand():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 2, 2]], dtype=float)
    tris = np.array([[0, 1, 2], [0, 0, 3]])  # a right triangle of area 1/2, and one without area
    X = V * [2.0, 3.0, 1.0]  # stretched: area 2 * 3 / 2 = 3, six times the rest area
    np.testing.assert_allclose(colours.area_ratio(V, X, tris), [6.0, 1.0])
    c, s = np.cos(0.7), np.sin(0.7)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    np.testing.assert_allclose(colours.area_ratio(V, V @ R.T + 5.0, tris), [1.0, 1.0])  # rigid: unchanged


def test_distortion_scale_is_logarithmic_and_symmetric():
    t = colours.distortion_t([1.0, 4.0, 0.25, 2.0, 0.5, 100.0, 0.0], span=4.0)
    # log4(2) = 1/2: ratio 2 sits halfway between "equal" (1/2) and the top (1)
    np.testing.assert_allclose(t, [0.5, 1.0, 0.0, 0.75, 0.25, 1.0, 0.0])
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=float)
    tris = np.array([[0, 1, 2]])
    for factor, level in [(1.0, 4), (2.0, 8), (0.5, 0)]:  # area x 1, x 4, x 1/4 with 9 levels, span 4
        got, cols = colours.distortion_levels(V, V * [factor, factor, 1.0], tris, n=9, span=4.0)
        assert got.tolist() == [level], factor
    assert cols[4] == (247, 247, 247)


@pytest.mark.parametrize("n", [1, 5])
def test_swatch_names_the_colour(n):
    assert f"rgb({n},2,3)" in colours.swatch((n, 2, 3))
