"""Segmentation-based interpolation (thesis Alg. 6) against analytic twists and bends, next to Alg. 5.

Run with ``-s`` to see the error table (max vertex error over t in TIMES, % of the bounding-box diagonal).
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest

from lieshape import shapes
from lieshape.errors import LieshapeError
from lieshape.groups.se3 import SE3, so3_exp
from lieshape.meshes.interpolate import MeshInterpolation
from lieshape.meshes.segmented import SegmentedInterpolation, kabsch, rotation_cosines, segments

TIMES = (0.25, 0.5, 0.75, -0.25, 1.25)
PI = np.pi


def diag(V):
    return np.linalg.norm(V.max(0) - V.min(0))


@cache
def problem(shape, kind, k):
    V, F = getattr(shapes, shape)()
    return V, F, getattr(shapes, kind)(V, k * PI)


def bottom(V, F):
    """Elements touching the z = 0 end: the part the analytic twists and bends keep in place."""
    return np.flatnonzero(V[F][:, :, 2].min(axis=1) < 1e-9)


@cache
def interpolator(shape, kind, k, variant):
    V, F, V1 = problem(shape, kind, k)
    if variant in ("lie", "lie-unwrap"):
        return MeshInterpolation(V, V1, F, method=variant)
    kwargs = {
        "seg": {},
        "seg-rotation": {"criterion": "rotation"},
        "seg-chain": {"stitch": "chain", "anchor": bottom(V, F)},
    }[variant]
    return SegmentedInterpolation(V, V1, F, **kwargs)


@cache
def error(shape, kind, k, variant):
    """Max vertex error over TIMES against the analytic in-between, in % of the bounding-box diagonal."""
    V, _, _ = problem(shape, kind, k)
    f, deform = interpolator(shape, kind, k, variant), getattr(shapes, kind)
    return 100.0 * max(np.linalg.norm(f(t) - deform(V, t * k * PI), axis=1).max() for t in TIMES) / diag(V)


# (shape, deformation, angle / pi, expected (large, base) components, bound for Alg. 6 as in the thesis, bound with
# stitch="chain" anchored at z = 0; None: not checked). Bounds in % of the diagonal: measured values (see the table in
# test_report) with a margin, so that a regression fails. The 2 pi and 3 pi twists and the 1.5 pi bends of the
# triangle meshes (and the tet bar at 3 pi) are where Alg. 6 fails (errors of 17-73 %); their bounds only pin the
# current behaviour.
CASES = [
    ("cylinder", "twist", 0.5, (0, 1), 0.03, 0.03),
    ("cylinder", "twist", 1.0, (1, 1), 0.1, 0.1),
    ("cylinder", "twist", 1.5, (1, 1), 0.3, 0.3),
    ("cylinder", "twist", 2.0, (1, 2), 25.0, 0.65),
    ("cylinder", "twist", 3.0, (2, 2), 25.0, 2.0),
    ("cylinder", "bend", 0.5, (0, 1), 0.25, 0.25),
    ("cylinder", "bend", 1.0, (1, 1), 1.3, 1.3),
    ("cylinder", "bend", 1.5, (2, 1), 76.0, None),
    ("bar", "twist", 0.5, (0, 1), 0.15, 0.15),
    ("bar", "twist", 1.0, (1, 1), 0.4, 0.4),
    ("bar", "twist", 1.5, (1, 1), 0.9, 0.9),
    ("bar", "twist", 2.0, (1, 2), 18.5, 1.4),
    ("bar", "twist", 3.0, (2, 2), 18.5, 3.0),
    ("bar", "bend", 0.5, (0, 1), 0.2, 0.2),
    ("bar", "bend", 1.0, (1, 1), 0.4, 0.4),
    ("bar", "bend", 1.5, (2, 1), 73.0, None),
    ("tet_bar", "twist", 1.0, (1, 1), 1.0, 1.0),
    ("tet_bar", "twist", 1.5, (1, 1), 2.4, 2.4),
    ("tet_bar", "twist", 2.0, (1, 2), 19.0, 5.5),
    ("tet_bar", "twist", 3.0, (2, 1), 19.0, None),
    ("tet_bar", "bend", 1.5, (1, 1), 1.0, 1.0),
]
IDS = [f"{s}-{d}-{k}pi" for s, d, k, *_ in CASES]


@pytest.mark.parametrize("shape, kind, k, counts, bound, chain_bound", CASES, ids=IDS)
def test_ends_components_and_in_betweens(shape, kind, k, counts, bound, chain_bound):
    V, _, V1 = problem(shape, kind, k)
    seg = interpolator(shape, kind, k, "seg")
    for variant in ("seg", "seg-chain"):
        f = interpolator(shape, kind, k, variant)
        assert np.abs(f(0.0) - V).max() <= 1e-9 * diag(V)
        assert np.abs(f(1.0) - V1).max() <= 1e-9 * diag(V)
    assert (seg.n_large, seg.segments.n_base) == counts
    assert error(shape, kind, k, "seg") < bound
    if chain_bound is not None:
        assert error(shape, kind, k, "seg-chain") < chain_bound


def test_rotation_criterion_sees_turns_about_the_normal():
    """Bending a tube by 1.5 pi turns the faces on its +-y sides in their own plane by up to 1.5 pi: the normal test
    leaves them in the base, where the principal log turns them the short way; the rotation test catches them."""
    for shape, bound in (("cylinder", 4.5), ("bar", 1.3)):
        assert error(shape, "bend", 1.5, "seg") > 50.0
        assert error(shape, "bend", 1.5, "seg-rotation") < bound


def test_no_large_deformation_is_alg5():
    V, F, V1 = problem("cylinder", "twist", 0.5)
    seg, lie = interpolator("cylinder", "twist", 0.5, "seg"), interpolator("cylinder", "twist", 0.5, "lie")
    assert seg.n_large == 0
    for t in TIMES:
        assert np.abs(seg(t) - lie(t)).max() <= 1e-12 * diag(V)


@pytest.mark.parametrize("angle", [0.8 * PI, 1.3 * PI])
def test_a_rigid_motion_follows_its_principal_screw(angle):
    """Everything turns by more than 90 degrees: one large component, no base, residual the identity; the path is
    exp(t log g), the principal screw (a 1.3 pi turn goes -0.7 pi: one rotation, nothing to unwrap it against)."""
    V, F = shapes.bar()
    g = np.eye(4)
    g[:3, :3], g[:3, 3] = so3_exp(angle * np.array([0.6, 0.0, 0.8])), [1.0, -2.0, 0.5]
    V1 = V @ g[:3, :3].T + g[:3, 3]
    seg = SegmentedInterpolation(V, V1, F, criterion="rotation")
    assert (seg.n_large, seg.segments.n_base) == (1, 0)
    xi = SE3.log(g)
    assert np.linalg.norm(xi[:3]) <= PI + 1e-12
    for t in TIMES:
        gt = SE3.exp(t * xi)
        assert np.abs(seg(t) - (V @ gt[:3, :3].T + gt[:3, 3])).max() <= 1e-9 * diag(V)


def test_every_vertex_is_assigned_once_and_boundaries_come_from_the_base():
    V, F, V1 = problem("bar", "twist", 3.0)
    seg = interpolator("bar", "twist", 3.0, "seg")
    own = np.concatenate([c.own for c in seg.components])
    assert len(np.unique(own)) == len(own)  # no vertex given by two large components here
    assert np.intersect1d(own, seg.base_verts).size == 0
    assert np.union1d(own, seg.base_verts).size == len(V)
    base_elements = ~seg.segments.large
    boundary = np.intersect1d(np.unique(F[seg.segments.large]), np.unique(F[base_elements]))
    assert boundary.size and np.isin(boundary, seg.base_verts).all()
    Yb = seg.base(0.37)
    assert np.array_equal(seg(0.37)[seg.base_verts], Yb)  # stitch="base": the base is taken as Alg. 5 gives it


def test_segmentation_bands_of_a_twist():
    """A 1.5 pi twist of the cylinder: faces turn by 1.5 pi z / L, so those above z ~ L / 3 are large (plus a ring),
    and the extension reaches 3 rings further down into the base."""
    V, F, V1 = problem("cylinder", "twist", 1.5)
    s = segments(V, V1, F)
    z = V[F].mean(axis=1)[:, 2]
    side = np.ptp(V[F][:, :, 2], axis=1) > 0
    assert np.all(z[side & s.flagged] > 4.0 / 3 - 0.1) and np.all(z[side & ~s.large] < 4.0 / 3 + 0.05)
    assert s.large[np.argmax(z)]  # the top cap joins through the 1-ring
    (Oj,) = s.overlap
    assert not (Oj & s.large).any() and 0.2 < np.ptp(z[Oj & side]) < 0.45  # about 3 rings of 0.1


def test_kabsch_and_rotation_cosines():
    rng = np.random.default_rng(1)
    A = rng.normal(size=(20, 3))
    R = so3_exp(np.array([0.4, -2.0, 1.1]))
    R_, d_ = kabsch(A, A @ R.T + [3.0, 0.0, -1.0])
    assert np.allclose(R_, R) and np.allclose(d_, [3.0, 0.0, -1.0])
    V, T = shapes.tet_bar()
    c = rotation_cosines(V, V @ so3_exp(np.array([0.0, 0.0, 2.0])).T, T)
    assert np.allclose(c, np.cos(2.0))


def test_bad_arguments():
    V, T = shapes.tet_bar()
    with pytest.raises(LieshapeError):
        SegmentedInterpolation(V, V, T, criterion="normal")
    with pytest.raises(LieshapeError):
        SegmentedInterpolation(V, V, T, stitch="glue")
    with pytest.raises(LieshapeError):
        SegmentedInterpolation(V, V, T, method="linear")


# lie-segmented as the CLI runs it (rotation test, lie-unwrap pieces, chained stitching from the stillest element).
# Measured: cylinder twist 2 pi / 3 pi: 0.43 % / 1.39 %; bar: 0.95 % / 2.31 %; tet bar 2 pi: 2.90 %.
@pytest.mark.parametrize(
    "shape, angle, bound",
    [("cylinder", 2 * np.pi, 0.006), ("cylinder", 3 * np.pi, 0.02), ("bar", 2 * np.pi, 0.013), ("bar", 3 * np.pi, 0.03),
     ("tet_bar", 2 * np.pi, 0.04)],
)  # fmt: skip
def test_recommended_follows_multi_turn_twists(shape, angle, bound):
    from lieshape.meshes.segmented import recommended

    V, F = getattr(shapes, shape)()
    path = recommended(V, shapes.twist(V, angle), F)
    diag = np.linalg.norm(V.max(0) - V.min(0))
    err = max(
        np.linalg.norm(path(t) - shapes.twist(V, t * angle), axis=1).max() for t in (0.25, 0.5, 0.75, -0.25, 1.25)
    )
    assert err / diag < bound
