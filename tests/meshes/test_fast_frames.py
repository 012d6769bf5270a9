"""The fused frame kernel of ``lieshape.meshes.fast_frames`` agrees with the numpy reference.

``corners_at(base, D, t)`` against ``decode(MeshTangent(group, base, D).at(t))``, and ``FastFrames`` against
``MeshInterpolation.__call__``, for triangle and tet meshes. Agreement is max |fast - reference| over all corners
(vertices), divided by the mesh size (the diagonal of the reference's bounding box), below 1e-12. Inputs: random
element soups, real meshes under twists and bends, and tangents on every threshold of the exp closed forms (the
adversarial values of ``tests/affine/test_fast.py``: rotation angles at, near and across 0, 1 and pi; shear
log-diagonals equal to each other and to 0, or nearly so; large shear).
"""

from __future__ import annotations

import numpy as np
import pytest

from lieshape import shapes
from lieshape.elements import Canonical, decode, encode, group_of
from lieshape.errors import LieshapeError
from lieshape.groups import Element
from lieshape.groups.se3 import so3_exp
from lieshape.linalg.long_double import LD, expm_long_double
from lieshape.meshes import MeshTangent, PoissonReconstructor, mesh_log
from lieshape.meshes import fast_frames as ff
from lieshape.meshes.base import reconstruct_at
from lieshape.meshes.interpolate import MeshInterpolation

TOL = 1e-12
TIMES = np.array([-1.5, -0.25, 0.0, 1e-7, 0.3, 0.5, 0.999, 1.0, 1.7, 3.0])
POW2_TIMES = (0.5, 1.0, 2.0, -1.0)  # t * (x / t) == x exactly: the tangent at t lands on the chosen values


def _size(X: np.ndarray) -> float:
    P = X.reshape(-1, 3)
    return float(np.linalg.norm(P.max(axis=0) - P.min(axis=0)))


def _deviation(fast_out: np.ndarray, ref: np.ndarray) -> float:
    """max |fast - ref| / mesh size."""
    assert fast_out.shape == ref.shape
    assert np.isfinite(fast_out).all()
    return float(np.abs(fast_out - ref).max() / _size(ref))


def _reference(base, D, t, canonical=None):
    return decode(MeshTangent(group_of(base.A.shape[-1] + 1), base, D).at(t), canonical)


def _unit(rng, n):
    u = rng.normal(size=(n, 3))
    return u / np.linalg.norm(u, axis=-1, keepdims=True)


def _soup(rng, n: int, k: int) -> np.ndarray:
    """n random elements (n, k, 3): triangles, or tets with positive volume."""
    X = rng.normal(size=(n, k, 3)) + 5.0 * rng.normal(size=(n, 1, 3))
    if k == 4:
        e = X[:, 1:] - X[:, :1]
        neg = np.einsum("ni,ni->n", np.cross(e[:, 0], e[:, 1]), e[:, 2]) < 0
        X[neg] = X[neg][:, [0, 2, 1, 3]]
    return X


def _random_base(rng, n: int, k: int) -> Element:
    return encode(_soup(rng, n, k))


def _random_tangent(rng, n: int, k: int) -> np.ndarray:
    """Rotation angles uniform in [0, 1.2 pi], translation ~ N(0, 2^2), shear ~ N(0, 0.7^2), log-scale ~ N(0, 0.5^2)."""
    dim = 9 if k == 3 else 12
    D = np.empty((n, dim))
    D[:, :3] = _unit(rng, n) * rng.uniform(0.0, 1.2 * np.pi, size=(n, 1))
    D[:, 3:6] = 2.0 * rng.normal(size=(n, 3))
    D[:, 6:-1] = 0.7 * rng.normal(size=(n, dim - 7))
    D[:, -1] = 0.5 * rng.normal(size=n)
    return D


# ---- adversarial tangents (the values of tests/affine/test_fast.py, as exp arguments) -------------------------------

