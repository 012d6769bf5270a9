"""Element colours for parallel scatters: no two elements of one colour share a vertex.

A kernel that adds per-element contributions into per-vertex rows (a Poisson right-hand side) runs the colours one
after another and the elements of a colour in parallel: within a colour every row receives at most one addition, so
there is no race, and every row's additions happen in colour order whatever the thread count: 1 and 2 threads give
the same bits. First-fit greedy in element order, so the first colours are the large ones.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..groups.kernel_cache import guard

__all__ = ["color_elements"]


def color_elements(cells: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Colours of the elements ``cells`` (m, k) over vertices 0..n-1, entries < 0 ignored (vertices that receive
    nothing). Returns ``order`` (m,), the elements grouped by colour (each colour in element order), and ``bounds``
    (colours + 1,): colour c is ``order[bounds[c]:bounds[c + 1]]``."""
    cells = np.ascontiguousarray(cells, dtype=np.int64)
    m = len(cells)
    flat = cells.ravel()
    used = flat >= 0
    incident = np.repeat(np.arange(m), cells.shape[1])[used]
    verts = flat[used]
    by_vertex = np.argsort(verts, kind="stable")
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(verts, minlength=n), out=indptr[1:])
    most = int(np.diff(indptr).max(initial=0))  # elements at one vertex: at most k * most neighbours, so colours
    color = _greedy(cells, indptr, incident[by_vertex], cells.shape[1] * most + 1)
    order = np.argsort(color, kind="stable")
    bounds = np.searchsorted(color[order], np.arange(int(color.max(initial=-1)) + 2))
    return order, bounds


@njit(cache=True)
def _greedy(cells, indptr, elements, colours):
    """First-fit colour of each element: the smallest colour none of its vertices' earlier elements has."""
    m, k = cells.shape
    color = np.full(m, -1, np.int64)
    mark = np.full(colours, -1, np.int64)
    for e in range(m):
        for a in range(k):
            v = cells[e, a]
            if v < 0:
                continue
            for t in range(indptr[v], indptr[v + 1]):
                c = color[elements[t]]
                if c >= 0:
                    mark[c] = e
        c = 0
        while mark[c] == e:
            c += 1
        color[e] = c
    return color


guard(__name__)
