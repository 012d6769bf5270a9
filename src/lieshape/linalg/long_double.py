"""A long-double matrix exponential: the reference the overflow-free kernels are judged by (issue 15).

x87 long double has an exponent range of ~1e+-4932, so exp(t X) of a map whose float64 result sits near the
float64 maximum (or whose intermediates overflow there) is still finite here; scaling and squaring a Taylor series
is independent of the kernels' closed forms and divided differences (thesis App. A), which is what a reference
must be.
"""

from __future__ import annotations

import numpy as np

LD = np.longdouble


def expm_long_double(M: np.ndarray, terms: int = 30) -> np.ndarray:
    """exp of (..., p, p) matrices in long double by scaling and squaring a ``terms``-term Taylor series.

    >>> import numpy as np
    >>> float(expm_long_double(np.array([[[0.0, 1.0], [0.0, 0.0]]]))[0, 0, 1])
    1.0
    """
    M = np.asarray(M).astype(LD)
    norm = float(np.nanmax(np.abs(M).sum(axis=-1))) if M.size else 0.0
    k = max(0, int(np.ceil(np.log2(max(norm, 1e-300)))) + 2)
    S = M / LD(2.0) ** k
    term = np.broadcast_to(np.eye(M.shape[-1], dtype=LD), M.shape).copy()
    out = term.copy()
    for j in range(1, terms):
        term = term @ S / LD(j)
        out = out + term
    for _ in range(k):
        out = out @ out
    return out
