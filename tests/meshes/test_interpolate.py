"""Meshes in M^n: encoding, reconstruction round trips, interpolation against analytic ground truth."""

from __future__ import annotations

import numpy as np
import pytest

from lieshape import shapes
from lieshape.elements import element_maps
from lieshape.groups.se3 import so3_exp
from lieshape.meshes import LeastSquaresReconstructor, PoissonReconstructor, encode_mesh, mesh_log
from lieshape.meshes.dual_graph import dual_graph
from lieshape.meshes.interpolate import MeshInterpolation, MeshMorph


def tube(length=4.0, radius=0.5, rings=24, sectors=16):
    """A closed tube along z (quads split in two, fan caps), vertices generated from z = 0 upward."""
    z = np.linspace(0, length, rings + 1)
    a = np.linspace(0, 2 * np.pi, sectors, endpoint=False)
    Z, A = np.meshgrid(z, a, indexing="ij")
    V = np.stack([radius * np.cos(A), radius * np.sin(A), Z], -1).reshape(-1, 3)
    idx = np.arange(len(V)).reshape(rings + 1, sectors)
    j = np.arange(sectors)
    a0, a1 = idx[:-1, j], idx[:-1, (j + 1) % sectors]
    b0, b1 = idx[1:, j], idx[1:, (j + 1) % sectors]
    side = np.concatenate([np.stack([a0, a1, b1], -1).reshape(-1, 3), np.stack([a0, b1, b0], -1).reshape(-1, 3)])
    c0, c1 = len(V), len(V) + 1
    V = np.vstack([V, [0, 0, 0], [0, 0, length]])
    caps = np.concatenate(
        [np.stack([np.full(sectors, c0), idx[0, (j + 1) % sectors], idx[0, j]], -1),
         np.stack([np.full(sectors, c1), idx[-1, j], idx[-1, (j + 1) % sectors]], -1)]
    )  # fmt: skip
    return V, np.concatenate([side, caps])


def twist(V, angle):
    z = V[:, 2]
    t = angle * (z - z.min()) / (z.max() - z.min())
    c, s = np.cos(t), np.sin(t)
    return np.stack([c * V[:, 0] - s * V[:, 1], s * V[:, 0] + c * V[:, 1], z], -1)


def diag(V):
    return np.linalg.norm(V.max(0) - V.min(0))


def random_tets(rng, n=60):
    """A small conforming tet mesh: a jittered grid of cubes, 5 tets each."""
    g = np.stack(np.meshgrid(*[np.arange(4.0)] * 3, indexing="ij"), -1).reshape(-1, 3)
    V = g + 0.15 * rng.uniform(-1, 1, g.shape)
    idx = np.arange(64).reshape(4, 4, 4)
    T = []
    for i in range(3):
        for j in range(3):
            for k in range(3):
                c = [idx[i + a, j + b, k + d] for a in (0, 1) for b in (0, 1) for d in (0, 1)]
                if (i + j + k) % 2 == 0:
                    T += [[c[0], c[1], c[2], c[4]], [c[3], c[2], c[1], c[7]], [c[5], c[4], c[7], c[1]],
                          [c[6], c[7], c[4], c[2]], [c[1], c[2], c[4], c[7]]]  # fmt: skip
                else:
                    T += [[c[1], c[0], c[3], c[5]], [c[2], c[3], c[0], c[6]], [c[4], c[5], c[6], c[0]],
                          [c[7], c[6], c[5], c[3]], [c[0], c[3], c[6], c[5]]]  # fmt: skip
    T = np.array(T)
    vol = np.einsum("ni,ni->n", np.cross(V[T[:, 1]] - V[T[:, 0]], V[T[:, 2]] - V[T[:, 0]]), V[T[:, 3]] - V[T[:, 0]])
    T[vol < 0] = T[vol < 0][:, [0, 2, 1, 3]]
    return V, T


@pytest.mark.parametrize("kind", ["tri", "tet"])
@pytest.mark.parametrize("name", ["poisson", "ls"])
def test_encode_then_reconstruct_round_trip(kind, name):
    V, F = tube() if kind == "tri" else random_tets(np.random.default_rng(0))
    e = encode_mesh(V, F)
    from lieshape.elements import decode

    corners = decode(e)
    rec = PoissonReconstructor(V, F) if name == "poisson" else LeastSquaresReconstructor(V, F)
    kwargs = {"linear": element_maps(e)[:, :3, :3]} if name == "ls" else {}
    assert np.abs(rec(corners, **kwargs) - V).max() <= 1e-10 * diag(V)


