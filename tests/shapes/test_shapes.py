"""Bundled meshes (valid, closed, outward, conforming, sizes by formula) and the analytic twist / bend."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from lieshape.errors import LieshapeError
from lieshape.shapes import bar, bend, boundary_faces, capsule, cylinder, helix, spiky_plane, tet_bar, twist

# ---------------------------------------------------------------- mesh checks


def directed_edges(F: np.ndarray) -> np.ndarray:
    return np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])


def check_triangles(V, F) -> None:
    """Dtypes, shapes, indices in range, every vertex used, no degenerate or repeated-index faces."""
    assert V.dtype == np.float64 and V.ndim == 2 and V.shape[1] == 3
    assert F.dtype == np.int64 and F.ndim == 2 and F.shape[1] == 3
    assert np.isfinite(V).all()
    assert F.min() >= 0 and F.max() < len(V)
    assert np.array_equal(np.unique(F), np.arange(len(V))), "unused vertices"
    assert (F[:, 0] != F[:, 1]).all() and (F[:, 1] != F[:, 2]).all() and (F[:, 2] != F[:, 0]).all()
    P = V[F]
    area = 0.5 * np.linalg.norm(np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]), axis=1)
    longest = np.linalg.norm(P - np.roll(P, 1, axis=1), axis=2).max(axis=1)
    assert (area > 0.1 * longest**2 * 0.25).all(), "sliver or degenerate faces"  # min angle > ~11 degrees
    assert len(np.unique(np.round(V, 12), axis=0)) == len(V), "duplicate vertices"


def signed_volume(V, F) -> float:
    P = V[F]
    return float(np.einsum("ij,ij->i", P[:, 0], np.cross(P[:, 1], P[:, 2])).sum() / 6.0)


def euler(V, F) -> int:
    E = np.unique(np.sort(directed_edges(F), axis=1), axis=0)
    return len(V) - len(E) + len(F)


def check_closed(V, F) -> None:
    """Every edge in exactly two faces with opposite orientation, outward (volume > 0), genus 0."""
    check_triangles(V, F)
    n = len(V)
    E = directed_edges(F)
    key = E[:, 0] * n + E[:, 1]
    assert len(np.unique(key)) == len(key), "a directed edge is used twice: inconsistent orientation or non-manifold"
    assert np.isin(E[:, 1] * n + E[:, 0], key).all(), "open edges"
    assert signed_volume(V, F) > 0
    assert euler(V, F) == 2


def tet_volumes(V, T) -> np.ndarray:
    P = V[T]
    return np.einsum("ij,ij->i", np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]), P[:, 3] - P[:, 0]) / 6.0


def polygon_area(r: float, sectors: int) -> float:
    return 0.5 * sectors * r**2 * np.sin(2 * np.pi / sectors)


# ---------------------------------------------------------------- meshes


def test_bar():
    V, F = bar()
    check_closed(V, F)
    nz, nx, ny = 40, 5, 5
    assert len(F) == 4 * (nx * ny + nx * nz + ny * nz) == 1700 and len(V) == 852
    assert np.isclose(signed_volume(V, F), 4.0 * 0.5 * 0.5)
    assert np.allclose(V.min(axis=0), [-0.25, -0.25, 0.0]) and np.allclose(V.max(axis=0), [0.25, 0.25, 4.0])
    # regular: every face a right isosceles triangle with legs 0.1
    P = V[F]
    edges = np.sort(np.linalg.norm(P - np.roll(P, 1, axis=1), axis=2), axis=1)
    assert np.allclose(edges, [0.1, 0.1, 0.1 * np.sqrt(2)])
    # each face's normal is the outward normal of the box side it lies on
    n = np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0])
    c = P.mean(axis=1)
    side = np.abs(np.stack([c[:, 0] / 0.25, c[:, 1] / 0.25, (c[:, 2] - 2.0) / 2.0], -1))
    k = side.argmax(axis=1)
    sign = np.sign(np.stack([c[:, 0], c[:, 1], c[:, 2] - 2.0], -1)[np.arange(len(F)), k])
    assert (n[np.arange(len(F)), k] * sign > 0).all()
    V2, F2 = bar(2.0, 1.0, 0.5, (3, 2, 1))
    check_closed(V2, F2)
    assert len(F2) == 4 * (2 * 1 + 2 * 3 + 1 * 3) and np.isclose(signed_volume(V2, F2), 1.0)


@pytest.mark.parametrize("rings,sectors", [(40, 24), (1, 3), (5, 7)])
def test_cylinder(rings, sectors):
    V, F = cylinder(rings=rings, sectors=sectors)
    check_closed(V, F)
    assert len(F) == 2 * sectors * (rings + 1) and len(V) == (rings + 1) * sectors + 2
    assert np.isclose(signed_volume(V, F), 4.0 * polygon_area(0.5, sectors))
    r = np.hypot(V[:-2, 0], V[:-2, 1])
    assert np.allclose(r, 0.5) and np.allclose(V[-2:], [[0, 0, 0], [0, 0, 4.0]])
    assert V[:, 2].min() == 0.0 and V[:, 2].max() == 4.0


def test_cylinder_defaults_and_open():
    V, F = cylinder()
    assert V.shape == (986, 3) and F.shape == (1968, 3)
    V, F = cylinder(caps=False)
    check_triangles(V, F)
    assert len(F) == 2 * 24 * 40 and len(V) == 41 * 24
    # open tube: the only boundary edges are the two end rings, the rest paired with opposite orientation
    n = len(V)
    E = directed_edges(F)
    key = E[:, 0] * n + E[:, 1]
    assert len(np.unique(key)) == len(key)
    open_edges = E[~np.isin(E[:, 1] * n + E[:, 0], key)]
    assert len(open_edges) == 2 * 24 and set(np.unique(V[open_edges, 2])) == {0.0, 4.0}


def test_capsule():
    V, F = capsule()
    check_closed(V, F)
    assert len(F) == 2 * 24 * (48 + 2 * 6 - 1) == 2832 and len(V) == 1418
    assert np.isclose(V[:, 2].min(), 0.0) and np.isclose(V[:, 2].max(), 6.0)
    # every vertex on the capsule: distance R to the segment z in [R, L - R] of the axis
    zc = np.clip(V[:, 2], 0.3, 5.7)
    assert np.allclose(np.linalg.norm(V - np.stack([0 * zc, 0 * zc, zc], -1), axis=1), 0.3)
    exact = np.pi * 0.3**2 * (6.0 - 0.6) + 4.0 / 3.0 * np.pi * 0.3**3
    assert 0.95 * exact < signed_volume(V, F) < exact
    V, F = capsule(length=1.0, radius=0.4, rings=1, sectors=5, cap_rings=1)
    check_closed(V, F)
    with pytest.raises(LieshapeError):
        capsule(length=0.6, radius=0.3)


def test_helix():
    V, F = helix()
    check_closed(V, F)
    segments, sectors = 128, 12
    assert len(F) == 2 * sectors * (segments + 1) == 3096 and len(V) == (segments + 1) * sectors + 2 == 1550
    # every ring vertex sits at tube_radius from the centre line, nearest to its own ring centre (no overlap)
    h = 1.0 / (2 * np.pi)
    t = np.linspace(0, 4 * np.pi, 20001)
    curve = np.stack([np.cos(t), np.sin(t), h * t], -1)
    d, i = cKDTree(curve).query(V[:-2])
    assert np.allclose(d, 0.15, atol=1e-4)
    ring = np.repeat(np.arange(segments + 1), sectors)
    assert np.allclose(t[i], 4 * np.pi * ring / segments, atol=2e-3)
    arc = 4 * np.pi * np.hypot(1.0, h)
    assert np.isclose(signed_volume(V, F), polygon_area(0.15, sectors) * arc, rtol=5e-3)
    V, F = helix(turns=0.5, radius=0.5, pitch=0.0, tube_radius=0.1, segments=7, sectors=4)
    check_closed(V, F)
    with pytest.raises(LieshapeError):
        helix(pitch=0.2, tube_radius=0.15)  # neighbouring turns would touch


def test_spiky_plane():
    V, F = spiky_plane()
    check_triangles(V, F)
    assert len(V) == 41**2 == 1681 and len(F) == 2 * 40**2 == 3200
    P = V[F]
    assert (np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0])[:, 2] > 0).all(), "faces must point up (+z)"
    assert euler(V, F) == 1  # a disk
    n = len(V)
    E = directed_edges(F)
    key = E[:, 0] * n + E[:, 1]
    assert len(np.unique(key)) == len(key)
    open_edges = E[~np.isin(E[:, 1] * n + E[:, 0], key)]
    assert len(open_edges) == 4 * 40 and np.allclose(np.abs(V[open_edges][..., :2]).max(axis=2), 1.0)
    assert np.allclose(V[np.abs(V[:, :2]).max(axis=1) == 1.0, 2], 0.0)  # flat border
    # three spikes of height 0.4 near the +x side (x = 0.6), none elsewhere
    for y in (-0.5, 0.0, 0.5):
        top = np.flatnonzero(np.isclose(V[:, 0], 0.6) & np.isclose(V[:, 1], y))
        assert np.isclose(V[top, 2], 0.4).all()
    assert (V[V[:, 0] < 0.39, 2] == 0).all()
    V, F = spiky_plane(size=1.0, resolution=4, spikes=[(0.0, 0.0, 1.0, 0.3)])
    assert V[:, 2].max() == 1.0 and len(F) == 32


def test_tet_bar_and_boundary():
    V, T = tet_bar()
    assert V.dtype == np.float64 and T.dtype == np.int64 and T.shape[1] == 4
    nz, nx, ny = 20, 3, 3
    assert len(T) == 6 * nx * ny * nz == 1080 and len(V) == (nx + 1) * (ny + 1) * (nz + 1) == 336
    assert T.min() >= 0 and T.max() < len(V) and np.array_equal(np.unique(T), np.arange(len(V)))
    vol = tet_volumes(V, T)
    assert (vol > 0).all() and np.allclose(vol, vol[0])  # identical cells
    assert np.isclose(vol.sum(), 4.0 * 0.5 * 0.5)
    # conforming: every triangle in one or two tets, and those in one tet lie on the box surface
    tris = np.sort(T[:, [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]]].reshape(-1, 3), axis=1)
    uniq, counts = np.unique(tris, axis=0, return_counts=True)
    assert set(counts) == {1, 2}
    lo, hi = np.array([-0.25, -0.25, 0.0]), np.array([0.25, 0.25, 4.0])
    P = V[uniq[counts == 1]]
    on_side = (np.isclose(P, lo).all(axis=1) | np.isclose(P, hi).all(axis=1)).any(axis=1)
    assert on_side.all()
    B = boundary_faces(T)
    assert len(B) == 4 * (nx * ny + nx * nz + ny * nz) == 516
    assert len(B) == int((counts == 1).sum())
    Vb = V[np.unique(B)]
    _, Bb = np.unique(B, return_inverse=True)
    check_closed(Vb, Bb.reshape(-1, 3).astype(np.int64))
    assert np.isclose(signed_volume(V, B), vol.sum())
    V2, T2 = tet_bar(1.0, 2.0, 3.0, (1, 1, 1))
    assert len(T2) == 6 and np.isclose(tet_volumes(V2, T2).sum(), 6.0) and len(boundary_faces(T2)) == 12


def test_boundary_faces_single_tet():
    B = boundary_faces(np.array([[0, 1, 2, 3]]))
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    check_closed(V, B)
    assert np.isclose(signed_volume(V, B), 1 / 6)
    with pytest.raises(LieshapeError):
        boundary_faces(np.zeros((3, 3), dtype=int))


def test_deterministic_and_bad_arguments():
    for f in (bar, cylinder, capsule, helix, spiky_plane, tet_bar):
        a, b = f(), f()
        assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    for call in (
        lambda: bar(length=0.0),
        lambda: bar(segments=(0, 1, 1)),
        lambda: cylinder(sectors=2),
        lambda: tet_bar(width=-1.0),
        lambda: spiky_plane(resolution=0),
        lambda: helix(radius=0.0),
    ):
        with pytest.raises(LieshapeError):
            call()


# ---------------------------------------------------------------- twist


def test_twist_identity_fixed_end_and_axis_distance():
    V, _ = bar()
    assert np.array_equal(twist(V, 0.0), V)
    for angle in (0.7, -2.0, 3 * np.pi, 11.0):
        W = twist(V, angle)
        base = V[:, 2] == 0.0
        assert np.allclose(W[base], V[base], atol=0, rtol=0)  # the z0 end does not move at all
        assert np.array_equal(W[:, 2], V[:, 2])
        assert np.allclose(np.hypot(W[:, 0], W[:, 1]), np.hypot(V[:, 0], V[:, 1]))
        # the rotation angle grows linearly with z
        th = np.arctan2(W[:, 1], W[:, 0]) - np.arctan2(V[:, 1], V[:, 0])
        assert np.allclose(np.angle(np.exp(1j * (th - angle * V[:, 2] / 4.0))), 0.0, atol=1e-12)


def test_twist_full_turns_and_composition():
    V, _ = bar()
    top = V[:, 2] == 4.0
    assert np.allclose(twist(V, 2 * np.pi)[top], V[top])
    assert np.allclose(twist(V, 6 * np.pi)[top], V[top])
    assert np.allclose(twist(V, np.pi)[top][:, :2], -V[top][:, :2])
    assert not np.allclose(twist(V, 2 * np.pi), V)  # the middle is turned half a turn
    for a, b in ((0.3, 1.1), (2.5, -4.0), (3 * np.pi, np.pi)):
        assert np.allclose(twist(twist(V, a), b), twist(V, a + b))


def test_twist_explicit_range_and_axes():
    V = np.random.default_rng(0).normal(size=(50, 3))
    W = twist(V, 1.0, axis_start=-1.0, axis_end=1.0)
    z = V[:, 2]
    expect = np.stack([np.cos(0.5 * (z + 1)), np.sin(0.5 * (z + 1))], -1)
    c = (V[:, 0] + 1j * V[:, 1]) * (expect[:, 0] + 1j * expect[:, 1])
    assert np.allclose(W[:, 0], c.real) and np.allclose(W[:, 1], c.imag)
    # about x: the same as about z after cycling the coordinates (x, y, z) -> (y, z, x)
    perm = [1, 2, 0]
    assert np.allclose(twist(V, 0.8, axis="x")[:, perm], twist(V[:, perm], 0.8))
    assert np.allclose(twist(V, 0.8, axis="y")[:, [2, 0, 1]], twist(V[:, [2, 0, 1]], 0.8))
    assert twist(V.reshape(5, 10, 3), 0.4).shape == (5, 10, 3)
    with pytest.raises(LieshapeError):
        twist(V, 1.0, axis="w")
    with pytest.raises(LieshapeError):
        twist(np.zeros((4, 3)), 1.0)


# ---------------------------------------------------------------- bend


def test_bend_zero_is_identity():
    V, _ = bar()
    assert np.array_equal(bend(V, 0.0), V)
    assert np.array_equal(bend(V, -0.0), V)


@pytest.mark.parametrize("angle", [1e-8, 0.3, np.pi / 2, -1.0, np.pi, 2 * np.pi, 9.0])
def test_bend_centre_line(angle):
    L = 4.0
    z = np.linspace(0.0, L, 4001)
    C = np.stack([0 * z, 0 * z, z], -1)
    W = bend(C, angle)
    assert np.allclose(W[:, 1], 0.0)
    R = L / angle
    th = angle * z / L
    chords = np.linalg.norm(np.diff(W, axis=0), axis=1)
    assert np.allclose(chords, 2 * abs(R) * np.sin(abs(np.diff(th)) / 2), rtol=1e-9, atol=1e-14)
    assert np.allclose(np.concatenate([[0.0], np.cumsum(chords)]), z, rtol=1e-6)  # arc length = z
    assert np.allclose(W[-1], [2 * R * np.sin(angle / 2) ** 2, 0.0, R * np.sin(angle)], atol=1e-12)  # R (1 - cos a)
    if abs(angle) > 1e-3:
        assert np.allclose(W[-1], [R * (1 - np.cos(angle)), 0.0, R * np.sin(angle)], atol=1e-12)
    assert np.array_equal(W[0], [0.0, 0.0, 0.0])
    # at every point the curve lies at distance |R| from the centre of curvature (R, 0, 0)
    if abs(angle) > 1e-3:
        assert np.allclose(np.linalg.norm(W - [R, 0.0, 0.0], axis=1), abs(R))


def test_bend_quarter_circle_sign_and_offsets():
    V, _ = bar()
    W = bend(V, np.pi / 2)
    R = 8 / np.pi
    assert np.allclose(W[:, 1], V[:, 1])
    # pure bend: distance from the centre of curvature (R, *, 0) is R - x, the angle around it is pi/2 * z / L
    d = np.hypot(W[:, 0] - R, W[:, 2])
    assert np.allclose(d, R - V[:, 0])
    top = V[:, 2] == 4.0
    assert np.allclose(W[top][:, 0], R) and np.allclose(W[top][:, 2], R - V[top, 0])  # x offset along -z there
    assert W[:, 0].max() > 1.0  # positive angle bends towards +x
    base = V[:, 2] == 0.0
    assert np.array_equal(W[base], V[base])


def test_bend_small_angles_and_smoothness():
    V, _ = bar()
    for a in (1e-12, 1e-8, 1e-6):
        assert np.allclose(bend(V, a), V, atol=10 * a)
    # derivative in the angle at 0: (z^2 / (2 L), 0, -x z / L), from both sides and across tiny angles
    L = 4.0
    x, z = V[:, 0], V[:, 2]
    d0 = np.stack([z**2 / (2 * L), 0 * z, -x * z / L], -1)
    for h in (1e-8, 1e-6, 1e-4):
        assert np.allclose((bend(V, h) - bend(V, -h)) / (2 * h), d0, atol=1e-6)
        assert np.allclose((bend(V, h) - V) / h, d0, atol=1e-3)
    angles = np.concatenate([-np.logspace(-12, -1, 60)[::-1], [0.0], np.logspace(-12, -1, 60)])
    tip = np.array([bend([[0.1, 0.0, L]], a, length=L)[0] for a in angles])
    a = angles
    expect = np.stack(  # Taylor series in the angle, good to O(a^5)
        [
            L * (a / 2 - a**3 / 24) + 0.1 * (1 - a**2 / 2 + a**4 / 24),
            0 * a,
            L * (1 - a**2 / 6 + a**4 / 120) - 0.1 * (a - a**3 / 6),
        ],
        -1,
    )
    assert np.allclose(tip, expect, rtol=0, atol=1e-14 + a[:, None] ** 4)
    slope = np.abs(np.diff(tip, axis=0)) / np.diff(a)[:, None]
    assert slope.max() <= L / 2 + 0.1 + 1e-6  # Lipschitz in the angle: no jump anywhere, in particular near 1e-8


def test_bend_length_argument_and_shape():
    C = np.array([[0.0, 0.0, 1.0]])
    assert np.allclose(bend(C, np.pi, length=2.0), [[2 / np.pi, 0.0, 2 / np.pi]])
    assert np.allclose(bend(C, np.pi), [[2 / np.pi, 0.0, 0.0]])  # length defaults to the max z
    assert bend(np.zeros((2, 3, 3)) + [0, 0, 1.0], 0.5).shape == (2, 3, 3)
    with pytest.raises(LieshapeError):
        bend(np.zeros((3, 3)), 1.0)
