"""Plane selections against analytic shapes: the side of a plane, the symmetry plane of a tilted, shifted
ellipsoid, and mirrored selections on a symmetric sphere."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from _surfaces import icosphere
from lieshape.errors import LieshapeError
from lieshape.gui.regions import mirror_elements, mirror_points, plane_side, symmetry_plane
from lieshape.shapes import bar, tet_bar


def test_plane_side_is_the_centroids_half_space():
    V, F = bar(length=2.0, segments=(10, 2, 2))
    C = V[F].mean(axis=1)
    np.testing.assert_array_equal(plane_side(V, F, [0, 0, 1.0], [0, 0, 2.0]), np.flatnonzero(C[:, 2] > 1.0))
    n = np.array([1.0, 1.0, 0.5])
    got = plane_side(V, F, [0.1, 0, 0.4], -n)
    np.testing.assert_array_equal(got, np.flatnonzero((C - [0.1, 0, 0.4]) @ n < 0))
    with pytest.raises(LieshapeError):
        plane_side(V, F, [0, 0, 0], [0, 0, 0])


@pytest.mark.parametrize("axis, k", [("x", 0), ("y", 1), ("z", 2)])
def test_symmetry_plane_of_a_tilted_shifted_ellipsoid(axis, k):
    V, F = icosphere(3)
    R = Rotation.from_euler("zyx", [12, -8, 5], degrees=True).as_matrix()
    shift = np.array([0.3, -0.2, 0.5])
    X = (V * [2.0, 1.3, 0.7]) @ R.T + shift  # symmetric about the three planes through shift normal to R's columns
    n, d = symmetry_plane(X, F, axis)
    want = R[:, k]
    assert np.degrees(np.arccos(min(abs(n @ want), 1.0))) < 0.5
    assert abs(abs(d) - abs(want @ shift)) < 1e-3
    np.testing.assert_allclose(np.sort(mirror_points(X, n, d), axis=0), np.sort(X, axis=0), atol=0.02)
    with pytest.raises(LieshapeError):
        symmetry_plane(X, F, "w")


def test_mirrored_selection_on_a_symmetric_sphere():
    V, F = icosphere(3)
    C = V[F].mean(axis=1)
    n, d = symmetry_plane(V, F, "x")
    np.testing.assert_allclose(np.abs(n), [1, 0, 0], atol=1e-9)
    assert abs(d) < 1e-9
    left = np.flatnonzero((C[:, 0] > 0.3) & (C[:, 2] > 0.2))
    right = mirror_elements(V, F, left, n, d)
    np.testing.assert_allclose(np.sort(C[right] @ [-1, 1, 1]), np.sort(C[left] @ [1, 1, 1]), atol=1e-9)
    np.testing.assert_allclose(np.sort(C[right], axis=0), np.sort(C[left] * [-1, 1, 1], axis=0), atol=1e-9)
    np.testing.assert_array_equal(mirror_elements(V, F, right, n, d), left)


def test_tets_have_planes_too():
    V, T = tet_bar()
    n, d = symmetry_plane(V, T, "x")
    assert abs(n[0]) > 0.999
    C = V[T].mean(axis=1)
    np.testing.assert_array_equal(plane_side(V, T, C.mean(axis=0), [0, 0, 1]), np.flatnonzero(C[:, 2] > C[:, 2].mean()))
