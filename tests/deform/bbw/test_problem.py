"""The BBW QP (lieshape.deform.bbw.problem): the handles it accepts and the clean-up that refuses to hide a failed
solve."""

from __future__ import annotations

import numpy as np
import pytest

from _bbw import MESHES
from lieshape.deform.bbw import bbw_dual
from lieshape.deform.bbw.problem import clean
from lieshape.errors import LieshapeError


def test_bad_handles():
    V, F = MESHES["bar"]()
    for hs in ([], [np.array([], dtype=int)], [np.array([0, 1]), np.array([1, 2])], [np.array([len(F)])]):
        with pytest.raises(LieshapeError):
            bbw_dual(V, F, hs)
    with pytest.raises(LieshapeError):
        bbw_dual(V, F, [np.array([0]), np.array([5])], solver="magic")
    # a second, disjoint copy of the bar has no handle: its weights are undetermined
    V2 = np.concatenate([V, V + [5.0, 0, 0]])
    F2 = np.concatenate([F, F + len(V)])
    with pytest.raises(LieshapeError, match="no handle"):
        bbw_dual(V2, F2, [np.array([0]), np.array([5])])


def test_cleanup_refuses_large_violations():
    X = np.array([[0.5, 0.5], [1.0 + 1e-3, -1e-3]])
    with pytest.raises(LieshapeError, match="violates"):
        clean(X)
    Y = clean(np.array([[0.5 + 1e-9, 0.5], [1.0, -1e-9]]))
    assert Y.min() == 0.0 and np.abs(Y.sum(axis=1) - 1).max() < 1e-15
