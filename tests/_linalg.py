"""A small SPD test matrix for the sparse solvers: the dual-graph biharmonic operator of a bar (as BBW builds it)."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from lieshape.meshes.dual_laplacian import dual_laplacian
from lieshape.shapes import bar


def biharmonic_matrix(segments=(12, 3, 3)):
    V, F = bar(segments=segments)
    L, M = dual_laplacian(V, F)
    Q = (L @ sp.diags(1.0 / M.diagonal()) @ L).tocsr()
    free = np.arange(5, Q.shape[0])  # pin a few elements: Q restricted is positive definite
    return Q[free][:, free].tocsr()
