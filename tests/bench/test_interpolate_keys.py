"""bench.interpolate_keys: the vertex-space Catmull-Rom baseline against its textbook matrix form, and the keyframe
table on a synthetic sequence with a known answer."""

from __future__ import annotations

import numpy as np

from lieshape import shapes
from lieshape.bench.interpolate_keys import VertexSpline, keyframe_errors

RNG = np.random.default_rng(3)


def test_vertex_spline_is_catmull_rom_for_even_keys():
    P = RNG.normal(size=(5, 7, 3))
    spline = VertexSpline(P, np.arange(5.0))
    M = 0.5 * np.array([[0, 2, 0, 0], [-1, 0, 1, 0], [2, -5, 4, -1], [-1, 3, -3, 1]])  # Catmull-Rom, tension 1/2
    for t in (1.25, 1.5, 2.8):
        k, u = int(t), t - int(t)
        expected = np.einsum("i,ij,jnd->nd", [1, u, u * u, u**3], M, P[k - 1 : k + 3])
        np.testing.assert_allclose(spline(t), expected, atol=1e-12)
    np.testing.assert_allclose(spline(np.float64(4.0)), P[4], atol=1e-12)


def test_keyframe_table_on_a_steady_twist():
    V, F = shapes.bar(segments=(10, 2, 2))
    frames = [shapes.twist(V, 0.25 * np.pi * i) for i in range(9)]  # 2 pi over 8 frames
    out = keyframe_errors(frames, F, 2)
    assert out["s2_keys"] == 5 and out["s2_held_out"] == 4
    assert out["s2_lie-spline_max_pct"] < 0.5
    assert out["s2_linear_max_pct"] > 1.0  # chords cut the corners of a 90 degree step
    assert out["s2_lie-spline_mean_pct"] < out["s2_catmull-rom_mean_pct"]