ANGLES = (0.0, 1e-12, 1e-8, 1e-4, 0.1, 1.0 - 1e-12, 1.0, 1.0 + 1e-12, np.pi - 1e-6, np.pi - 1e-9, np.pi, 4.0)
_GAPS = (1e-14, 1e-10, 1e-6, 1e-3, 2e-3)


def _adversarial_log_diagonals() -> list[tuple[float, float]]:
    """Pairs (x2, x5) of shear log-diagonals: equal to each other, to 0, or nearly so (test_fast's diagonals)."""
    diags = [(1.7, 1.7), (0.6, 0.6), (1.0, 1.0), (np.e, np.e), (2.0, 1.0 / 3.0), (1.0, 0.1)]
    for gap in _GAPS:
        diags += [(1.7 + gap, 1.7), (1.0 + gap, 1.0), (1.0, 1.0 - gap), (1.0 + gap, 1.0 + 2 * gap)]
        diags += [(1.0 + gap, 1.0 - gap), (1.0 + gap, 1.3)]
    out = [(float(np.log(a)), float(np.log(b))) for a, b in diags]
    for g in _GAPS:
        out += [(g, 0.0), (0.0, g), (g, g), (-g, g), (0.3, 0.3 + g)]
    out += [(0.03, 0.0), (0.0299, 0.0), (0.031, 0.0)]  # around the second divided difference's series spread
    return out


def _adversarial_tangents(rng, k: int) -> np.ndarray:
    """Every threshold angle (random axes, random or zero v) with every adversarial shear, off-diagonals random,
    zero or large (100)."""
    diags = _adversarial_log_diagonals()
    rows = []
    for angle in ANGLES:
        for j, (x2, x5) in enumerate(diags):
            w = _unit(rng, 1)[0] * angle
            v = rng.normal(size=3) if j % 3 else np.zeros(3)
            off = (rng.normal(size=3), np.zeros(3), np.array([100.0, -100.0, 100.0]))[j % 3]
            if k == 3:
                rows.append(np.concatenate([w, v, [off[0], x2], [rng.normal() * (j % 2)]]))
            else:
                rows.append(np.concatenate([w, v, [off[0], x2, off[1], off[2], x5], [rng.normal() * (j % 2)]]))
    for angle in ANGLES:  # axis exactly along a coordinate axis, and pure rotations
        for axis in np.eye(3):
            shear = [0.0, 0.0] if k == 3 else [0.0] * 5
            rows.append(np.concatenate([axis * angle, np.zeros(3), shear, [0.0]]))
    return np.array(rows)


def _adversarial_elements(rng, k: int) -> Element:
    """Elements whose log is adversarial: rotations at and near 0 and pi, shears with equal diagonals."""
    angles = np.array([0.0, 1e-12, 1e-8, 1e-4, 0.1, 1.0, np.pi - 1e-6, np.pi - 1e-9, np.pi])
    p = k - 1
    shears = []
    for a2, a5 in [(1.0, 1.0), (1.7, 1.7), (1.0 + 1e-10, 1.0), (1.0 + 1e-3, 1.0 - 1e-3), (0.6, 0.6 + 1e-6)]:
        for off in (0.0, 1.0, 100.0):
            A = np.eye(p)
            A[1, 1] = a2
            A[0, 1] = off
            if p == 3:
                A[2, 2], A[0, 2], A[1, 2] = a5, -0.5 * off, off
            shears.append(A)
    n = len(angles) * len(shears)
    E = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
    E[:, :3, :3] = so3_exp(_unit(rng, n) * np.repeat(angles, len(shears))[:, None])
    E[:, :3, 3] = rng.normal(size=(n, 3))
    A = np.tile(np.stack(shears), (len(angles), 1, 1))
    return Element(E, A, np.exp(rng.normal(size=n)))


