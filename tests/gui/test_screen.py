"""Screen space against analytic cameras: pixel radii as lengths, the depth buffer's visible triangles on a convex
sphere and behind an occluder, boxes and lassos."""

from __future__ import annotations

import numpy as np
import pytest

from _surfaces import grid, icosphere
from lieshape.errors import LieshapeError
from lieshape.gui.screen import Camera, elements_in_region, inside_polygon, visible_triangles

W, H = 320, 240


def looking_down(height: float = 3.0, fov_deg: float = 50.0) -> Camera:
    """At (0, 0, height) looking down -z: camera x = world x, camera y = world -y (OpenCV: +y down)."""
    wxyz = np.array([0.0, 1.0, 0.0, 0.0])  # 180 degrees about x: z forward becomes -z
    return Camera(np.array([0.0, 0.0, height]), wxyz, np.radians(fov_deg), W, H)


def test_projection_and_world_radius():
    cam = looking_down()
    px, z = cam.project([[0.0, 0.0, 0.0], [0.5, 0.25, 0.0]])
    np.testing.assert_allclose(px[0], [W / 2, H / 2])
    np.testing.assert_allclose(z, [3.0, 3.0])
    f = 0.5 * H / np.tan(np.radians(25))
    np.testing.assert_allclose(px[1], [W / 2 + f * 0.5 / 3, H / 2 - f * 0.25 / 3])
    r = cam.world_radius(20.0, [0.3, -0.2, 0.5])
    a, _ = cam.project([[0.3, -0.2, 0.5], [0.3 + r, -0.2, 0.5]])
    np.testing.assert_allclose(np.linalg.norm(a[1] - a[0]), 20.0)
    with pytest.raises(LieshapeError):
        cam.world_radius(20.0, [0.0, 0.0, 5.0])  # behind


def test_visible_triangles_of_a_sphere_face_the_camera():
    V, F = icosphere(3)
    cam = looking_down(height=4.0)
    seen = visible_triangles(cam, V, F)
    C = V[F].mean(axis=1)
    n = C / np.linalg.norm(C, axis=1)[:, None]
    facing = np.einsum("ij,ij->i", n, cam.position - C) / np.linalg.norm(cam.position - C, axis=1)
    assert seen[facing > 0.2].all(), "faces turned to the camera are hidden"
    assert not seen[facing < -0.2].any(), "faces on the far side are seen through the sphere"


def test_an_occluder_hides_what_is_behind_unless_through():
    V, F = grid(8, half=0.5)
    V2 = np.concatenate([V + [0, 0, 1.0], V])  # a square at z = 1 above one at z = 0, seen from above
    F2 = np.concatenate([F, F + len(V)])
    cam = looking_down()
    owner = np.arange(len(F2))
    box = ((0, 0), (W, H))
    got = elements_in_region(cam, V2, F2, owner, box=box)
    np.testing.assert_array_equal(got, np.arange(len(F)))
    np.testing.assert_array_equal(elements_in_region(cam, V2, F2, owner, box=box, through=True), owner)


def test_box_and_lasso_take_the_centroids_inside():
    V, F = grid(20, half=1.0)
    cam = looking_down()
    C = V[F].mean(axis=1)
    px, _ = cam.project(C)
    owner = np.arange(len(F)) // 2  # two triangles per element, as a tet's boundary triangles
    box = ((100, 60), (180, 150))
    inside = (px[:, 0] >= 100) & (px[:, 0] <= 180) & (px[:, 1] >= 60) & (px[:, 1] <= 150)
    np.testing.assert_array_equal(elements_in_region(cam, V, F, owner, box=box[::-1]), np.unique(owner[inside]))
    tri = np.array([[60.0, 40.0], [280.0, 80.0], [150.0, 220.0]])
    got = elements_in_region(cam, V, F, owner, lasso=tri)
    # point in triangle by barycentric coordinates
    T = np.column_stack([tri[1] - tri[0], tri[2] - tri[0]])
    uv = np.linalg.solve(T, (px - tri[0]).T).T
    want = (uv >= 0).all(axis=1) & (uv.sum(axis=1) <= 1)
    np.testing.assert_array_equal(got, np.unique(owner[want]))
    with pytest.raises(LieshapeError):
        elements_in_region(cam, V, F, owner)
    with pytest.raises(LieshapeError):
        inside_polygon(px, tri[:2])


def test_camera_of_a_viser_like_handle():
    class Cam:
        position, wxyz, fov, image_width, image_height = (0, 0, 3), (0, 1, 0, 0), 0.8, W, H

    cam = Camera.of(Cam())
    assert (cam.width, cam.height, cam.fov) == (W, H, 0.8)
    Cam.image_width = 0
    with pytest.raises(LieshapeError):
        Camera.of(Cam())
