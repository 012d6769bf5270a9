"""Elements <-> points of M: encode / decode, element maps, decompose_affine / compose_affine, degenerate input,
non-default canonical elements (thesis sec. 2.3, 2.5.1, eq. 2.7, Theorem 2.3.1)."""

from __future__ import annotations

import re

import numpy as np
import pytest

from lieshape.elements import (
    TET_CANONICAL,
    TRIANGLE_CANONICAL,
    Canonical,
    check_affine,
    compose_affine,
    decode,
    decompose_affine,
    element_maps,
    encode,
    group_of,
    triangle_fourth_vertex,
)
from lieshape.errors import DegenerateElementError, LieshapeError
from lieshape.groups import TET, TRIANGLE, Element

EPS = np.finfo(float).eps


# --------------------------------------------------------------------------------------------------------------
# Random elements
# --------------------------------------------------------------------------------------------------------------
def signed_volume(V):
    return np.einsum("ni,ni->n", np.cross(V[:, 1] - V[:, 0], V[:, 2] - V[:, 0]), V[:, 3] - V[:, 0])


def longest_edge(V):
    k = V.shape[1]
    pairs = [(i, j) for i in range(k) for j in range(i + 1, k)]
    return np.max([np.linalg.norm(V[:, j] - V[:, i], axis=-1) for i, j in pairs], axis=0)


def quality(V):
    """|6 volume| / longest edge^3 (tets) or |2 area| / longest edge^2 (triangles)."""
    if V.shape[1] == 4:
        return np.abs(signed_volume(V)) / longest_edge(V) ** 3
    return np.linalg.norm(np.cross(V[:, 1] - V[:, 0], V[:, 2] - V[:, 0]), axis=-1) / longest_edge(V) ** 2


def random_tets(rng, n, min_quality=1e-2, spread=3.0):
    """Positively oriented tets of sizes 1e-3 .. 1e3, placed up to ``spread`` sizes from the origin."""
    V = rng.normal(size=(n, 4, 3))
    neg = signed_volume(V) < 0
    V[neg] = V[neg][:, [0, 2, 1, 3]]
    V = V[quality(V) > min_quality]
    scale = 10.0 ** rng.uniform(-3, 3, len(V))
    return V * scale[:, None, None] + spread * rng.normal(size=(len(V), 1, 3)) * scale[:, None, None]


def random_triangles(rng, n, min_quality=1e-2, spread=3.0):
    V = rng.normal(size=(n, 3, 3))
    V = V[quality(V) > min_quality]
    scale = 10.0 ** rng.uniform(-3, 3, len(V))
    return V * scale[:, None, None] + spread * rng.normal(size=(len(V), 1, 3)) * scale[:, None, None]


def random_maps(rng, n, max_log_cond=3.0):
    """Orientation-preserving affine maps (n, 4, 4) with condition numbers up to 10^max_log_cond."""
    Q1 = np.linalg.qr(rng.normal(size=(n, 3, 3)))[0]
    Q2 = np.linalg.qr(rng.normal(size=(n, 3, 3)))[0]
    sv = 10.0 ** rng.uniform(-max_log_cond / 2, max_log_cond / 2, (n, 3))
    L = Q1 @ (sv[:, :, None] * Q2)
    L[np.linalg.det(L) < 0] *= -1
    T = np.zeros((n, 4, 4))
    T[:, :3, :3] = L
    T[:, :3, 3] = rng.normal(size=(n, 3)) * 10
    T[:, 3, 3] = 1
    return T


def apply(T, V):
    """Affine maps (n, 4, 4) applied to points (n, k, 3)."""
    return np.einsum("nij,nkj->nki", T[:, :3, :3], V) + T[:, None, :3, 3]


