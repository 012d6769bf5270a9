"""``lieshape bench scale`` (lieshape.bench.scale) on a small bar: its figures, and weights within their bounds."""

from __future__ import annotations

from lieshape.bench import benchmark


def test_scale_figures():
    f = benchmark("scale")(n=3)
    assert f["faces"] == 164 * 9
    assert f["winding_setup_s"] > 0 and f["bbw_2rings_s"] > 0
    assert 0.0 <= f["bbw_2rings_violation"] < 1e-14  # the clean-up: exact bounds, rows summing to 1 to rounding
    assert f["peak_rss_mb"] > 0