@pytest.mark.parametrize("method", ["lie", "lie-unwrap"])
@pytest.mark.parametrize("reconstruct", ["poisson", "ls"])
@pytest.mark.parametrize("scale", [1.0, 1.7])
def test_rigid_and_scaled_copies(method, reconstruct, scale):
    """Ends exact for both reconstructions. In-betweens of a rigid motion are rigid for both; with uniform scaling
    only Poisson keeps them similar copies: G_S scales each element about its first vertex, so the elements' own
    positions (which the least squares averages) disagree, while their linear parts (all Poisson uses) agree."""
    V, F = tube()
    R = so3_exp(np.array([0.3, -1.1, 0.7]))
    V1 = scale * V @ R.T + [1.0, 2.0, -3.0]
    mi = MeshInterpolation(V, V1, F, method=method, reconstruct=reconstruct)
    assert np.abs(mi(0.0) - V).max() <= 1e-10 * diag(V)
    assert np.abs(mi(1.0) - V1).max() <= 1e-10 * diag(V)
    mid = mi(0.5)
    e0 = np.linalg.norm(V[F[:, 1]] - V[F[:, 0]], axis=1)
    ratio = np.linalg.norm(mid[F[:, 1]] - mid[F[:, 0]], axis=1) / e0
    if reconstruct == "poisson" or scale == 1.0:
        assert np.allclose(ratio, np.sqrt(scale), rtol=1e-9)
    else:
        assert np.ptp(ratio) > 1e-3  # the least squares is not a similarity here


TIMES = (0.25, 0.5, 0.75, -0.25, 1.25)


def max_error(mi, V, deform, angle):
    """Max vertex error over the in-betweens and extrapolations, as a fraction of the bounding-box diagonal."""
    return max(np.linalg.norm(mi(t) - deform(V, t * angle), axis=1).max() for t in TIMES) / diag(V)


# Measured (lie-unwrap, Poisson): cylinder twist pi/2, pi, 1.5 pi: 0.01 %, 0.07 %, 0.24 %; bar twist: 0.10 %, 0.38 %,
# 0.91 %; cylinder bend pi/2, pi, 1.5 pi: 0.17 %, 1.14 %, 2.98 %; tet bar twist: 0.22 %, 0.91 %, 2.16 %; tet bar
# bend: 0.13 %, 0.37 %, 1.22 %. Bounds are those with a margin: a regression fails them.
CASES = [
    ("cylinder", "twist", np.pi / 2, 0.0005), ("cylinder", "twist", np.pi, 0.001),
    ("cylinder", "twist", 1.5 * np.pi, 0.004),
    ("bar", "twist", np.pi / 2, 0.002), ("bar", "twist", np.pi, 0.006), ("bar", "twist", 1.5 * np.pi, 0.012),
    ("cylinder", "bend", np.pi / 2, 0.003), ("cylinder", "bend", np.pi, 0.015), ("cylinder", "bend", 1.5 * np.pi, 0.04),
    ("tet_bar", "twist", np.pi / 2, 0.003), ("tet_bar", "twist", 1.5 * np.pi, 0.03),
    ("tet_bar", "bend", np.pi, 0.006), ("tet_bar", "bend", 1.5 * np.pi, 0.016),
]  # fmt: skip


@pytest.mark.parametrize("shape, kind, angle, bound", CASES)
def test_in_betweens_follow_the_analytic_deformation(shape, kind, angle, bound):
    V, F = getattr(shapes, shape)()
    deform = getattr(shapes, kind)
    mi = MeshInterpolation(V, deform(V, angle), F, method="lie-unwrap")
    assert max_error(mi, V, deform, angle) < bound


def test_least_stretch_ordering_beats_the_given_ordering_on_a_twist():
    V, F = shapes.cylinder()
    theta = 1.5 * np.pi
    V1 = shapes.twist(V, theta)
    best = max_error(MeshInterpolation(V, V1, F, method="lie-unwrap"), V, shapes.twist, theta)
    given = max_error(MeshInterpolation(V, V1, F, method="lie-unwrap", ordering="given"), V, shapes.twist, theta)
    assert best < 0.5 * given


def test_principal_log_goes_the_short_way_past_pi():
    """Control: without unwrapping, a 1.5 pi twist is interpolated the short way (large error)."""
    V, F = tube()
    theta = 1.5 * np.pi
    mi = MeshInterpolation(V, twist(V, theta), F, method="lie")
    assert np.linalg.norm(mi(0.5) - twist(V, 0.5 * theta), axis=1).max() / diag(V) > 0.1


def test_linear_blending_is_the_baseline():
    V, F = tube()
    V1 = twist(V, np.pi / 2)
    mi = MeshInterpolation(V, V1, F, method="linear")
    np.testing.assert_allclose(mi(0.5), 0.5 * (V + V1))


def test_morph_with_weights_reaches_each_target():
    V, F = tube()
    A = twist(V, np.pi / 3)
    B = V * [1.0, 1.0, 1.5]
    for w, target in (([1.0, 0.0], A), ([0.0, 1.0], B)):
        assert np.abs(MeshMorph(V, [A, B], F, w)(1.0) - target).max() <= 1e-9 * diag(V)


def test_mesh_log_is_zero_for_identical_meshes_and_dual_graph_is_symmetric():
    V, F = tube()
    assert np.abs(mesh_log(V, V, F).D).max() < 1e-12
    A = dual_graph(F)
    assert (A != A.T).nnz == 0
    assert np.all(np.asarray(A.sum(axis=1)).ravel() == 3)  # closed surface: 3 neighbours per triangle