def assert_valid_element(e: Element, m: int, orth_tol=1e-14):
    E, A, s = e
    R = E[:, :3, :3]
    assert np.isfinite(E).all() and np.isfinite(A).all() and np.isfinite(s).all()
    orth = np.abs(R @ np.swapaxes(R, -1, -2) - np.eye(3)).max(axis=(1, 2))
    assert (orth <= np.ravel(orth_tol)).all(), orth.max()
    assert (np.abs(np.linalg.det(R) - 1) <= 3 * np.ravel(orth_tol)).all()
    np.testing.assert_array_equal(E[:, 3], np.broadcast_to([0, 0, 0, 1.0], (len(E), 4)))
    assert A.shape[1:] == (m, m)
    np.testing.assert_array_equal(A[:, 0, 0], 1.0)
    np.testing.assert_array_equal(np.tril(A, -1), 0.0)
    assert (np.diagonal(A, axis1=1, axis2=2) > 0).all()
    assert (s > 0).all()


# --------------------------------------------------------------------------------------------------------------
# encode / decode
# --------------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("seed", [0, 1])
def test_encode_decode_roundtrip_tets(seed):
    V = random_tets(np.random.default_rng(seed), 2000)
    e = encode(V)
    assert_valid_element(e, 3)
    W = decode(e)
    assert W.shape == V.shape
    err = np.abs(W - V).max(axis=(1, 2)) / longest_edge(V)
    assert err.max() <= 1e-12


@pytest.mark.parametrize("seed", [0, 1])
def test_encode_decode_roundtrip_triangles(seed):
    V = random_triangles(np.random.default_rng(seed), 2000)
    e = encode(V)
    assert_valid_element(e, 2)
    W = decode(e)
    assert W.shape == V.shape
    assert (np.abs(W - V).max(axis=(1, 2)) / longest_edge(V)).max() <= 1e-12


def test_encode_decode_thin_elements_stay_finite_and_accurate():
    """Slivers down to quality 1e-9 (well above the degeneracy threshold 1e-12): finite, error ~ eps / quality."""
    rng = np.random.default_rng(5)
    base = np.array([[0.0, 0, 0], [1, 0, 0], [0.3, 1, 0], [0.4, 0.3, 1]])
    for h in [1e-3, 1e-6, 1e-9]:
        V = np.repeat(base[None], 50, axis=0).copy()
        V[:, 3, 2] = h  # flatten the tet
        V += rng.normal(size=(50, 4, 3)) * 1e-3 * h  # stay positively oriented
        R = np.linalg.qr(rng.normal(size=(50, 3, 3)))[0]
        R[np.linalg.det(R) < 0] *= -1
        V = np.einsum("nij,nkj->nki", R, V) + rng.normal(size=(50, 1, 3))
        e = encode(V)
        assert_valid_element(e, 3)
        err = np.abs(decode(e) - V).max(axis=(1, 2)) / longest_edge(V)
        assert err.max() <= 100 * EPS / quality(V).min()


def test_encode_known_values():
    """Eq. A.1-A.2 on a hand-computed tet: canonical tet itself -> identity; doubled -> s = 1/2; a sheared one."""
    e = encode(TET_CANONICAL.vertices[None])
    np.testing.assert_allclose(e.E[0], np.eye(4), atol=1e-15)
    np.testing.assert_allclose(e.A[0], np.eye(3), atol=1e-15)
    assert e.s[0] == pytest.approx(1.0, abs=1e-15)
    e = encode(2 * TET_CANONICAL.vertices[None] + [1.0, -2.0, 3.0])
    np.testing.assert_allclose(e.A[0], np.eye(3), atol=1e-15)
    assert e.s[0] == pytest.approx(0.5, rel=1e-15)
    # aligned tet (0, v1, v2, v3) with v1 = (2, 0, 0), w2 = (w2x, w2y) = (0.25, 0.5), w3 = (0.5, 0.25, 0.75) after
    # scaling by s = 1/2: eq. A.1-A.2 give the shear.
    V = np.array([[[0.0, 0, 0], [2, 0, 0], [0.5, 1.0, 0], [1.0, 0.5, 1.5]]])
    e = encode(V)
    w2x, w2y, w3x, w3y, w3z = 0.25, 0.5, 0.5, 0.25, 0.75
    a1 = (1 - w2x) / w2y
    a2 = 1 / w2y
    a3 = -((1 - w2x) * w3y + w3x * w2y) / (w2y * w3z)
    a4 = -w3y / (w2y * w3z)
    a5 = 1 / w3z
    np.testing.assert_allclose(e.A[0], [[1, a1, a3], [0, a2, a4], [0, 0, a5]], rtol=1e-15, atol=1e-15)
    assert e.s[0] == pytest.approx(0.5, rel=1e-15)
    np.testing.assert_allclose(e.E[0], np.eye(4), atol=1e-15)