# ---- corners_at -----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("k", [3, 4])
@pytest.mark.parametrize("seed", [0, 1])
def test_random_soup(k, seed):
    rng = np.random.default_rng(seed)
    base, D = _random_base(rng, 3000, k), _random_tangent(rng, 3000, k)
    for t in TIMES:
        assert _deviation(ff.corners_at(base, D, t), _reference(base, D, t)) < TOL


@pytest.mark.parametrize("k", [3, 4])
def test_random_pose_pairs(k):
    """D = log(p^-1 q) of two random poses of the same elements, as mesh_log forms it."""
    rng = np.random.default_rng(10 + k)
    X0 = _soup(rng, 2000, k)
    X1 = X0 @ so3_exp(_unit(rng, 1) * 2.0)[0].T + 0.3 * rng.normal(size=X0.shape)
    G = group_of(k)
    base, q = encode(X0), encode(_soup_fix(X1, k))
    D = G.between(base, q)
    for t in TIMES:
        assert _deviation(ff.corners_at(base, D, t), _reference(base, D, t)) < TOL


def _soup_fix(X: np.ndarray, k: int) -> np.ndarray:
    if k == 4:  # keep every tet positively oriented after the noise
        e = X[:, 1:] - X[:, :1]
        neg = np.einsum("ni,ni->n", np.cross(e[:, 0], e[:, 1]), e[:, 2]) < 0
        X = X.copy()
        X[neg] = X[neg][:, [0, 2, 1, 3]]
    return X


@pytest.mark.parametrize("k", [3, 4])
def test_adversarial_tangents(k):
    rng = np.random.default_rng(20 + k)
    x = _adversarial_tangents(rng, k)
    base = _random_base(rng, len(x), k)
    for t in POW2_TIMES:
        D = x / t
        assert _deviation(ff.corners_at(base, D, t), _reference(base, D, t)) < TOL


@pytest.mark.parametrize("k", [3, 4])
def test_adversarial_logs(k):
    """Tangents that are logs of adversarial elements (identity base, then a random base)."""
    rng = np.random.default_rng(30 + k)
    G = group_of(k)
    q = _adversarial_elements(rng, k)
    D = G.log(q)
    identity = G.identity((len(q.s),))
    for base in (identity, _random_base(rng, len(q.s), k)):
        for t in TIMES:
            assert _deviation(ff.corners_at(base, D, t), _reference(base, D, t)) < TOL


@pytest.mark.parametrize("kind", ["tri", "tet"])
def test_meshes_under_twist(kind):
    V, F = shapes.bar() if kind == "tri" else shapes.tet_bar()
    for angle in (0.5, np.pi, 3 * np.pi):
        tangent = mesh_log(V, shapes.bend(shapes.twist(V, angle), 1.0), F)
        for t in TIMES:
            assert _deviation(ff.tangent_corners(tangent, t), tangent.corners(t)) < TOL


@pytest.mark.parametrize("k", [3, 4])
def test_other_canonical(k):
    rng = np.random.default_rng(40 + k)
    canon = Canonical.from_vertices(_soup(rng, 1, k)[0])
    X0, X1 = _soup(rng, 500, k), _soup(rng, 500, k)
    base = encode(X0, canon)
    D = group_of(k).between(base, encode(X1, canon))
    for t in (0.0, 0.5, 1.0, 2.0):
        ref = _reference(base, D, t, canon)
        assert _deviation(ff.corners_at(base, D, t, canon), ref) < TOL
        assert _deviation(ff.corners_at(base, D, t, canon.C), ref) < TOL
    assert _deviation(ff.corners_at(base, D, 0.0, canon), X0) < 1e-12
    assert _deviation(ff.corners_at(base, D, 1.0, canon), X1) < 1e-10


