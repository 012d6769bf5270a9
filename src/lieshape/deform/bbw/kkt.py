"""The KKT check every active-set result passes before it is returned (:mod:`.dual`, :mod:`.primal`).

For the coupled QP in scaled units (:class:`.problem.Problem`: ``Qff``, ``B``), X (n, k) the weights of the free
elements and A (n, k) the bound multipliers (``lambda = mean_j A_ij``): stationarity ``Qff X + B + lambda - A = 0``
relative to the gradient's size, the multipliers' sign relative to their size, complementarity ``X = 0`` where
``A > 0``, and feasibility (``X >= 0``, rows summing to 1). ``tol = KKT_TOL`` is the accuracy of the solves (see
``problem.FEAS_TOL``); the caller passes more only where it measured the solves to be less accurate
(:func:`.problem.tolerance`).
"""

from __future__ import annotations

import numpy as np

from ...errors import NumericalError

__all__ = ["KKT_TOL", "check_kkt", "kkt_residuals"]

KKT_TOL = 1e-7  # the accuracy of the solves at 100k elements (problem.FEAS_TOL); more where they are less accurate


def kkt_residuals(Qff, B, X, A) -> dict[str, float]:
    """Stationarity, multiplier sign, complementarity and feasibility residuals of (X, A), each relative (see the
    module docstring)."""
    lam = A.mean(axis=1, keepdims=True)
    g = np.asarray(Qff @ X) + B + lam - A
    scale = max(float(np.abs(np.asarray(Qff @ X) + B).max()), 1e-300)
    return {
        "stationarity": float(np.abs(g).max()) / scale,
        "multiplier sign": max(-float(A.min()), 0.0) / max(float(A.max()), 1e-300),
        "complementarity": float(np.abs(X[A > 0]).max(initial=0.0)),
        "feasibility": max(-float(X.min()), float(np.abs(X.sum(axis=1) - 1).max())),
    }


def check_kkt(Qff, B, X, A, tol: float = KKT_TOL) -> None:
    """Raise unless every residual of :func:`kkt_residuals` is at most ``tol``."""
    bad = {k: v for k, v in kkt_residuals(Qff, B, X, A).items() if not v <= tol}
    if bad:
        raise NumericalError(f"bbw active-set result fails its KKT check: {bad}")