def test_encode_shapes_and_group_of():
    rng = np.random.default_rng(3)
    assert group_of(4) is TET and group_of(3) is TRIANGLE
    e = encode(random_tets(rng, 10)[:5])
    assert e.E.shape == (5, 4, 4) and e.A.shape == (5, 3, 3) and e.s.shape == (5,)
    e = encode(random_triangles(rng, 10)[:5])
    assert e.E.shape == (5, 4, 4) and e.A.shape == (5, 2, 2) and e.s.shape == (5,)
    with pytest.raises(LieshapeError):
        encode(np.zeros((4, 3)))
    with pytest.raises(LieshapeError):
        encode(np.zeros((2, 5, 3)))
    with pytest.raises(LieshapeError):
        encode(random_tets(rng, 10)[:2], canonical=TRIANGLE_CANONICAL)


def test_decode_of_group_elements_gives_positive_elements():
    """Every point of M decodes to a positively oriented tet whose encoding is that point (bijection)."""
    rng = np.random.default_rng(4)
    x = rng.normal(size=(500, 12))
    x[:, 6:11] *= 2.0  # shear diagonals up to e^+-6: badly shaped tets
    e = TET.exp(x)
    V = decode(e)
    assert np.isfinite(V).all()
    assert (signed_volume(V) > 0).all()
    f = encode(V)
    for a, b in zip(f, e, strict=True):
        scale = np.abs(b).reshape(len(b), -1).max(axis=1).reshape((-1,) + (1,) * (b.ndim - 1))
        assert (np.abs(a - b) / scale).max() <= 1e-12


# --------------------------------------------------------------------------------------------------------------
# element maps
# --------------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", ["tet", "triangle"])
def test_element_maps_send_elements_onto_canonical(kind):
    rng = np.random.default_rng(6)
    V = random_tets(rng, 2000) if kind == "tet" else random_triangles(rng, 2000)
    canonical = TET_CANONICAL if kind == "tet" else TRIANGLE_CANONICAL
    T = element_maps(encode(V))
    assert T.shape == (len(V), 4, 4)
    np.testing.assert_array_equal(T[:, 3], np.broadcast_to([0, 0, 0, 1.0], (len(V), 4)))
    assert (np.linalg.det(T[:, :3, :3]) > 0).all()
    img = apply(T, V)
    # error ~ eps * |T| * |V|: the map scales by 1 / size and the element sits a few sizes from the origin
    assert np.abs(img - canonical.vertices).max() <= 1e-12 * 10
    if kind == "triangle":
        # the implied fourth vertex u0 + unit normal goes to +z (scaled by s): orientation is kept
        W = triangle_fourth_vertex(V)
        e = encode(V)
        np.testing.assert_allclose(apply(T, W[:, 3:])[:, 0], np.stack([0 * e.s, 0 * e.s, e.s], -1), atol=1e-12 * 10)


