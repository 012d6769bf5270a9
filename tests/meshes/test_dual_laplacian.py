"""The dual-graph Laplacian (lieshape.meshes.dual_laplacian): structure, the edge-weight formula, exactness on
linear functions."""

from __future__ import annotations

import doctest
import itertools

import numpy as np
import pytest
import scipy.sparse as sp

import lieshape.meshes.dual_laplacian as dlmod
from _bbw import MESHES
from lieshape.errors import DegenerateElementError, LieshapeError
from lieshape.meshes.dual_graph import dual_graph
from lieshape.meshes.dual_laplacian import dual_laplacian
from lieshape.shapes import bar


def test_doctests():
    assert doctest.testmod(dlmod, raise_on_error=False).failed == 0


def equilateral_grid(n=10):
    """Planar grid of equilateral triangles (centroids = circumcentres, so the two-point flux is exact)."""
    ids = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)  # ids[j, i]
    j, i = np.divmod(np.arange((n + 1) ** 2), n + 1)
    V = np.stack([i + 0.5 * j, j * np.sqrt(3) / 2, np.zeros_like(i, dtype=float)], -1).astype(float)
    a, b, c, d = ids[:-1, :-1], ids[:-1, 1:], ids[1:, :-1], ids[1:, 1:]
    F = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([b, d, c], -1).reshape(-1, 3)])
    return V, F


def bcc_tets(n=4):
    """Body-centred-cubic tetrahedra: for each pair of face-adjacent cube centres, 4 tets around the shared square.

    All tets are congruent disphenoids (opposite edges equal), whose centroid is the circumcentre, and the mesh is
    Delaunay, so centroid-to-centroid segments are orthogonal to the shared faces.
    """
    corner = {p: t for t, p in enumerate(itertools.product(range(n + 1), repeat=3))}
    centre = {p: len(corner) + t for t, p in enumerate(itertools.product(range(n), repeat=3))}
    V = np.array([*corner, *(np.array(list(centre)) + 0.5)], dtype=float)
    T = []
    for c in centre:
        for ax in range(3):
            d = list(c)
            d[ax] += 1
            if d[ax] >= n:
                continue
            u, v = [a for a in range(3) if a != ax]
            sq = []
            for du, dv in ((0, 0), (1, 0), (1, 1), (0, 1)):  # corners of the shared square, in order
                q = list(c)
                q[ax] += 1
                q[u] += du
                q[v] += dv
                sq.append(corner[tuple(q)])
            for s in range(4):
                T.append([centre[c], centre[tuple(d)], sq[s], sq[(s + 1) % 4]])
    T = np.array(T)
    P = V[T]
    neg = np.linalg.det(P[:, 1:] - P[:, :1]) < 0
    T[neg] = T[neg][:, [0, 1, 3, 2]]
    return V, T


@pytest.mark.parametrize("name", list(MESHES))
def test_dual_laplacian_structure(name):
    V, F = MESHES[name]()
    L, M = dual_laplacian(V, F)
    m = len(F)
    assert L.shape == M.shape == (m, m)
    assert abs(L - L.T).max() == 0.0  # exactly symmetric
    assert np.abs(L @ np.ones(m)).max() < 1e-12 * abs(L).max()  # rows sum to 0
    off = (L - sp.diags(L.diagonal())).tocsr()
    off.eliminate_zeros()
    assert (off.data > 0).all()  # positive weights off the diagonal: an M-matrix, NSD
    assert ((off != 0).astype(int) != dual_graph(F)).nnz == 0  # the same pairs as dual_graph
    ev = np.linalg.eigvalsh(L.toarray())
    assert ev.max() < 1e-10 * abs(ev).max()  # negative semi-definite
    assert ev[-2] < -1e-6 * abs(ev).max()  # kernel: only the constants (connected mesh)
    vol = {"bar": 2 * (0.25 + 0.5 * 4 * 2), "cylinder": None, "tet_bar": 0.5 * 0.5 * 4}[name]
    if vol is not None:
        assert M.diagonal().sum() == pytest.approx(vol)
    assert (M.diagonal() > 0).all()


def test_dual_laplacian_weight_formula():
    """Edge weight = shared edge length / centroid distance, checked element by element on the bar."""
    V, F = bar(segments=(3, 2, 2))
    L, _ = dual_laplacian(V, F)
    C = V[F].mean(axis=1)
    A = dual_graph(F).tocoo()
    for a, b in zip(A.row, A.col, strict=True):
        shared = np.intersect1d(F[a], F[b])
        assert len(shared) == 2
        expect = np.linalg.norm(V[shared[0]] - V[shared[1]]) / np.linalg.norm(C[a] - C[b])
        assert L[a, b] == pytest.approx(expect, rel=1e-12)


@pytest.mark.parametrize("mesh", [equilateral_grid, bcc_tets])
def test_dual_laplacian_exact_on_linear_functions(mesh):
    V, F = mesh()
    L, _ = dual_laplacian(V, F)
    C = V[F].mean(axis=1)
    u = C @ np.array([0.3, -0.7, 1.1]) + 2.0
    r = L @ u
    interior = np.diff(L.indptr) == F.shape[1] + 1  # all F.shape[1] sides shared: away from the boundary
    assert interior.sum() > len(F) // 4
    assert np.abs(r[interior]).max() < 1e-12
    assert np.abs(r[~interior]).max() > 1e-3  # the boundary is not exact: the check can fail


def test_dual_laplacian_rejects_degenerate():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0]])
    with pytest.raises(DegenerateElementError):
        dual_laplacian(V, np.array([[0, 1, 2], [0, 1, 3]]))
    with pytest.raises(LieshapeError):
        dual_laplacian(V, np.array([[0, 1, 7]]))
