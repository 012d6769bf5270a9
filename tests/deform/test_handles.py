"""Handles' motions at hostile sizes (issue 15): an axis whose norm overflows, matrices scaled by 1e+-200."""

from __future__ import annotations

import numpy as np
import pytest

from lieshape.deform.handles import parse_handles
from lieshape.errors import LieshapeError


def _motion(h):
    return parse_handles({"handles": [dict(h, faces=[0])]}, n_elements=1, dim=12)[0].motion


def test_axis_with_overflowing_norm_keeps_the_rotation():
    m = _motion({"rotate": {"axis": [1e308, 1e308, 0], "angle_deg": 90, "center": [0, 0, 0]}})
    np.testing.assert_allclose(m.rotation, np.radians(90) * np.array([1, 1, 0]) / np.sqrt(2), rtol=1e-15)
    R = m.matrix()[:3, :3]
    np.testing.assert_allclose(R @ [1, -1, 0], [0, 0, -np.sqrt(2)], atol=1e-12)


@pytest.mark.parametrize("scale", [1e200, 1e-200])
def test_matrix_at_any_scale_is_accepted(scale):
    M = np.eye(4)
    M[:3, :3] *= scale
    m = _motion({"matrix": M.tolist()})
    np.testing.assert_allclose(m.matrix(1.0)[:3, :3] / scale, np.eye(3), atol=1e-12)
    with pytest.raises(LieshapeError, match="orientation"):
        _motion({"matrix": np.diag([scale, scale, -scale, 1.0]).tolist()})
