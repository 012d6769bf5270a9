"""The primal active-set solver (lieshape.deform.bbw.primal): its start, its iteration limit, and the KKT check its
result passes before it is returned."""

from __future__ import annotations

import numpy as np
import pytest

import lieshape.deform.bbw as bbw
import lieshape.deform.bbw.primal as pmod
from _bbw import MESHES, three_patches
from lieshape.deform.bbw import bbw_dual
from lieshape.errors import LieshapeError


def test_primal_result_is_kkt_checked(monkeypatch):
    V, F = MESHES["bar"]()
    hs = three_patches(V, F)
    real = bbw.solve_primal

    def perturbed(*a, **kw):
        X, A = real(*a, **kw)
        X = X.copy()
        X[:, 0] += 1e-4
        X[:, 1] -= 1e-4  # rows still sum to one, but no longer stationary
        return X, A

    monkeypatch.setattr(bbw, "solve_primal", perturbed)
    with pytest.raises(LieshapeError, match="KKT"):
        bbw_dual(V, F, hs, solver="primal-active-set")


def test_primal_gives_up_after_max_iter(monkeypatch):
    V, F = MESHES["bar"]()
    monkeypatch.setattr(pmod, "MAX_ITER", 1)
    with pytest.raises(LieshapeError, match="did not converge"):
        bbw_dual(V, F, three_patches(V, F), solver="primal-active-set")


def test_primal_start_support_is_bounded():
    rng = np.random.default_rng(0)
    X0 = rng.random((50, 40)) * 0.02  # every entry positive: the support must still be thinned
    S = pmod.start_support(X0)
    assert S.sum() <= pmod.START_MEAN_SUPPORT * 50
    assert S[np.arange(50), X0.argmax(axis=1)].all()