# --------------------------------------------------------------------------------------------------------------
# decompose_affine / compose_affine
# --------------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("seed", [0, 1])
def test_decompose_compose_roundtrip(seed):
    T = random_maps(np.random.default_rng(seed), 3000)
    e = decompose_affine(T)
    # Gram-Schmidt keeps R orthonormal to ~eps cond(L) (a Householder RQ would give ~eps)
    assert_valid_element(e, 3, orth_tol=10 * EPS * np.linalg.cond(T[:, :3, :3])[:, None, None])
    back = compose_affine(e)
    err = np.linalg.norm(back - T, axis=(1, 2)) / np.linalg.norm(T, axis=(1, 2))
    assert err.max() <= 1e-12
    assert err[np.linalg.cond(T[:, :3, :3]) < 10].max() <= 1e-14


def test_decompose_is_unique_rq():
    """Any E, A, s (from exp of random tangents) is recovered from T = A S E: the decomposition is unique."""
    rng = np.random.default_rng(8)
    x = rng.normal(size=(3000, 12))
    x[:, 6:11] *= 0.7
    e = TET.exp(x)
    f = decompose_affine(compose_affine(e))
    cond = np.linalg.cond(compose_affine(e)[:, :3, :3])
    tol = 20 * EPS * cond**2  # RQ of a matrix with condition number cond
    np.testing.assert_array_less(np.abs(f.E - e.E).max(axis=(1, 2)) / (1 + np.abs(e.E).max(axis=(1, 2))), tol)
    np.testing.assert_array_less(np.linalg.norm(f.A - e.A, axis=(1, 2)) / np.linalg.norm(e.A, axis=(1, 2)), tol)
    np.testing.assert_array_less(np.abs(f.s / e.s - 1), tol)


@pytest.mark.parametrize("seed", [0, 1])
def test_decomposition_of_element_map_reproduces_encoding(seed):
    """decompose_affine(element_maps(encode(V))) = encode(V) (default canonical: element map = A S E)."""
    V = random_tets(np.random.default_rng(seed), 3000, min_quality=1e-2)
    e = encode(V)
    f = decompose_affine(element_maps(e))
    size = longest_edge(V)
    d_scale = np.linalg.norm(e.E[:, :3, 3], axis=-1) + size
    assert np.abs(f.E[:, :3, :3] - e.E[:, :3, :3]).max() <= 1e-12
    assert (np.linalg.norm(f.E[:, :3, 3] - e.E[:, :3, 3], axis=-1) / d_scale).max() <= 1e-12
    assert (np.linalg.norm(f.A - e.A, axis=(1, 2)) / np.linalg.norm(e.A, axis=(1, 2))).max() <= 1e-12
    assert np.abs(f.s / e.s - 1).max() <= 1e-12


# Found with the test above at min_quality=1e-3: a tet of quality 1.5e-3 whose map has condition number 857.
MODERATE_TET = np.array(
    [
        [0.9031557840304462, -1.2971913173712066, 0.41579832573680686],
        [-1.0138629169652251, -1.623566004764713, -0.9572233106403593],
        [-0.6717561229661869, 0.9889861897702341, 0.3246347137654868],
        [-0.577837521626684, 0.4888479368193373, 0.17453578667682668],
    ]
)


def test_decompose_translation_accuracy_moderate_tet():
    V = MODERATE_TET[None]
    e = encode(V)
    T = element_maps(e)
    cond = np.linalg.cond(T[0, :3, :3])
    assert 500 < cond < 1000 and quality(V)[0] > 1e-3
    f = decompose_affine(T)
    d_err = np.linalg.norm(f.E[0, :3, 3] - e.E[0, :3, 3]) / (np.linalg.norm(e.E[0, :3, 3]) + longest_edge(V)[0])
    assert d_err <= 10 * EPS * cond