def test_out_argument_and_errors():
    rng = np.random.default_rng(50)
    base, D = _random_base(rng, 10, 3), _random_tangent(rng, 10, 3)
    out = np.empty((10, 3, 3))
    assert ff.corners_at(base, D, 0.5, out=out) is out
    with pytest.raises(LieshapeError):
        ff.corners_at(base, D[:, :8], 0.5)
    with pytest.raises(LieshapeError):
        ff.corners_at(base, D, 0.5, canonical_C=np.eye(3))
    with pytest.raises(LieshapeError):
        ff.corners_at(base, D, 0.5, out=np.empty((10, 3, 3), dtype=np.float32))


# ---- FastFrames: the whole per-frame pipeline -------------------------------------------------------------------


def _two_components(V, F):
    """Two disjoint copies of a mesh (the second shifted): two free components to place."""
    return np.vstack([V, V + [0.0, 3.0, 0.0]]), np.vstack([F, F + len(V)])


@pytest.mark.parametrize("kind", ["tri", "tet"])
@pytest.mark.parametrize("method", ["lie", "lie-unwrap"])
def test_fast_frames_match_interpolation(kind, method):
    V, F = shapes.bar(segments=(20, 4, 4)) if kind == "tri" else shapes.tet_bar(segments=(10, 2, 2))
    V, F = _two_components(V, F)
    V1 = shapes.bend(shapes.twist(V, 2.5), 1.2)
    interp = MeshInterpolation(V, V1, F, method=method)
    frames = ff.FastFrames.of(interp)
    assert frames.fast
    for t in (0.0, 0.25, 0.5, 1.0, 1.6, -0.4):
        assert _deviation(frames(t), interp(t)) < TOL
    assert _deviation(frames.corners(0.5), interp.tangent.corners(0.5)) < TOL


@pytest.mark.parametrize("kind", ["tri", "tet"])
def test_fast_frames_give_the_same_bits_at_any_thread_count(kind):
    from _threads import same_bits_at_1_and_more_threads

    V, F = shapes.bar(segments=(40, 5, 5)) if kind == "tri" else shapes.tet_bar(segments=(12, 3, 3))
    V, F = _two_components(V, F)
    frames = ff.FastFrames.of(MeshInterpolation(V, shapes.bend(shapes.twist(V, 2.5), 1.2), F))
    same_bits_at_1_and_more_threads(lambda: (frames(0.4), frames.corners(0.7)))


def test_fast_frames_zero_weights_fallback():
    """Elements turning so far that their placement weight underflows to 0 in one component: the quirk of
    PoissonReconstructor.__call__ (fall back to all corners with weight 1) is reproduced."""
    V, F = shapes.bar(segments=(10, 3, 3))
    V2, F2 = _two_components(V, F)
    tangent = mesh_log(V2, shapes.twist(V2, 1.0), F2)
    rec = PoissonReconstructor(V2, F2)
    weights = np.ones(len(F2))
    weights[: len(F)] = 0.0  # first component: no corner may place it
    frames = ff.FastFrames(tangent, rec, None, weights)
    for t in (0.3, 1.0):
        assert _deviation(frames(t), reconstruct_at(tangent, rec, t, None, weights)) < TOL


def test_fast_frames_reference_paths():
    """Constrained or least-squares reconstruction goes through reconstruct_at; linear has no tangent."""
    V, F = shapes.bar(segments=(10, 3, 3))
    V1 = shapes.twist(V, 1.0)
    tangent = mesh_log(V, V1, F)
    rec = PoissonReconstructor(V, F, constrained=[0, 1])
    frames = ff.FastFrames(tangent, rec)
    assert not frames.fast
    with pytest.raises(LieshapeError):
        frames(0.5)  # the reference asks for the constrained values too
    ls = MeshInterpolation(V, V1, F, reconstruct="ls")
    np.testing.assert_array_equal(ff.FastFrames.of(ls)(0.5), ls(0.5))
    with pytest.raises(LieshapeError):
        ff.FastFrames.of(MeshInterpolation(V, V1, F, method="linear"))


# ---- extreme t: the scaled shear as one exponential (issue 15) -------------------------------------------------------


