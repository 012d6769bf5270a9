"""The BBW QP (:mod:`.problem`) handed whole to a generic QP solver: the reference the active-set solvers are tested
against.

All ``n k`` variables at once (column-major ``x = vec(X)``: k copies of ``Q_ff`` on the diagonal, the partition of
unity as n equality rows, the bounds as inequalities).

``"clarabel"``
    The Clarabel interior-point solver (``pip install clarabel``). Slow beyond a few thousand elements: the
    partition-of-unity rows couple the k copies of ``Q_ff`` in its KKT factorisation.
``"osqp"``
    OSQP (ADMM; ``pip install osqp``); needs thousands of iterations on this ill-conditioned problem, for comparison
    only.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ...errors import LieshapeError, NumericalError

__all__ = ["REFERENCE_SOLVERS", "solve_reference"]

REFERENCE_SOLVERS = ("clarabel", "osqp")


def solve_reference(Qff: sp.csr_matrix, B: np.ndarray, solver: str) -> np.ndarray:
    """The coupled QP with all n k variables (column-major ``x = vec(X)``) handed to Clarabel or OSQP."""
    n, k = B.shape
    P = sp.kron(sp.eye(k), Qff, format="csc")
    q = B.T.ravel()
    E = sp.kron(np.ones((1, k)), sp.eye(n), format="csc")  # partition of unity rows
    I = sp.eye(n * k, format="csc")
    if solver == "clarabel":
        try:
            import clarabel
        except ImportError:
            raise LieshapeError("solver='clarabel' needs the clarabel package (pip install clarabel)") from None
        A = sp.vstack([E, -I, I], format="csc")
        b = np.concatenate([np.ones(n), np.zeros(n * k), np.ones(n * k)])
        st = clarabel.DefaultSettings()
        st.verbose = False
        st.tol_gap_abs = st.tol_gap_rel = st.tol_feas = 1e-12  # the multipliers are small: tighter than default
        st.tol_ktratio = 1e-10
        st.max_iter = 200
        res = clarabel.DefaultSolver(
            sp.triu(P, format="csc"), q, A, b, [clarabel.ZeroConeT(n), clarabel.NonnegativeConeT(2 * n * k)], st
        ).solve()
        if str(res.status) not in ("Solved", "AlmostSolved"):
            raise NumericalError(f"clarabel did not solve the weights QP: {res.status}")
        x = np.asarray(res.x)
    else:
        try:
            import osqp
        except ImportError:
            raise LieshapeError("solver='osqp' needs the osqp package (pip install osqp)") from None
        A = sp.vstack([I, E], format="csc")
        lo = np.concatenate([np.zeros(n * k), np.ones(n)])
        hi = np.ones(n * k + n)
        s = osqp.OSQP()
        s.setup(
            P=sp.triu(P, format="csc"),
            q=q,
            A=A,
            l=lo,
            u=hi,
            eps_abs=1e-9,
            eps_rel=1e-9,
            max_iter=200000,
            polishing=True,
            verbose=False,
        )
        res = s.solve(raise_error=False)
        if res.info.status not in ("solved", "solved inaccurate"):
            raise NumericalError(f"osqp did not solve the weights QP: {res.info.status}")
        x = np.asarray(res.x)
    return x.reshape(k, n).T