def test_check_affine_and_decompose_reject_bad_maps():
    rng = np.random.default_rng(9)
    T = random_maps(rng, 6)
    bad = T.copy()
    bad[2, :3, :3] *= -1  # det < 0
    bad[4, :3, :3] = 0  # singular
    with pytest.raises(DegenerateElementError) as info:
        decompose_affine(bad)
    msg = str(info.value)
    assert "2 of 6" in msg and "indices [2, 4]" in msg and "orientation" in msg
    np.testing.assert_array_equal(info.value.indices, [2, 4])
    nan = T.copy()
    nan[1, 0, 0] = np.nan
    with pytest.raises(DegenerateElementError, match=re.escape("1 of 6 maps contain NaN or inf: indices [1]")):
        check_affine(nan)
    last = T.copy()
    last[5, 3, 0] = 0.5
    with pytest.raises(DegenerateElementError, match=r"1 of 6 .*last row.*indices \[5\]"):
        check_affine(last)
    with pytest.raises(LieshapeError):
        check_affine(np.zeros((3, 3)))
    assert check_affine(T[0]).shape == (1, 4, 4)


# --------------------------------------------------------------------------------------------------------------
# degenerate and inverted elements
# --------------------------------------------------------------------------------------------------------------
def _message(exc):
    return str(exc.value)


def test_degenerate_and_inverted_tets_raise_with_count_and_indices():
    rng = np.random.default_rng(10)
    V = random_tets(rng, 40)[:9].copy()
    V[1, 3] = V[1, 0] + 0.3 * (V[1, 1] - V[1, 0]) + 0.7 * (V[1, 2] - V[1, 0])  # coplanar: zero volume
    V[4] = V[4][[0, 2, 1, 3]]  # inverted
    V[7, 2] = V[7, 0]  # repeated vertex
    with pytest.raises(DegenerateElementError) as info:
        encode(V)
    msg = _message(info)
    assert msg.startswith("3 of 9 tetrahedra")
    assert "indices [1, 4, 7]" in msg
    np.testing.assert_array_equal(info.value.indices, [1, 4, 7])
    # only inverted ones: the message says so
    W = random_tets(rng, 40)[:5].copy()
    W[[0, 3]] = W[[0, 3]][:, [1, 0, 2, 3]]
    with pytest.raises(
        DegenerateElementError, match=re.escape("2 of 5 tetrahedra are inverted (negative volume): indices [0, 3]")
    ):
        encode(W)


def test_zero_area_triangles_raise_with_count_and_indices():
    rng = np.random.default_rng(11)
    V = random_triangles(rng, 40)[:6].copy()
    V[0, 2] = V[0, 0] + 2.5 * (V[0, 1] - V[0, 0])  # collinear
    V[5, 1] = V[5, 0]  # repeated vertex
    V[3] = 0.0  # all three equal
    with pytest.raises(DegenerateElementError) as info:
        encode(V)
    msg = _message(info)
    assert msg.startswith("3 of 6 triangles")
    assert "indices [0, 3, 5]" in msg
    np.testing.assert_array_equal(info.value.indices, [0, 3, 5])


def test_many_degenerate_elements_message_is_truncated():
    V = np.zeros((25, 4, 3))
    V[::2] = TET_CANONICAL.vertices  # 13 good, 12 degenerate (all-zero) tets at the odd indices
    with pytest.raises(DegenerateElementError) as info:
        encode(V)
    msg = _message(info)
    assert msg.startswith("12 of 25 tetrahedra")
    assert "indices [1, 3, 5, 7, 9, 11, 13, 15, 17, 19, ... (2 more)]" in msg
    assert len(info.value.indices) == 12


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # numpy's "invalid value" on the NaN input itself
def test_non_finite_elements_raise():
    V = np.repeat(TET_CANONICAL.vertices[None], 3, axis=0)
    V[2, 1, 0] = np.nan
    with pytest.raises(DegenerateElementError, match=re.escape("indices [2]")):
        encode(V)
    T = np.repeat(TRIANGLE_CANONICAL.vertices[None], 3, axis=0)
    T[0, 0, 2] = np.inf
    with pytest.raises(DegenerateElementError, match=r"^1 of 3 triangles.*indices \[0\]"):
        encode(T)


