"""Geodesic distances over a mesh's elements, for round selections: a brush patch about a clicked point and a
handle grown or shrunk by a distance.

Triangle meshes use the heat method (Crane, Weischedel and Wardetzky 2013, ``igl.heat_geodesics_*``) on the
vertices; tet meshes (whose heat solve libigl does not scale right) use Dijkstra (``scipy.sparse.csgraph``) on the
edge graph weighted by edge lengths. A query within a radius r solves on the part of the mesh within a straight
distance of about 1.5 r of the sources only (no path of length r leaves the ball of radius r), so a brush on a big
mesh factors a small system, not the whole mesh. An element's distance is the mean of its vertices' (the distance
at its centroid, to first order); elements out of reach (another component, beyond the part solved on) are at
infinity. Distances from a set are measured from its border: a heat solve from a whole region is far off outside
it.

Example::

    g = ElementGeodesics(V, F)
    patch = g.within_point(face, point, radius)      # elements within radius of a point on face
    grown = g.within_set(elements, 0.1)              # elements within 0.1 of a set
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components, dijkstra
from scipy.spatial import cKDTree

from ..errors import LieshapeError

REACH = 1.5  #: the part solved on: within REACH * radius (plus two edge lengths) of the sources, straight


class ElementGeodesics:
    """Distances from points and element sets of one mesh (V, F), F triangles (m, 3) or tets (m, 4)."""

    def __init__(self, V, F):
        self.V = np.asarray(V, dtype=float)
        self.F = np.asarray(F, dtype=np.int64)
        self.heat = self.F.shape[1] == 3
        self._tree = cKDTree(self.V)
        e = self.V[self.F[:, 0]] - self.V[self.F[:, 1]]
        self.edge = float(np.linalg.norm(e, axis=1).max()) if len(self.F) else 0.0

    # ------------------------------------------------------------------------------------------ solves

    def _part(self, seeds: np.ndarray, radius: float | None) -> np.ndarray:
        """The elements solved on: all of them (radius None) or those with every vertex near the seeds."""
        if radius is None or not np.isfinite(radius):
            return np.arange(len(self.F))
        near = np.zeros(len(self.V), dtype=bool)
        for hits in self._tree.query_ball_point(seeds, REACH * radius + 2 * self.edge):
            near[hits] = True
        return np.flatnonzero(near[self.F].all(axis=1))

    def _vertex_distances(self, sources, offsets, part: np.ndarray) -> np.ndarray:
        """(n,) least over the sources s of offset_s + d(s, v) on the elements ``part`` (inf off it)."""
        sources = np.asarray(sources, dtype=np.int64)
        offsets = np.asarray(offsets, dtype=float)
        out = np.full(len(self.V), np.inf)
        Fp = self.F[part]
        used = np.unique(Fp)
        local = np.full(len(self.V), -1)
        local[used] = np.arange(len(used))
        Fl, Vl, src = local[Fp], self.V[used], local[sources]
        keep = src >= 0
        src, offsets = src[keep], offsets[keep]
        if src.size == 0:
            return out
        graph = _edge_graph(Vl, Fl)
        labels = connected_components(graph, directed=False)[1]
        d = np.full(len(used), np.inf)
        if self.heat:
            solve = _heat_solver(Vl, Fl, graph, labels)
            if np.allclose(offsets, offsets[0]):
                d = offsets[0] + solve(src)
            else:
                for s, o in zip(src, offsets, strict=True):
                    d = np.minimum(d, o + solve(np.array([s])))
        else:  # Dijkstra from a virtual source joined to each source by its offset
            n = len(used)
            to = sp.csr_matrix((offsets + 1e-300, (np.zeros(len(src), dtype=np.int64), src)), (1, n + 1))
            G = sp.vstack([sp.hstack([graph, sp.csr_matrix((n, 1))]), to]).tocsr()
            d = dijkstra(G, directed=True, indices=n)[:n]
        reach = np.isin(labels, labels[src])
        d[~reach] = np.inf
        out[used] = d
        return out

    def _elements(self, dv: np.ndarray) -> np.ndarray:
        return dv[self.F].mean(axis=1)

    # ------------------------------------------------------------------------------------------ queries

    def from_point(self, element: int, point, radius: float | None = None) -> np.ndarray:
        """(m,) distance of every element from ``point`` on (or near) ``element``: the least over the element's
        vertices v of |point - v| + d(v, .); solved within reach of ``radius`` (None: everywhere)."""
        p = np.asarray(point, dtype=float).reshape(3)
        verts = np.unique(self.F[int(element)])
        offsets = np.linalg.norm(self.V[verts] - p, axis=1)
        return self._elements(self._vertex_distances(verts, offsets, self._part(p[None], radius)))

    def from_vertices(self, vertices, radius: float | None = None) -> np.ndarray:
        """(m,) distance of every element from the given mesh vertices (solved within reach of ``radius``)."""
        v = np.unique(np.asarray(vertices, dtype=np.int64))
        if v.size == 0:
            raise LieshapeError("distances need at least one source vertex")
        return self._elements(self._vertex_distances(v, np.zeros(len(v)), self._part(self.V[v], radius)))

    def border(self, elements) -> np.ndarray:
        """The vertices a set of elements shares with the elements outside it."""
        inside = np.zeros(len(self.F), dtype=bool)
        inside[np.asarray(elements, dtype=np.int64)] = True
        return np.intersect1d(np.unique(self.F[inside]), np.unique(self.F[~inside]))

    def from_set(self, elements, radius: float | None = None) -> np.ndarray:
        """(m,) distance of every element from an element set (0 on it), measured from its border."""
        el = np.asarray(elements, dtype=np.int64)
        if el.size == 0:
            raise LieshapeError("an empty element set has no distances")
        border = self.border(el)
        d = self.from_vertices(border, radius) if border.size else np.full(len(self.F), np.inf)
        d[el] = 0.0
        return d

    def within_point(self, element: int, point, radius: float) -> np.ndarray:
        """Sorted elements at most ``radius`` from ``point`` (``element`` always among them)."""
        d = self.from_point(element, point, radius)
        return np.union1d(np.flatnonzero(d <= radius), [int(element)])

    def within_set(self, elements, radius: float) -> np.ndarray:
        """Sorted elements at most ``radius`` from ``elements`` (the set itself included)."""
        el = np.unique(np.asarray(elements, dtype=np.int64))
        return np.union1d(np.flatnonzero(self.from_set(el, radius) <= radius), el)

    def shrink(self, elements, radius: float) -> np.ndarray:
        """The elements of the set farther than ``radius`` from its border; the set unchanged when it has no
        border (a whole component)."""
        el = np.unique(np.asarray(elements, dtype=np.int64))
        border = self.border(el)
        if border.size == 0:
            return el
        return el[self.from_vertices(border, radius)[el] > radius]


def _heat_solver(V: np.ndarray, F: np.ndarray, graph: sp.csr_matrix, labels: np.ndarray):
    """sources -> heat-method distances on (V, F) (0 at the sources), factored once; the edge graph's distance
    where the heat method fails (a degenerate mesh)."""
    import igl

    data = igl.HeatGeodesicsData()
    igl.heat_geodesics_precompute(V, F, data)

    def solve(src: np.ndarray) -> np.ndarray:
        d = np.asarray(igl.heat_geodesics_solve(data, np.asarray(src, dtype=np.int64)), dtype=float)
        if not np.isfinite(d[np.isin(labels, labels[src])]).all():
            return dijkstra(graph, indices=src, min_only=True)
        d = np.maximum(d - d[src].min(), 0.0)  # defined up to a constant: 0 at the sources
        d[src] = 0.0
        return d

    return solve


def _edge_graph(V: np.ndarray, F: np.ndarray) -> sp.csr_matrix:
    """Symmetric sparse graph of the elements' edges weighted by their lengths."""
    k = F.shape[1]
    e = np.sort(np.concatenate([F[:, [a, b]] for a in range(k) for b in range(a + 1, k)]), axis=1)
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