@pytest.mark.parametrize("name", ["poisson", "ls"])
def test_reconstructions_honour_hard_vertex_constraints(name):
    V, F = shapes.cylinder(rings=10, sectors=12)
    tangent = mesh_log(V, shapes.twist(V, np.pi / 2), F)
    fixed = np.flatnonzero(V[:, 2] < 1e-9)
    wanted = V[fixed] + [0.1, -0.2, 0.05]
    from lieshape.elements import decode

    elements = tangent.at(0.5)
    rec = PoissonReconstructor(V, F, fixed) if name == "poisson" else LeastSquaresReconstructor(V, F, fixed)
    kwargs = {"linear": element_maps(elements)[:, :3, :3]} if name == "ls" else {}
    X = rec(decode(elements), wanted, **kwargs)
    np.testing.assert_array_equal(X[fixed], wanted)
    free = np.setdiff1d(np.arange(len(V)), fixed)
    assert np.isfinite(X[free]).all() and np.abs(X[free] - V[free]).max() > 1e-3


# ---- extreme t and weights (issue 15): finite where representable, else one clear error, never NaN ------------------

EXTREME_T = (1000.0, 1e4, 1e6, -1000.0, 1e308)


@pytest.fixture(scope="module")
def stretched_pair():
    """A bar bent, twisted and stretched unevenly: shear diagonals and scales that grow apart with t."""
    V, F = shapes.bar(segments=(8, 2, 2))
    V1 = shapes.twist(V * np.array([1.0, 1.3, 0.7]), 1.2)
    return V, V1, F


@pytest.mark.parametrize("method", ["lie", "lie-unwrap", "lie-bodies", "lie-winding", "lie-segmented", "linear"])
def test_every_method_finite_or_unrepresentable_at_extreme_t(stretched_pair, method):
    from lieshape.errors import NonFiniteError, UnrepresentableError
    from lieshape.meshes.methods import interpolation

    V0, V1, F = stretched_pair
    path = interpolation(V0, V1, F, method=method)
    for t in (np.nan, np.inf, -np.inf):
        with pytest.raises(NonFiniteError):
            path(t)
    for t in EXTREME_T:
        try:
            X = path(t)
        except UnrepresentableError as exc:
            assert "not representable" in str(exc)
            continue
        assert np.isfinite(X).all(), (method, t)
    with pytest.raises(UnrepresentableError):  # t = 1e308 overflows every path but the rigid one
        path(1e308)


def test_lie_finite_at_t_1000_matches_fast_and_reference_paths(stretched_pair):
    """t = 1000 on a pair whose exact path is representable there (the old A^t s^t product gave NaN / a numba
    ZeroDivisionError): the fused frames and the numpy reference (shear and scale separately, in long double
    range) agree."""
    V0, V1, F = stretched_pair
    V1 = V0 + 0.002 * np.sin(3.0 * V0)  # small shears: at t = 1000 sizes e^(+-a few)
    interp = MeshInterpolation(V0, V1, F, method="lie")
    X = interp(1000.0)
    assert np.isfinite(X).all()
    from lieshape.meshes.base import reconstruct_at

    ref = reconstruct_at(interp.tangent, interp.reconstructor, 1000.0, interp.canonical, interp.weights)
    size = float(np.linalg.norm(np.ptp(ref, axis=0)))
    assert float(np.abs(X - ref).max()) <= 1e-9 * size


def test_rigid_pair_finite_and_exact_at_t_1e6():
    """A rigid motion is representable for any t: the screw path exp(t xi) applied to V0."""
    from lieshape.groups import SE3

    V0, F = shapes.bar(segments=(6, 2, 2))
    xi = np.array([0.0, 0.0, 0.3, 0.1, -0.2, 0.05])
    g = SE3.exp(xi)
    V1 = V0 @ g[:3, :3].T + g[:3, 3]
    interp = MeshInterpolation(V0, V1, F, method="lie")
    for t in (1e3, 1e6):
        gt = SE3.exp(t * xi)
        want = V0 @ gt[:3, :3].T + gt[:3, 3]
        got = interp(t)
        assert float(np.abs(got - want).max()) <= 1e-12 * t * 10, t


def test_morph_weights_checked():
    from lieshape.errors import NonFiniteError, UnrepresentableError

    V0, F = shapes.bar(segments=(6, 2, 2))
    V1 = shapes.twist(V0, 0.8)
    for w in (np.nan, np.inf):
        with pytest.raises(NonFiniteError):
            MeshMorph(V0, [V1], F, [w])
    with pytest.raises(UnrepresentableError):
        MeshMorph(V0, [V1, V1], F, [1e308, 1e308])(1.0)
    # a twist is nearly rigid per element: weight 1000 turns it far, with sizes that stay representable
    assert np.isfinite(MeshMorph(V0, [V1], F, [1000.0])(1.0)).all()
