"""Geodesic distances over a mesh's elements, for round selections: a brush patch about a clicked point and a
handle grown or shrunk by a distance.

Triangle meshes use the heat method (Crane, Weischedel and Wardetzky 2013, ``igl.heat_geodesics_*``: one
factorisation, then two sparse solves per query) on the vertices; tet meshes (whose heat solve libigl does not
scale right) use Dijkstra (``scipy.sparse.csgraph``) on the edge graph weighted by edge lengths. An element's
distance is the mean of its vertices' (the distance at its centroid, to first order). Vertices of another connected
component than the sources are at infinity.

Example::

    g = ElementGeodesics(V, F)
    patch = g.within_point(face, point, radius)      # elements within radius of a point on face
    grown = g.within_set(elements, 0.1)              # elements within 0.1 of a set
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components, dijkstra

from ..errors import LieshapeError


class ElementGeodesics:
    """Distances from points and element sets of one mesh (V, F), F triangles (m, 3) or tets (m, 4)."""

    def __init__(self, V, F):
        self.V = np.asarray(V, dtype=float)
        self.F = np.asarray(F, dtype=np.int64)
        used = np.unique(self.F)
        self._local = np.full(len(self.V), -1)
        self._local[used] = np.arange(len(used))
        self._used = used
        Fl = self._local[self.F]
        k = self.F.shape[1]
        Vl = self.V[used]
        self._graph = _edge_graph(Vl, Fl)
        self._labels = connected_components(self._graph, directed=False)[1]
        self._heat = None
        if k == 3:
            import igl

            data = igl.HeatGeodesicsData()
            igl.heat_geodesics_precompute(Vl, Fl, data)
            self._heat = data

    def _solve(self, sources: np.ndarray) -> np.ndarray:
        """Distances (over the used vertices) to the local vertex ids ``sources`` (0 there)."""
        if self._heat is not None:
            import igl

            d = np.asarray(igl.heat_geodesics_solve(self._heat, np.asarray(sources, dtype=np.int64)), dtype=float)
            d = d - d[sources].min()  # the heat method is defined up to a constant: 0 at the sources
            if not np.isfinite(d[np.isin(self._labels, self._labels[sources])]).all():
                d = dijkstra(self._graph, indices=sources, min_only=True)  # a degenerate mesh: the graph distance
        else:
            d = dijkstra(self._graph, indices=sources, min_only=True)
        d = np.maximum(d, 0.0)
        d[~np.isin(self._labels, self._labels[sources])] = np.inf
        d[sources] = 0.0
        return d

    def _elements(self, dv: np.ndarray) -> np.ndarray:
        return dv[self._local[self.F]].mean(axis=1)

    def from_point(self, element: int, point) -> np.ndarray:
        """(m,) distance of every element from ``point`` on (or near) ``element``: the least over the element's
        vertices v of |point - v| + d(v, .)."""
        p = np.asarray(point, dtype=float).reshape(3)
        verts = self._local[self.F[int(element)]]
        verts = np.unique(verts)
        dv = np.full(len(self._used), np.inf)
        for v in verts:
            dv = np.minimum(dv, np.linalg.norm(p - self.V[self._used[v]]) + self._solve(np.array([v])))
        return self._elements(dv)

    def border(self, elements) -> np.ndarray:
        """The vertices a set of elements shares with the elements outside it."""
        inside = np.zeros(len(self.F), dtype=bool)
        inside[np.asarray(elements, dtype=np.int64)] = True
        return np.intersect1d(np.unique(self.F[inside]), np.unique(self.F[~inside]))

    def from_set(self, elements) -> np.ndarray:
        """(m,) distance of every element from an element set (0 on it): from its border, whence every path out
        of the set starts (a heat solve from the whole set is far off outside it)."""
        el = np.asarray(elements, dtype=np.int64)
        if el.size == 0:
            raise LieshapeError("an empty element set has no distances")
        border = self.border(el)
        d = self.from_vertices(border) if border.size else np.full(len(self.F), np.inf)
        d[el] = 0.0
        return d

    def from_vertices(self, vertices) -> np.ndarray:
        """(m,) distance of every element from the given mesh vertices."""
        loc = self._local[np.asarray(vertices, dtype=np.int64)]
        if loc.size == 0 or (loc < 0).any():
            raise LieshapeError("distances need at least one vertex used by an element")
        return self._elements(self._solve(np.unique(loc)))

    def within_point(self, element: int, point, radius: float) -> np.ndarray:
        """Sorted elements at most ``radius`` from ``point`` (``element`` always among them)."""
        d = self.from_point(element, point)
        return np.union1d(np.flatnonzero(d <= radius), [int(element)])

    def within_set(self, elements, radius: float) -> np.ndarray:
        """Sorted elements at most ``radius`` from the vertices of ``elements`` (the set itself included)."""
        el = np.unique(np.asarray(elements, dtype=np.int64))
        return np.union1d(np.flatnonzero(self.from_set(el) <= radius), el)

    def shrink(self, elements, radius: float) -> np.ndarray:
        """The elements of the set farther than ``radius`` from its border; the set unchanged when it has no
        border (a whole component)."""
        el = np.unique(np.asarray(elements, dtype=np.int64))
        border = self.border(el)
        if border.size == 0:
            return el
        return el[self.from_vertices(border)[el] > radius]


def _edge_graph(V: np.ndarray, F: np.ndarray) -> sp.csr_matrix:
    """Symmetric sparse graph of the elements' edges weighted by their lengths."""
    k = F.shape[1]
    pairs = [(a, b) for a in range(k) for b in range(a + 1, k)]
    e = np.sort(np.concatenate([F[:, [a, b]] for a, b in pairs]), axis=1)
    e = np.unique(e, axis=0)
    w = np.linalg.norm(V[e[:, 0]] - V[e[:, 1]], axis=1)
    n = len(V)
    return sp.coo_matrix(
        (np.concatenate([w, w]), (np.concatenate([e[:, 0], e[:, 1]]), np.concatenate([e[:, 1], e[:, 0]]))), (n, n)
    ).tocsr()


def connected_to(adjacency: sp.spmatrix, candidates, seeds) -> np.ndarray:
    """The sorted ``candidates`` (element indices) linked to a seed through candidates in the dual graph
    ``adjacency`` (seeds not among the candidates count as candidates)."""
    cand = np.union1d(np.asarray(candidates, dtype=np.int64), np.asarray(seeds, dtype=np.int64))
    sub = sp.csr_matrix(adjacency)[cand][:, cand]
    labels = connected_components(sub, directed=False)[1]
    keep = np.isin(labels, labels[np.searchsorted(cand, np.asarray(seeds, dtype=np.int64))])
    return cand[keep]
