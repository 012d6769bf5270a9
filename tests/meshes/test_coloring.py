"""Element colours: no two elements of a colour share a counted vertex, every element coloured once."""

from __future__ import annotations

import numpy as np

from lieshape import shapes
from lieshape.meshes.coloring import color_elements


def _check(cells, n):
    order, bounds = color_elements(cells, n)
    np.testing.assert_array_equal(np.sort(order), np.arange(len(cells)))
    assert bounds[0] == 0 and bounds[-1] == len(cells) and np.all(np.diff(bounds) > 0)
    for c in range(len(bounds) - 1):
        part = order[bounds[c] : bounds[c + 1]]
        assert np.all(np.diff(part) > 0)  # element order within a colour
        v = cells[part].ravel()
        v = v[v >= 0]
        assert len(np.unique(v)) == len(v)
    return order, bounds


def test_triangle_and_tet_meshes_are_coloured_without_shared_vertices():
    V, F = shapes.bar(segments=(12, 3, 3))
    _, bounds = _check(F, len(V))
    assert len(bounds) - 1 <= 13  # first fit: at most one colour more than an element's neighbours
    V, T = shapes.tet_bar(segments=(6, 2, 2))
    _check(T, len(V))


def test_ignored_vertices_do_not_conflict():
    F = np.array([[0, 1, -1], [0, 2, -1], [-1, -1, -1], [3, -1, 4]])
    order, bounds = _check(F, 5)
    assert len(bounds) - 1 == 2  # the elements sharing vertex 0 apart, the others with the first
    F = np.full((3, 3), -1)
    order, bounds = _check(F, 0)
    assert len(bounds) == 2


def test_no_elements():
    order, bounds = color_elements(np.zeros((0, 3), dtype=int), 4)
    assert len(order) == 0 and list(bounds) == [0]
