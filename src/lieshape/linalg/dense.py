"""Dense kernels on symmetric matrices of which only the lower triangle may be valid (the held Gram matrices of
:class:`lieshape.linalg.green.GreenFunctions` and the blocks the BBW dual solver takes from them).

Reading one triangle halves the memory traffic of a product or a copy, which is what these kernels cost.
"""

from __future__ import annotations

import numba as nb
import numpy as np

__all__ = ["lower_symmetric_product", "submatrix", "symmetric_block"]


@nb.njit(cache=True)
def submatrix(G, q, scale=1.0, lower=False):
    """``scale * G[q][:, q]`` (repeats allowed); for symmetric G its transpose is the Fortran-ordered copy.

    ``lower``: only the lower triangle (b <= a) is formed, the rest is zero; it reads ``G[q[a], q[b]]`` for b <= a
    only, so from a G whose lower triangle alone is valid it needs q ascending."""
    m = q.shape[0]
    out = np.zeros((m, m)) if lower else np.empty((m, m))
    for a in range(m):
        ga = G[q[a]]
        oa = out[a]
        for b in range(a + 1 if lower else m):
            oa[b] = scale * ga[q[b]]
    return out


@nb.njit(cache=True, fastmath=True)
def lower_symmetric_product(G, VT, out):
    """``out[c] = G @ VT[c]`` for each row c of VT (k, m), G (m, m) symmetric of which only the lower triangle is
    read."""
    k, m = VT.shape
    out[:] = 0.0
    for i in range(m):
        gi = G[i]
        for c in range(k):
            v = VT[c]
            y = out[c]
            vi = v[i]
            acc = 0.0
            for j in range(i):
                g = gi[j]
                acc += g * v[j]
                y[j] += g * vi
            y[i] += acc + gi[i] * vi


@nb.njit(cache=True)
def symmetric_block(GL, rows, cols, scale):
    """``scale * G[rows][:, cols]`` from the lower triangle GL of a symmetric G."""
    out = np.empty((rows.shape[0], cols.shape[0]))
    for a in range(rows.shape[0]):
        ra = rows[a]
        for b in range(cols.shape[0]):
            cb = cols[b]
            out[a, b] = scale * (GL[ra, cb] if cb <= ra else GL[cb, ra])
    return out