def test_nearly_degenerate_but_valid_elements_are_finite():
    """Just above the degeneracy threshold everything is finite (no NaN / inf from 0 / 0 or overflow)."""
    base = TET_CANONICAL.vertices.copy()
    for h in [1e-6, 1e-9, 1e-11]:
        V = base.copy()
        V[3, 2] = h
        e = encode(V[None])
        for part in e:
            assert np.isfinite(part).all()
        assert np.isfinite(element_maps(e)).all()
        assert np.isfinite(decode(e)).all()
    tri = TRIANGLE_CANONICAL.vertices.copy()
    tri[2, 1] = 1e-11
    e = encode(tri[None])
    assert all(np.isfinite(p).all() for p in e)


# --------------------------------------------------------------------------------------------------------------
# Non-default canonical element (sec. 2.5.1, eq. 2.7)
# --------------------------------------------------------------------------------------------------------------
CANONICAL_TET = np.array([[0.2, -0.1, 0.3], [1.5, 0.2, -0.4], [0.4, 1.3, 0.1], [0.1, 0.6, 1.4]])
CANONICAL_TRIANGLE = np.array([[0.5, 0.1, -0.2], [1.2, 0.9, 0.3], [-0.4, 1.1, 0.6]])


@pytest.mark.parametrize("kind", ["tet", "triangle"])
def test_non_default_canonical(kind):
    rng = np.random.default_rng(12)
    if kind == "tet":
        assert signed_volume(CANONICAL_TET[None])[0] > 0
        canonical = Canonical.from_vertices(CANONICAL_TET)
        V = random_tets(rng, 1000)
    else:
        canonical = Canonical.from_vertices(CANONICAL_TRIANGLE)
        V = random_triangles(rng, 1000)
    assert canonical.is_tet == (kind == "tet")
    e = encode(V, canonical)
    default = encode(V)
    m = V.shape[1] - 1
    assert_valid_element(e, m)
    # round trip with the same canonical element
    assert (np.abs(decode(e, canonical) - V).max(axis=(1, 2)) / longest_edge(V)).max() <= 1e-12
    # the rigid part is the one of the default representation (sec. 2.5.1)
    np.testing.assert_allclose(e.E, default.E, rtol=0, atol=1e-15 * (1 + np.abs(default.E).max()))
    # E_Delta1 is the rigid part of Delta_1 with respect to the default canonical element
    np.testing.assert_allclose(canonical.E, encode(canonical.vertices[None]).E[0], atol=1e-15)
    # eq. 2.7: T_1 = E_Delta1^-1 A_p1 S_p1 E_p maps each element onto Delta_1
    T1 = element_maps(e, canonical)
    L = np.zeros((len(V), 4, 4))
    L[:, :m, :m] = e.A * e.s[:, None, None]
    if m == 2:
        L[:, 2, 2] = e.s
    L[:, 3, 3] = 1.0
    eq27 = np.linalg.inv(canonical.E) @ L @ default.E
    err = np.abs(T1 - eq27).max(axis=(1, 2)) / np.abs(eq27).max(axis=(1, 2))
    assert err.max() <= 1e-12
    img = apply(T1, V)
    assert np.abs(img - canonical.vertices).max() <= 1e-11
    # decoding with the wrong canonical element gives a different element (the test can fail)
    assert np.abs(decode(e) - V).max() > 1e-3


def test_canonical_rejects_bad_vertices():
    with pytest.raises(LieshapeError):
        Canonical.from_vertices(np.zeros((4, 3)))
    with pytest.raises(LieshapeError):
        Canonical.from_vertices(TET_CANONICAL.vertices[[0, 2, 1, 3]])  # inverted
    with pytest.raises(LieshapeError):
        Canonical.from_vertices(np.zeros((5, 3)))
