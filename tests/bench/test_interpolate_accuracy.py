"""The gap figures of ``lieshape bench interpolate-accuracy`` against a direct computation."""

from __future__ import annotations

import numpy as np

from lieshape import shapes
from lieshape.bench.interpolate_accuracy import GAP_METHODS, gap_errors


def test_gap_errors_are_the_in_betweens_errors():
    frames, F = shapes.collapse(level=1, frames=8, cache=False)
    out = gap_errors("tiny", frames, F, GAP_METHODS, gaps=(2, 4), step=1)
    assert out["tiny_gap2_pairs"] == 6 and out["tiny_gap4_pairs"] == 4
    diag = np.linalg.norm(np.ptp(frames[0], axis=0))
    errs = [np.linalg.norm(0.25 * (4 - j) * frames[k] + 0.25 * j * frames[k + 4] - frames[k + j], axis=1) / diag
            for k in range(4) for j in (1, 2, 3)]  # fmt: skip
    assert out["tiny_gap4_linear_mean_pct"] == round(100 * float(np.concatenate(errs).mean()), 4)
    assert out["tiny_gap4_linear_max_pct"] == round(100 * float(np.concatenate(errs).max()), 4)
    for method, _ in GAP_METHODS:
        assert out[f"tiny_gap2_{method}_max_pct"] >= out[f"tiny_gap2_{method}_mean_pct"] > 0