def _edges_reference(base: Element, D: np.ndarray, t: float, C: np.ndarray) -> np.ndarray:
    """Element edges (m, k-1, 3) of exp_base(t D) for tangents without rotation or translation: R_b^T V_m with
    V_m = exp(-t (X + sigma I)) (A s)_b^-1 C in long double."""
    E, A, s = base
    p = A.shape[-1]
    Z = np.zeros((len(s), p, p))
    iu = [(0, 1), (1, 1)] if p == 2 else [(0, 1), (1, 1), (0, 2), (1, 2), (2, 2)]
    for j, (r, c) in enumerate(iu):
        Z[:, r, c] = D[:, 6 + j]
    Z += D[:, -1, None, None] * np.eye(p)
    W = expm_long_double(-LD(t) * Z.astype(LD))
    from lieshape.groups.triangular_functions import upper_inverse

    B = upper_inverse(A * s[:, None, None]).astype(LD) @ C.astype(LD)
    Vm = W @ B  # (m, p, p): column j is edge j in the element's frame
    return np.einsum("mrx,mrj->mjx", E[:, :p, :3].astype(LD), Vm)  # edge j = R[:p]^T V_m[:, j]


def _stretch_tangents(rng, m: int, k: int, scale: float) -> np.ndarray:
    D = np.zeros((m, 9 if k == 3 else 12))
    D[:, 6:] = scale * rng.normal(size=(m, D.shape[1] - 6))
    return D


@pytest.mark.parametrize("k", [3, 4])
def test_extreme_t_finite_where_representable_else_error(k):
    """Per element at t up to 1e4: finite corners within ~t |D| eps of a long-double reference wherever the exact
    edges are below 1e300, UnrepresentableError where they overflow; never NaN."""
    from lieshape.errors import UnrepresentableError

    rng = np.random.default_rng(7)
    base = _random_base(rng, 60, k)
    D = _stretch_tangents(rng, 60, k, 0.3)
    # shear diagonals cancelled by the scale: A^t overflows while s^t underflows (the old product gave NaN)
    D[:10, 6:] = 0.0
    D[:10, 7] = -np.log(4.0)
    D[:10, -1] = np.log(4.0)
    if k == 4:
        D[:10, 10] = -np.log(4.0)
    C = ff._canonical_C(None, k)
    counts = {"finite": 0, "error": 0}
    for t in (100.0, 300.0, -300.0, 1000.0, -1000.0, 1e4):
        ref = _edges_reference(base, D, t, C)
        for i in range(len(D)):
            one = base.take(np.array([i]))
            representable = float(np.abs(ref[i]).max()) < 1e300
            if not representable:
                with pytest.raises(UnrepresentableError):
                    ff.corners_at(one, D[i : i + 1], t)
                counts["error"] += 1
                continue
            got = ff.corners_at(one, D[i : i + 1], t)[0]
            want = got[0] + ref[i].astype(float)  # the first corner is the base's (no rigid motion)
            size = max(float(np.abs(ref[i]).max()), float(np.abs(got[0]).max()))
            tol = 1e-14 * max(1.0, abs(t) * float(np.abs(D[i]).max())) * size
            assert float(np.abs(got[1:] - want).max()) <= tol, (t, i)
            counts["finite"] += 1
    assert counts["finite"] > 100 and counts["error"] > 20  # both sides of the boundary were visited
    # the cancelled elements stay finite at every t above: their shear and scale growth cancel exactly
    assert np.isfinite(ff.corners_at(base.take(np.arange(10)), D[:10], 1e4)).all()


def test_corners_at_refuses_nonfinite_t():
    from lieshape.errors import NonFiniteError

    rng = np.random.default_rng(0)
    base = _random_base(rng, 3, 3)
    for t in (np.nan, np.inf, -np.inf):
        with pytest.raises(NonFiniteError):
            ff.corners_at(base, np.zeros((3, 9)), t)
