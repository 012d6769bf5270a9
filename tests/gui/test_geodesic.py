"""Geodesic distances over elements against analytic ones: a flat irregular grid (Euclidean) and the unit sphere
(great circles); round brush patches and shrinking; tets by the edge graph; components apart."""

from __future__ import annotations

import numpy as np
import pytest

from _surfaces import grid, icosphere
from lieshape.errors import LieshapeError
from lieshape.gui.geodesic import ElementGeodesics, connected_to
from lieshape.meshes.dual_graph import dual_graph
from lieshape.shapes import tet_bar

N = 40
H = 2.0 / N  # cell width


@pytest.fixture(scope="module")
def plane():
    V, F = grid(N, jitter=0.3)
    return V, F, ElementGeodesics(V, F), V[F].mean(axis=1)


def test_distances_on_a_flat_grid_are_euclidean(plane):
    V, F, g, C = plane
    f = int(np.argmin(np.linalg.norm(C - [0.07, -0.03, 0], axis=1)))
    p = V[F[f]].T @ [0.2, 0.5, 0.3]  # a point inside the face
    d = g.from_point(f, p)
    e = np.linalg.norm(C - p, axis=1)
    near = e < 0.7
    assert np.abs(d[near] - e[near]).max() < 0.75 * H
    assert np.median(np.abs(d[near] - e[near])) < 0.25 * H


def test_brush_patch_is_round(plane):
    V, F, g, C = plane
    f = int(np.argmin(np.linalg.norm(C, axis=1)))
    p, r = C[f], 0.4
    patch = g.within_point(f, p, r)
    e = np.linalg.norm(C - p, axis=1)
    assert set(np.flatnonzero(e < r - H)) <= set(patch), "faces well inside the disk are missing"
    assert not set(np.flatnonzero(e > r + H)) & set(patch), "faces well outside the disk were taken"


def test_distances_on_the_sphere_are_great_circles():
    V, F = icosphere(4)
    g = ElementGeodesics(V, F)
    C = V[F].mean(axis=1)
    h = np.linalg.norm(V[F[:, 0]] - V[F[:, 1]], axis=1).mean()
    for f in (0, 1000, 3000):
        p = C[f] / np.linalg.norm(C[f])
        d = g.from_point(f, C[f])
        e = np.arccos(np.clip((C / np.linalg.norm(C, axis=1)[:, None]) @ p, -1, 1))
        near = e < 1.2
        assert np.abs(d[near] - e[near]).max() < 0.75 * h


def test_grow_and_shrink_by_distance_stay_round(plane):
    V, F, g, C = plane
    f = int(np.argmin(np.linalg.norm(C, axis=1)))
    disk = g.within_point(f, C[f], 0.5)
    e = np.linalg.norm(C - C[f], axis=1)
    grown = g.within_set(disk, 0.2)
    assert set(disk) <= set(grown)
    assert set(np.flatnonzero(e < 0.7 - 2 * H)) <= set(grown) and not set(np.flatnonzero(e > 0.7 + 2 * H)) & set(grown)
    shrunk = g.shrink(disk, 0.2)
    assert set(shrunk) <= set(disk)
    assert set(np.flatnonzero(e < 0.3 - 2 * H)) <= set(shrunk) and not set(np.flatnonzero(e > 0.3 + 2 * H)) & set(
        shrunk
    )
    everything = np.arange(len(F))
    np.testing.assert_array_equal(g.shrink(everything, 0.5), everything)  # no border: nothing to shrink from


def test_tets_use_the_edge_graph():
    V, T = tet_bar()
    g = ElementGeodesics(V, T)
    C = V[T].mean(axis=1)
    d = g.from_point(0, C[0])
    e = np.linalg.norm(C - C[0], axis=1)
    h = np.linalg.norm(V[T[:, 0]] - V[T[:, 1]], axis=1).max()
    assert (d >= e - h).all(), "a path along edges is never shorter than the straight line (convex bar)"
    assert (d <= 1.5 * e + h).all(), "the edge graph's distance strays far from the straight line"


def test_other_components_are_out_of_reach():
    V, F = grid(4)
    V2, F2 = np.concatenate([V, V + [5, 0, 0]]), np.concatenate([F, F + len(V)])
    g = ElementGeodesics(V2, F2)
    d = g.from_set([0])
    assert np.isfinite(d[: len(F)]).all() and np.isinf(d[len(F) :]).all()
    assert set(g.within_set([0], 100.0)) == set(range(len(F)))
    with pytest.raises(LieshapeError):
        g.from_set([])


def test_connected_to_keeps_the_seeds_component():
    V, F = grid(6)
    A = dual_graph(F)
    C = V[F].mean(axis=1)
    left, right = np.flatnonzero(C[:, 0] < -0.5), np.flatnonzero(C[:, 0] > 0.5)
    got = connected_to(A, np.concatenate([left, right]), left[:1])
    np.testing.assert_array_equal(got, left)


def test_a_radius_solves_near_the_sources_only_and_agrees(plane):
    V, F, g, C = plane
    f = int(np.argmin(np.linalg.norm(C - [0.2, 0.1, 0], axis=1)))
    r = 0.3
    local = g.from_point(f, C[f], r)
    whole = g.from_point(f, C[f])
    assert np.isinf(local).sum() > len(F) / 2, "the solve was not restricted to the part near the point"
    near = whole < r + H
    np.testing.assert_allclose(local[near], whole[near], atol=0.5 * H)
    e = np.linalg.norm(C - C[f], axis=1)
    differ = np.setxor1d(g.within_point(f, C[f], r), np.flatnonzero(whole <= r))
    assert (np.abs(e[differ] - r) < H).all()


def test_tets_near_a_point_agree_with_the_whole_solve():
    V, T = tet_bar()
    g = ElementGeodesics(V, T)
    C = V[T].mean(axis=1)
    f = int(np.argmin(np.linalg.norm(C - C.mean(axis=0), axis=1)))
    r = 0.5
    local, whole = g.from_point(f, C[f], r), g.from_point(f, C[f])
    near = whole <= r
    np.testing.assert_allclose(local[near], whole[near], rtol=1e-12)
    np.testing.assert_array_equal(g.within_point(f, C[f], r), np.flatnonzero(near))
