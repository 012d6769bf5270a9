"""Screen space: the page's camera, a brush radius in pixels as a length on the mesh, and the elements seen inside
a box or a lasso drawn on the canvas.

The camera is viser's (OpenCV convention: world point x = R p + t for p in camera coordinates, +z forward, +y
down; vertical field of view ``fov``; pixels (0, 0) at the top left). :func:`visible_triangles` rasterises the
surface into a depth buffer (numba, one pass over the triangles) so that a box or lasso takes the elements seen
there, not those hidden behind (unless ``through``).

Example::

    cam = Camera.of(client.camera)
    r = cam.world_radius(20, hit_point)              # 20 pixels at the hit point, in mesh units
    el = elements_in_region(cam, V, tris, owner, box=((100, 80), (300, 240)))
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..errors import LieshapeError


def _rotation(wxyz) -> np.ndarray:
    from .session import quaternion_matrix

    return quaternion_matrix(wxyz)


@dataclass
class Camera:
    """A pinhole camera: ``position`` (3,), orientation ``wxyz``, vertical ``fov`` (radians), image size."""

    position: np.ndarray
    wxyz: np.ndarray
    fov: float
    width: int
    height: int

    @classmethod
    def of(cls, camera) -> Camera:
        """From a viser camera handle (or anything with position, wxyz, fov, image_width, image_height)."""
        w, h = int(camera.image_width), int(camera.image_height)
        if w <= 0 or h <= 0:
            raise LieshapeError("the page has not reported its canvas size yet")
        return cls(np.asarray(camera.position, float), np.asarray(camera.wxyz, float), float(camera.fov), w, h)

    @property
    def R(self) -> np.ndarray:
        return _rotation(self.wxyz)

    @property
    def focal(self) -> float:
        """Focal length in pixels."""
        return 0.5 * self.height / np.tan(0.5 * self.fov)

    def to_camera(self, points) -> np.ndarray:
        """(k, 3) camera coordinates R^T (x - t) of world points."""
        return (np.atleast_2d(np.asarray(points, dtype=float)) - self.position) @ self.R

    def project(self, points) -> tuple[np.ndarray, np.ndarray]:
        """Pixel positions (k, 2) and depths (k,) of world points (pixels meaningless where depth <= 0)."""
        p = self.to_camera(points)
        z = p[:, 2]
        safe = np.where(np.abs(z) > 1e-300, z, 1e-300)
        f = self.focal
        return np.column_stack([0.5 * self.width + f * p[:, 0] / safe, 0.5 * self.height + f * p[:, 1] / safe]), z

    def world_radius(self, pixels: float, point) -> float:
        """The length on a plane facing the camera at ``point`` that spans ``pixels`` on screen."""
        z = float(self.to_camera(point)[0, 2])
        if z <= 0:
            raise LieshapeError("the point is behind the camera")
        return float(pixels) * z / self.focal


@njit(cache=True)
def _rasterise(px, depth, tris, width, height, zbuf, ids):  # pragma: no cover - compiled
    near = 1e-9
    for k in range(tris.shape[0]):
        a, b, c = tris[k, 0], tris[k, 1], tris[k, 2]
        za, zb, zc = depth[a], depth[b], depth[c]
        if za <= near or zb <= near or zc <= near:
            continue  # (partly) behind the camera: left out
        ax, ay = px[a, 0], px[a, 1]
        bx, by = px[b, 0], px[b, 1]
        cx, cy = px[c, 0], px[c, 1]
        area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
        if area == 0.0:
            continue
        x0 = max(int(np.floor(min(ax, bx, cx))), 0)
        x1 = min(int(np.ceil(max(ax, bx, cx))), width - 1)
        y0 = max(int(np.floor(min(ay, by, cy))), 0)
        y1 = min(int(np.ceil(max(ay, by, cy))), height - 1)
        inv = 1.0 / area
        for y in range(y0, y1 + 1):
            sy = y + 0.5
            for x in range(x0, x1 + 1):
                sx = x + 0.5
                w0 = ((bx - sx) * (cy - sy) - (by - sy) * (cx - sx)) * inv
                w1 = ((cx - sx) * (ay - sy) - (cy - sy) * (ax - sx)) * inv
                w2 = 1.0 - w0 - w1
                if w0 < 0.0 or w1 < 0.0 or w2 < 0.0:
                    continue
                z = 1.0 / (w0 / za + w1 / zb + w2 / zc)  # perspective-correct depth
                if z < zbuf[y, x]:
                    zbuf[y, x] = z
                    ids[y, x] = k


def depth_buffer(cam: Camera, V, tris) -> tuple[np.ndarray, np.ndarray]:
    """(height, width) depth of the nearest triangle at each pixel centre (inf: none) and its index (-1)."""
    px, z = cam.project(V)
    zbuf = np.full((cam.height, cam.width), np.inf)
    ids = np.full((cam.height, cam.width), -1, dtype=np.int64)
    _rasterise(px, z, np.ascontiguousarray(tris, dtype=np.int64), cam.width, cam.height, zbuf, ids)
    return zbuf, ids


def visible_triangles(cam: Camera, V, tris, tolerance_px: float = 4.0) -> np.ndarray:
    """Boolean mask of the triangles seen at their centroid: in the image, in front of the camera, and no more
    than ``tolerance_px`` pixel sizes behind the nearest surface there (or the nearest surface itself)."""
    V = np.asarray(V, dtype=float)
    tris = np.asarray(tris, dtype=np.int64)
    zbuf, ids = depth_buffer(cam, V, tris)
    cpx, cz = cam.project(V[tris].mean(axis=1))
    x = np.floor(cpx[:, 0]).astype(np.int64)
    y = np.floor(cpx[:, 1]).astype(np.int64)
    ok = (cz > 0) & (x >= 0) & (x < cam.width) & (y >= 0) & (y < cam.height)
    out = np.zeros(len(tris), dtype=bool)
    k = np.flatnonzero(ok)
    zb, own = zbuf[y[k], x[k]], ids[y[k], x[k]]
    out[k] = (own == k) | (cz[k] <= zb + tolerance_px * cz[k] / cam.focal)
    return out


def inside_polygon(points, polygon) -> np.ndarray:
    """Boolean mask of the 2D ``points`` (k, 2) inside ``polygon`` (p, 2), by the even-odd rule."""
    P = np.asarray(points, dtype=float).reshape(-1, 2)
    Q = np.asarray(polygon, dtype=float).reshape(-1, 2)
    if len(Q) < 3:
        raise LieshapeError("a lasso needs at least 3 points")
    inside = np.zeros(len(P), dtype=bool)
    x, y = P[:, 0], P[:, 1]
    for (x0, y0), (x1, y1) in zip(Q, np.roll(Q, -1, axis=0), strict=True):
        crosses = (y0 > y) != (y1 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
        inside ^= crosses & (x < xc)
    return inside


def elements_in_region(cam: Camera, V, tris, owner, box=None, lasso=None, through: bool = False) -> np.ndarray:
    """Sorted elements (``owner`` of the surface triangles ``tris``) whose triangles' centroids project inside
    ``box`` ((x0, y0), (x1, y1) pixels, any corner order) or ``lasso`` ((p, 2) pixels), seen from the camera
    (all of them, hidden ones too, with ``through``)."""
    if (box is None) == (lasso is None):
        raise LieshapeError("give a box or a lasso")
    V = np.asarray(V, dtype=float)
    tris = np.asarray(tris, dtype=np.int64)
    cpx, cz = cam.project(V[tris].mean(axis=1))
    if box is not None:
        (x0, y0), (x1, y1) = np.asarray(box, dtype=float).reshape(2, 2)
        inside = (cpx[:, 0] >= min(x0, x1)) & (cpx[:, 0] <= max(x0, x1))
        inside &= (cpx[:, 1] >= min(y0, y1)) & (cpx[:, 1] <= max(y0, y1))
    else:
        inside = inside_polygon(cpx, lasso)
    inside &= cz > 0
    if not through:
        inside &= visible_triangles(cam, V, tris)
    return np.unique(np.asarray(owner)[inside])
