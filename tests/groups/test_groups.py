"""One shared set of property tests for every group in ``lieshape.groups.ALL_GROUPS`` (as in jaxlie).

Random and adversarial inputs: rotation angles 1e-12 .. pi, shear diagonals equal to each other or to 0 / 1 up
to 1e-14 .. 1e-6, large off-diagonal entries. References: scipy's expm / logm / Rotation where double precision
is good enough, and a 70-digit ``decimal`` expm / logm (scaling-and-squaring Taylor; inverse scaling-and-squaring
with the exact triangular square root) where it is not.

The reference comparisons run on the factor groups (SE3, G_A, G_S), which have closed forms of their own; the
products TET and TRIANGLE are held to be their factors side by side, bit for bit (test_product_is_factorwise), and
run the shared properties on a quarter of the draws (``every_group``).
"""

from __future__ import annotations

import decimal
import math
import warnings
from decimal import Decimal

import numpy as np
import pytest
import scipy.linalg
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from lieshape.groups import ALL_GROUPS, SE3, TET, TRIANGLE, Element, LieGroup, ProductGroup, Scale, ShearTet, ShearTri

PI = math.pi
SETTINGS = settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
FEW = settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])

GROUP_IDS = [G.name for G in ALL_GROUPS]
FACTORS = [SE3, ShearTet, ShearTri, Scale]  # the groups with closed forms of their own (App. A.3)
PRODUCTS = [TET, TRIANGLE]  # M = SE3 x G_A x G_S, factor by factor (test_product_is_factorwise)
triangular = [ShearTet, ShearTri, Scale]  # groups whose matrix representation is upper triangular

# Adversarial values.
SMALL_ANGLES = [1e-12, 1e-8, 1e-4]
NEAR_PI = [PI - 1e-10, PI - 1e-6]
TINY = [0.0, 1e-14, -1e-14, 1e-10, -1e-10, 1e-6, -1e-6]


# --------------------------------------------------------------------------------------------------------------
# High-precision references (decimal, 70 digits): independent algorithms, not the divided differences under test.
# --------------------------------------------------------------------------------------------------------------
CTX = decimal.Context(prec=70)


def _to_dec(M):
    return [[Decimal(float(v)) for v in row] for row in np.asarray(M, dtype=float)]


def _to_float(M):
    return np.array([[float(v) for v in row] for row in M])


def _mm(a, b):
    n = len(a)
    return [[sum((a[i][k] * b[k][j] for k in range(n)), Decimal(0)) for j in range(n)] for i in range(n)]


def expm_hp(X) -> np.ndarray:
    """expm of a float matrix, correct to ~60 digits, rounded to float: scaling and squaring of the Taylor series."""
    with decimal.localcontext(CTX):
        A = _to_dec(X)
        n = len(A)
        norm = max(sum(abs(v) for v in row) for row in A)
        s = 0
        while norm > Decimal("0.25"):
            norm /= 2
            s += 1
        A = [[v / Decimal(2) ** s for v in row] for row in A]
        result = [[Decimal(int(i == j)) for j in range(n)] for i in range(n)]
        term = [row[:] for row in result]
        for k in range(1, 200):
            term = [[v / k for v in row] for row in _mm(term, A)]
            result = [[r + t for r, t in zip(rr, tt, strict=True)] for rr, tt in zip(result, term, strict=True)]
            if max(abs(v) for row in term for v in row) < Decimal(10) ** -66:
                break
        for _ in range(s):
            result = _mm(result, result)
        return _to_float(result)


def _sqrt_upper(T):
    """Principal square root of an upper-triangular matrix with positive diagonal (Schur recurrence, exact)."""
    n = len(T)
    R = [[Decimal(0)] * n for _ in range(n)]
    for i in range(n):
        R[i][i] = T[i][i].sqrt()
    for d in range(1, n):
        for i in range(n - d):
            j = i + d
            acc = T[i][j] - sum((R[i][k] * R[k][j] for k in range(i + 1, j)), Decimal(0))
            R[i][j] = acc / (R[i][i] + R[j][j])
    return R


def logm_upper_hp(T) -> np.ndarray:
    """Principal log of an upper-triangular float matrix with positive diagonal, to ~50 digits, rounded to float."""
    with decimal.localcontext(CTX):
        A = _to_dec(T)
        n = len(A)
        k = 0
        while max(abs(A[i][j] - (i == j)) for i in range(n) for j in range(n)) > Decimal("1e-8"):
            A = _sqrt_upper(A)
            k += 1
        X = [[A[i][j] - (i == j) for j in range(n)] for i in range(n)]
        result = [[Decimal(0)] * n for _ in range(n)]
        P = [row[:] for row in X]
        for m in range(1, 60):
            sign = 1 if m % 2 else -1
            result = [[r + sign * p / m for r, p in zip(rr, pp, strict=True)] for rr, pp in zip(result, P, strict=True)]
            P = _mm(P, X)
            if max((abs(v) for row in P for v in row), default=Decimal(0)) < Decimal(10) ** -66:
                break
        return _to_float([[v * 2**k for v in row] for row in result])


def test_hp_references_agree_with_closed_forms():
    """Sanity of the references themselves on cases with known answers."""
    th = 0.7
    X = np.array([[0.0, -th], [th, 0.0]])
    np.testing.assert_allclose(expm_hp(X), [[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]], rtol=0, atol=1e-16)
    # [[1, a], [0, 1]] = exp([[0, a], [0, 0]]), and a diagonal matrix with equal entries plus a nilpotent part.
    np.testing.assert_allclose(logm_upper_hp([[1.0, 5.0], [0.0, 1.0]]), [[0.0, 5.0], [0.0, 0.0]], atol=1e-15)
    T = np.array([[2.0, 1.0, 3.0], [0.0, 2.0, 4.0], [0.0, 0.0, 2.0]])
    L = logm_upper_hp(T)
    ref = np.log(2) * np.eye(3) + np.array([[0, 0.5, 1.5 - 0.5], [0, 0, 2.0], [0, 0, 0]])  # log(2I + N) series
    np.testing.assert_allclose(L, ref, rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(expm_hp(L), T, rtol=1e-15)


# --------------------------------------------------------------------------------------------------------------
# Helpers
# --------------------------------------------------------------------------------------------------------------
def factors(G):
    return G.factors if isinstance(G, ProductGroup) else (G,)


def parts(G, g):
    """The per-factor elements of g (a 1-tuple for a simple group)."""
    return tuple(g) if isinstance(G, ProductGroup) else (g,)


def make(G, ps):
    return Element(*ps) if isinstance(G, ProductGroup) else ps[0]


def tangent_blocks(G):
    """Slices of the tangent layout that are compared with their own norm: omega, v, shear diagonal, shear
    off-diagonal, sigma (a tiny omega next to a large v must still be accurate relative to itself)."""
    blocks, o = [], 0
    for f in factors(G):
        if f is SE3:
            blocks += [np.arange(o, o + 3), np.arange(o + 3, o + 6)]
        elif f is ShearTet:
            blocks += [o + np.array([1, 4]), o + np.array([0, 2, 3])]
        elif f is ShearTri:
            blocks += [o + np.array([1]), o + np.array([0])]
        else:
            blocks += [np.array([o])]
        o += f.dim
    return blocks


def rel(a, b, floor=1e-300):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.linalg.norm(a - b) / max(np.linalg.norm(b), floor))


def assert_matrix_close(G, g, h, rtol):
    """Per-factor relative Frobenius distance of the matrix representations."""
    for f, gi, hi in zip(factors(G), parts(G, g), parts(G, h), strict=True):
        Mg, Mh = f.matrix(gi), f.matrix(hi)
        assert np.isfinite(Mg).all()
        assert rel(Mg, Mh) <= rtol, (f.name, rel(Mg, Mh), Mg, Mh)


def assert_tangent_close(G, y, x, rtol, atol_rel=1e-14):
    """Blockwise: |y_b - x_b| <= rtol |x_b| + atol_rel (1 + |x|). The absolute part is the inherent rounding
    limit (an element stores exp(1e-14) as 1 + 1e-14 to absolute precision 1e-16)."""
    y, x = np.asarray(y), np.asarray(x)
    assert np.isfinite(y).all(), y
    floor = atol_rel * (1.0 + np.linalg.norm(x))
    for b in tangent_blocks(G):
        err = np.linalg.norm(y[..., b] - x[..., b])
        assert err <= rtol * np.linalg.norm(x[..., b]) + floor, (b, err, y, x)


def real_logm(M):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # its own error estimate is pessimistic here
        L = scipy.linalg.logm(M)
    assert np.abs(np.imag(L)).max() <= 1e-12 * np.abs(L).max()
    return np.real(L)


# --------------------------------------------------------------------------------------------------------------
# Strategies
# --------------------------------------------------------------------------------------------------------------
def floats(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def unit_vectors(draw):
    v = np.array(draw(st.lists(floats(-1, 1), min_size=3, max_size=3)))
    assume(np.linalg.norm(v) > 1e-2)
    return v / np.linalg.norm(v)


@st.composite
def rotation_vectors(draw, max_angle):
    """Angle * axis; max_angle < pi for the injectivity domain of log, up to 3 pi for exp alone."""
    choices = SMALL_ANGLES + [a for a in NEAR_PI if a < max_angle] + ([PI] if PI <= max_angle else [])
    angle = draw(st.one_of(st.sampled_from(choices), floats(0.0, max_angle), st.just(0.0)))
    return angle * draw(unit_vectors())


def off_diagonals(n, off_max):
    return st.lists(
        st.one_of(floats(-off_max, off_max), st.sampled_from([0.0, off_max, -off_max])), min_size=n, max_size=n
    )


@st.composite
def algebra_diagonal_pair(draw, lo=-3.0, hi=3.0):
    """(a2, a5) of the shear algebra: near 0 (= the fixed (0, 0) entry), near each other, or free."""
    kind = draw(st.sampled_from(["near-zero", "near-each-other", "near-each-other-and-zero", "free"]))
    if kind == "near-zero":
        return draw(st.sampled_from(TINY)), draw(st.sampled_from(TINY))
    if kind == "near-each-other":
        a = draw(floats(lo, hi))
        return a, a + draw(st.sampled_from(TINY))
    if kind == "near-each-other-and-zero":
        a = draw(st.sampled_from(TINY))
        return a, a * draw(st.sampled_from([1.0, -1.0, 0.5, 2.0]))
    return draw(floats(lo, hi)), draw(floats(lo, hi))


@st.composite
def tangents(draw, G, max_angle=PI - 1e-6, off_max=30.0, adversarial=True):
    """Tangent vectors; adversarial=False keeps shear and scale diagonals generic (for double-precision scipy)."""
    out = []
    for f in factors(G):
        if f is SE3:
            w = draw(rotation_vectors(max_angle))
            v = np.array(draw(st.lists(floats(-10, 10), min_size=3, max_size=3)))
            out.append(np.concatenate([w, v]))
        elif f is ShearTet:
            a1, a3, a4 = draw(off_diagonals(3, off_max))
            a2, a5 = draw(algebra_diagonal_pair()) if adversarial else (draw(floats(-3, 3)), draw(floats(-3, 3)))
            out.append(np.array([a1, a2, a3, a4, a5]))
        elif f is ShearTri:
            (a1,) = draw(off_diagonals(1, off_max))
            a2 = draw(st.one_of(st.sampled_from(TINY), floats(-3, 3)) if adversarial else floats(-3, 3))
            out.append(np.array([a1, a2]))
        else:
            out.append(np.array([draw(st.one_of(st.sampled_from(TINY), floats(-5, 5)))]))
    return np.concatenate(out)


def _near_one_or_free(draw):
    kind = draw(st.sampled_from(["near-one", "free"]))
    if kind == "near-one":
        return 1.0 + draw(st.sampled_from(TINY))
    return math.exp(draw(floats(-3, 3)))


def well_conditioned(G, x, gap=1e-2):
    """Shear diagonals (0, a2[, a5]) pairwise equal or at least ``gap`` apart: where scipy's expm is reliable
    (scipy 1.17's expm is off by 0.4 % at exp([[3, 6], [0, 3 + 1e-14]]), see test_scipy_expm_is_not_a_reference)."""
    o = 0
    for f in factors(G):
        if f in (ShearTet, ShearTri):
            lam = [0.0] + list(x[o + np.array([1, 4] if f is ShearTet else [1])])
            for i in range(len(lam)):
                for j in range(i):
                    d = abs(lam[i] - lam[j])
                    if 0 < d < gap:
                        return False
        o += f.dim
    return True


@st.composite
def elements(draw, G, max_angle=PI - 1e-6, off_max=30.0):
    """Group elements, built directly (not through exp) for the shear and scale factors: diagonal entries near 1
    and near each other (relatively and absolutely), large off-diagonal entries."""
    out = []
    for f in factors(G):
        if f is SE3:
            out.append(SE3.exp(draw(tangents(SE3, max_angle))))
        elif f in (ShearTet, ShearTri):
            n = f.matrix_size
            g = np.eye(n)
            d1 = _near_one_or_free(draw)
            g[1, 1] = d1
            if n == 3:
                rule = draw(st.sampled_from(["times", "plus", "free"]))
                delta = draw(st.sampled_from(TINY))
                g[2, 2] = (
                    d1 * (1 + delta) if rule == "times" else (d1 + delta if rule == "plus" else _near_one_or_free(draw))
                )
                g[0, 1], g[0, 2], g[1, 2] = draw(off_diagonals(3, off_max))
            else:
                (g[0, 1],) = draw(off_diagonals(1, off_max))
            out.append(g)
        else:
            out.append(np.asarray(_near_one_or_free(draw)))
    return make(G, out)


def random_tangents(G, rng, shape, max_angle=PI - 1e-6, off_max=30.0):
    """Numpy-batched tangents (shape + (dim,)) mixing generic and adversarial values."""
    out = []
    for f in factors(G):
        if f is SE3:
            axis = rng.normal(size=shape + (3,))
            axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
            angle = rng.uniform(0, max_angle, size=shape)
            special = rng.random(shape) < 0.4
            pool = np.array(SMALL_ANGLES + [a for a in NEAR_PI if a < max_angle])
            angle = np.where(special, rng.choice(pool, size=shape), angle)
            out.append(np.concatenate([angle[..., None] * axis, rng.uniform(-10, 10, shape + (3,))], axis=-1))
        elif f in (ShearTet, ShearTri):
            x = rng.uniform(-off_max, off_max, shape + (f.dim,))
            diag = [1, 4] if f is ShearTet else [1]
            x[..., diag] = rng.uniform(-3, 3, shape + (len(diag),))
            tiny = rng.choice(np.array(TINY), size=shape + (len(diag),))
            near = rng.random(shape) < 0.5
            if f is ShearTet:
                x[..., 4] = np.where(near, x[..., 1] + tiny[..., 1], x[..., 4])
            zero = rng.random(shape) < 0.3
            x[..., diag] = np.where(zero[..., None], tiny, x[..., diag])
            out.append(x)
        else:
            out.append(rng.uniform(-5, 5, shape + (1,)))
    return np.concatenate(out, axis=-1)


groups = pytest.mark.parametrize("G", ALL_GROUPS, ids=GROUP_IDS)
factor_groups = pytest.mark.parametrize("G", FACTORS, ids=lambda G: G.name)


def every_group(examples: int):
    """A hypothesis property ``body(G, data)`` run for every group: ``examples`` draws for each factor group, a
    quarter of them for the products. The products act factor by factor, bit for bit (test_product_is_factorwise),
    so their draws would re-test the factors' regimes; a quarter reaches their tangent layout and block structure.
    """

    def decorate(body):
        @groups
        def test(G):
            def draw(data):
                body(G, data)

            draw.__name__ = draw.__qualname__ = f"{body.__name__}_{G.name}"  # hypothesis' report and database key
            n = examples // 4 if isinstance(G, ProductGroup) else examples
            settings(max_examples=n, deadline=None, suppress_health_check=[HealthCheck.too_slow])(
                given(data=st.data())(draw)
            )()

        test.__name__, test.__qualname__, test.__doc__ = body.__name__, body.__qualname__, body.__doc__
        return test

    return decorate


# --------------------------------------------------------------------------------------------------------------
# One interface; the product is the factors side by side
# --------------------------------------------------------------------------------------------------------------
INTERFACE = {
    "identity",
    "compose",
    "inverse",
    "exp",
    "log",
    "hat",
    "vee",
    "matrix",
    "from_matrix",
    "adjoint",
    "to_matrix4",
}


def test_one_interface():
    """Every group is a LieGroup implementing all of its abstract maps (between and geodesic are derived once, in
    the base); a group that leaves one out cannot be made."""
    assert LieGroup.__abstractmethods__ == INTERFACE
    for G in ALL_GROUPS:
        assert isinstance(G, LieGroup)
        assert type(G).between is LieGroup.between and type(G).geodesic is LieGroup.geodesic
    complete = {name: getattr(type(Scale), name) for name in INTERFACE}
    assert type("Complete", (LieGroup,), complete)().log(np.e) == pytest.approx(1.0, abs=1e-15)  # numpy 1.26: 1 - 1 ulp
    for left_out in sorted(INTERFACE):
        incomplete = type("Incomplete", (LieGroup,), {n: f for n, f in complete.items() if n != left_out})
        with pytest.raises(TypeError, match=left_out):
            incomplete()


def _same(a, b) -> bool:
    """Bit for bit (numpy 2). numpy 1.26 (bpy's pin, .venv-blender) picks its SIMD loops for exp and log by memory
    alignment, so one call can differ from another by an ulp, and a log of a product by more: there, to 1e-12 of
    the largest entry."""
    if np.lib.NumpyVersion(np.__version__) >= "2.0.0":
        return np.array_equal(a, b)
    a, b = np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    return bool(np.allclose(a, b, rtol=0.0, atol=1e-12 * max(1.0, float(np.abs(b).max(initial=0.0)))))


def _factorwise(G, rng):
    x = random_tangents(G, rng, (300,), max_angle=3 * PI, off_max=1e3)
    y = random_tangents(G, rng, (300,))
    xs, ys = ([v[..., s] for s in G.slices] for v in (x, y))
    return x, y, xs, ys


@pytest.mark.parametrize("G", PRODUCTS, ids=lambda G: G.name)
def test_product_is_factorwise(G):
    """M is a direct product (sec. 2.3.2): every map of TET / TRIANGLE is its factors' maps side by side, bit for
    bit, on adversarial batches (angles to 3 pi, shear diagonals equal to each other or to 0, off-diagonals to 1e3).
    So the factors' reference tests below (scipy and 70-digit expm / logm, every singular regime) hold for the
    products as they stand, and the products need no reference loops of their own."""
    x, y, xs, ys = _factorwise(G, np.random.default_rng(3))
    g, h = G.exp(x), G.exp(y)
    F = G.factors
    gs, hs = [f.exp(v) for f, v in zip(F, xs, strict=True)], [f.exp(v) for f, v in zip(F, ys, strict=True)]
    assert all(_same(a, b) for a, b in zip(g, gs, strict=True))
    assert _same(G.log(g), np.concatenate([f.log(a) for f, a in zip(F, gs, strict=True)], -1))
    for got, want in [
        (G.compose(g, h), [f.compose(a, b) for f, a, b in zip(F, gs, hs, strict=True)]),
        (G.inverse(g), [f.inverse(a) for f, a in zip(F, gs, strict=True)]),
        (G.identity((300,)), [f.identity((300,)) for f in F]),
        (G.from_matrix(G.matrix(g)), gs),
    ]:
        assert all(_same(a, b) for a, b in zip(got, want, strict=True))
    assert _same(G.between(g, h), np.concatenate([f.between(a, b) for f, a, b in zip(F, gs, hs, strict=True)], -1))
    # matrix, hat and adjoint: the factors' blocks on the diagonal, zeros elsewhere
    for whole, blocks, sizes in [
        (G.matrix(g), [f.matrix(a) for f, a in zip(F, gs, strict=True)], [f.matrix_size for f in F]),
        (G.hat(x), [f.hat(v) for f, v in zip(F, xs, strict=True)], [f.matrix_size for f in F]),
        (G.adjoint(g), [f.adjoint(a) for f, a in zip(F, gs, strict=True)], [f.dim for f in F]),
    ]:
        lead = whole.shape[:-2]
        want = np.zeros_like(whole)
        o = 0
        for b, k in zip(blocks, sizes, strict=True):
            want[..., o : o + k, o : o + k] = np.broadcast_to(b, lead + (k, k))
            o += k
        assert _same(whole, want)
    assert _same(G.vee(G.hat(x)), np.concatenate([f.vee(f.hat(v)) for f, v in zip(F, xs, strict=True)], -1))


@groups
@pytest.mark.parametrize("seed", [0, 1])
def test_from_matrix_inverts_matrix(G, seed):
    rng = np.random.default_rng(seed)
    g = G.exp(random_tangents(G, rng, (2, 50), max_angle=3 * PI, off_max=1e3))
    M = G.matrix(g)
    back = G.from_matrix(M)
    assert all(np.array_equal(a, b) for a, b in zip(parts(G, back), parts(G, g), strict=True))
    assert np.array_equal(G.matrix(back), M)
    identity = G.from_matrix(np.eye(G.matrix_size))
    assert all(np.array_equal(a, b) for a, b in zip(parts(G, identity), parts(G, G.identity()), strict=True))


@groups
def test_to_matrix4(G):
    """An affine 4x4 map; for SE3, G_A and G_S the embedding is a homomorphism, for M it is T = A S E (eq. 2.1)."""
    rng = np.random.default_rng(5)
    g = G.exp(random_tangents(G, rng, (100,), off_max=5.0))
    h = G.exp(random_tangents(G, rng, (100,), off_max=5.0))
    T = G.to_matrix4(g)
    assert T.shape == (100, 4, 4)
    assert np.array_equal(T[:, 3], np.broadcast_to([0.0, 0, 0, 1], (100, 4)))
    assert np.array_equal(G.to_matrix4(G.identity()), np.eye(4))
    if isinstance(G, ProductGroup):
        E, A, s = g
        ASE = G.shear.to_matrix4(A) @ Scale.to_matrix4(s) @ SE3.to_matrix4(E)
        assert np.abs(T - ASE).max() <= 1e-15 * np.abs(ASE).max()
    else:
        Th, Tgh = G.to_matrix4(h), G.to_matrix4(G.compose(g, h))
        assert np.linalg.norm(Tgh - T @ Th) <= 1e-15 * np.linalg.norm(T) * np.linalg.norm(Th)


# --------------------------------------------------------------------------------------------------------------
# exp / log
# --------------------------------------------------------------------------------------------------------------
@every_group(100)
def test_exp_log_roundtrip(G, data):
    """exp(log g) = g to 1e-12 relative, for every element (SE3 angles up to and including pi)."""
    g = data.draw(elements(G, max_angle=PI))
    assert_matrix_close(G, G.exp(G.log(g)), g, 1e-12)


@every_group(100)
def test_log_exp_roundtrip(G, data):
    """log(exp x) = x inside the injectivity domain (SE3: angle < pi - 1e-6; shear, scale: everywhere)."""
    x = data.draw(tangents(G))
    g = G.exp(x)
    assert_tangent_close(G, G.log(g), x, 1e-11)


@factor_groups
@SETTINGS
@given(data=st.data())
def test_exp_matches_scipy_expm(G, data):
    """matrix(exp x) = expm(hat x) to 1e-11, rotation angles beyond pi (up to 3 pi) included."""
    x = data.draw(tangents(G, max_angle=3 * PI, adversarial=False))
    assume(well_conditioned(G, x))
    M = G.matrix(G.exp(x))
    assert np.isfinite(M).all()
    assert rel(M, scipy.linalg.expm(G.hat(x))) <= 1e-11


def test_scipy_expm_is_not_a_reference():
    """Why the adversarial shear cases use the decimal reference: scipy's expm itself fails there, lieshape not."""
    x = np.array([0.0, 3.0, 0.0, 6.0, 3.0 + 1e-14])
    ref = expm_hp(ShearTet.hat(x))
    assert rel(ShearTet.exp(x), ref) <= 1e-15
    assert abs(ref[1, 2] - 6 * math.exp(3)) <= 1e-11


@pytest.mark.parametrize("G", triangular + [SE3], ids=lambda G: G.name)
@FEW
@given(data=st.data())
def test_exp_matches_high_precision_expm(G, data):
    """Against the 70-digit reference, shear off-diagonal entries up to 1e3 next to (nearly) equal diagonals."""
    x = data.draw(tangents(G, max_angle=3 * PI, off_max=1e3))
    M = G.matrix(G.exp(x))
    assert rel(M, expm_hp(G.hat(x))) <= 1e-11


@pytest.mark.parametrize("G", [SE3], ids=lambda G: G.name)
@SETTINGS
@given(data=st.data())
def test_log_matches_scipy_logm(G, data):
    """hat(log g) = logm(matrix g) to 1e-11 away from pi (scipy's logm loses digits near pi). The triangular groups
    are held to the 70-digit logm instead, on the same draws, at a lower floor (the next test)."""
    g = data.draw(elements(G, max_angle=PI - 1e-2))
    L = G.hat(G.log(g))
    assert np.isfinite(L).all()
    # scipy's logm is accurate to ~1e-16 absolute, not relative, for g near the identity: floor the norm.
    assert rel(L, real_logm(G.matrix(g)), floor=1e-3) <= 1e-11


@pytest.mark.parametrize("G", triangular, ids=lambda G: G.name)
@SETTINGS
@given(data=st.data())
def test_log_matches_high_precision_logm(G, data):
    g = data.draw(elements(G))
    L = G.hat(G.log(g))
    assert rel(L, logm_upper_hp(G.matrix(g)), floor=1e-15) <= 1e-11


@pytest.mark.parametrize("big", [1.0, 30.0])
@pytest.mark.parametrize("spread", [0.0, 1e-14, 1e-10, 1e-6, 1e-4, 1e-3, 2.1e-3, 1e-2])
def test_shear_log_accuracy_grid(big, spread):
    """Deterministic grid over the diagonal spread (across the divided differences' series / recurrence switch)."""
    for sign in (1.0, -1.0):
        x = np.array([big, spread, -0.5 * big, big, sign * spread * 2])
        g = expm_hp(ShearTet.hat(x))
        ref = logm_upper_hp(g)
        assert rel(ShearTet.hat(ShearTet.log(g)), ref) <= 1e-11
        assert rel(ShearTet.exp(x), g) <= 1e-11


# Diagonal spreads on both sides of the switch between the series and the recurrence of the second divided
# difference (triangular_functions._SERIES_SPREAD), with large off-diagonal entries, where a badly placed switch
# loses digits (it did at 1e-3: 2.4e-12 round trip, 2.1e-11 against the reference).
SPREADS = [1e-4, 9e-4, 1.1e-3, 2.1e-3, 1e-2, 2.9e-2, 3.1e-2, 5e-2, 1e-1]


@pytest.mark.parametrize("spread", SPREADS)
def test_shear_exp_log_roundtrip_across_series_switch(spread):
    g = np.array([[1.0, 30.0, 0.0], [0.0, 1.0 + spread, 30.0], [0.0, 0.0, 1.0 + spread]])
    assert rel(ShearTet.exp(ShearTet.log(g)), g) <= 1e-12
    g2 = np.array([[1.0, 30.0, -20.0], [0.0, 1.0 + spread, 30.0], [0.0, 0.0, 1.0 + 2 * spread]])
    assert rel(ShearTet.exp(ShearTet.log(g2)), g2) <= 1e-12


@pytest.mark.parametrize("spread", SPREADS)
@pytest.mark.parametrize("size", [300.0, 1000.0])
def test_shear_log_exp_against_reference_across_series_switch(spread, size):
    x = np.array([size, 0.0, 0.0, size, spread])
    g = expm_hp(ShearTet.hat(x))
    ref = logm_upper_hp(g)
    # 1e-11 is the spec; just above the switch the recurrence's eps / spread error, times t12 t23 ~ size^2 in
    # L13 = t13 f[l1,l3] + t12 t23 f[l1,l2,l3] (whose two terms cancel here), reaches ~1e-12 at size 1000.
    assert rel(ShearTet.hat(ShearTet.log(g)), ref) <= 1e-11
    assert rel(ShearTet.exp(x), g) <= 1e-12


@pytest.mark.parametrize("angle", [PI - 1e-6, PI - 1e-10, PI])
@FEW
@given(axis=unit_vectors(), v=st.lists(floats(-10, 10), min_size=3, max_size=3))
def test_log_near_pi_matches_scipy_rotvec(angle, axis, v):
    """Near and at pi the rotation vector of log equals scipy's as_rotvec (up to sign at exactly pi)."""
    x = np.concatenate([angle * axis, v])
    E = SE3.exp(x)
    y = SE3.log(E)
    assert np.isfinite(y).all()
    ref = Rotation.from_matrix(E[:3, :3]).as_rotvec()
    err = np.abs(y[:3] - ref).max()
    if angle == PI:
        err = min(err, np.abs(y[:3] + ref).max())
    assert err <= 1e-12
    assert np.linalg.norm(y[:3]) <= PI + 1e-12
    assert rel(SE3.exp(y), E) <= 1e-12
    if angle < PI:
        np.testing.assert_allclose(y, x, rtol=0, atol=1e-11 * (1 + np.linalg.norm(v)))


@pytest.mark.parametrize("angle", SMALL_ANGLES + NEAR_PI + [PI])
def test_se3_adversarial_angles_batched(angle):
    """Adversarial angles on many random axes at once: exp matches expm, log round-trips, no NaN."""
    rng = np.random.default_rng(int(angle * 1e6) % 2**32)
    axis = rng.normal(size=(200, 3))
    axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
    x = np.concatenate([angle * axis, rng.uniform(-5, 5, (200, 3))], axis=-1)
    g = SE3.exp(x)
    ref = np.stack([scipy.linalg.expm(X) for X in SE3.hat(x)])
    assert np.abs(g - ref).max() <= 1e-13 * 10
    y = SE3.log(g)
    assert np.isfinite(y).all()
    if angle < PI:
        assert np.abs(y - x).max() <= 1e-11
    assert np.abs(SE3.exp(y) - g).max() <= 1e-13 * 10
    rv = Rotation.from_matrix(g[:, :3, :3]).as_rotvec()
    d = np.minimum(np.abs(y[:, :3] - rv).max(-1), np.abs(y[:, :3] + rv).max(-1) if angle == PI else np.inf)
    assert d.max() <= 1e-12


# --------------------------------------------------------------------------------------------------------------
# Group axioms, hat / vee, adjoint
# --------------------------------------------------------------------------------------------------------------
@every_group(50)
def test_group_axioms(G, data):
    a, b, c = (data.draw(elements(G, max_angle=PI, off_max=5.0)) for _ in range(3))
    e = G.identity()
    Ma, Mb, Mc = G.matrix(a), G.matrix(b), G.matrix(c)
    cond = np.linalg.cond(Ma, "fro")  # rounding in a^-1 is relative to cond(a)
    assert_matrix_close(G, G.compose(a, e), a, 1e-15)
    assert_matrix_close(G, G.compose(e, a), a, 1e-15)
    assert_matrix_close(G, G.compose(a, G.inverse(a)), e, 1e-15 * cond)
    assert_matrix_close(G, G.compose(G.inverse(a), a), e, 1e-15 * cond)
    assert_matrix_close(G, G.inverse(G.inverse(a)), a, 1e-15 * cond)
    product_norm = np.linalg.norm(Ma) * np.linalg.norm(Mb) * np.linalg.norm(Mc)
    lhs, rhs = G.matrix(G.compose(G.compose(a, b), c)), G.matrix(G.compose(a, G.compose(b, c)))
    assert np.linalg.norm(lhs - rhs) <= 1e-14 * product_norm
    # matrix is a homomorphism and inverse is the matrix inverse
    assert np.linalg.norm(G.matrix(G.compose(a, b)) - Ma @ Mb) <= 1e-15 * np.linalg.norm(Ma) * np.linalg.norm(Mb)
    assert rel(G.matrix(G.inverse(a)), np.linalg.inv(Ma)) <= 1e-14 * cond
    # (ab)^-1 = b^-1 a^-1
    lhs, rhs = G.matrix(G.inverse(G.compose(a, b))), G.matrix(G.compose(G.inverse(b), G.inverse(a)))
    assert rel(lhs, rhs) <= 1e-15 * np.linalg.cond(Ma @ Mb, "fro") * cond


@groups
def test_identity_exp_log_zero(G):
    e = G.identity()
    assert np.array_equal(G.matrix(e), np.eye(G.matrix_size))
    assert np.array_equal(G.matrix(G.exp(np.zeros(G.dim))), np.eye(G.matrix_size))
    assert np.array_equal(G.log(e), np.zeros(G.dim))
    assert np.shape(G.log(G.identity((2, 3)))) == (2, 3, G.dim)


@every_group(50)
def test_hat_vee_inverse(G, data):
    x = data.draw(tangents(G, max_angle=3 * PI, off_max=1e3))
    X = G.hat(x)
    assert X.shape == (G.matrix_size, G.matrix_size)
    assert np.array_equal(G.vee(X), x)
    assert np.array_equal(G.hat(G.vee(X)), X)
    # linear, and the basis vectors give linearly independent algebra matrices
    y = data.draw(tangents(G))
    np.testing.assert_allclose(G.hat(2.0 * x - y), 2.0 * X - G.hat(y), rtol=0, atol=1e-12 * (1 + np.abs(X).max()))
    basis = G.hat(np.eye(G.dim)).reshape(G.dim, -1)
    assert np.linalg.matrix_rank(basis) == G.dim


@every_group(50)
def test_adjoint(G, data):
    g = data.draw(elements(G, max_angle=PI, off_max=5.0))
    h = data.draw(elements(G, off_max=5.0))
    x = data.draw(tangents(G, off_max=5.0))
    M, Mi = G.matrix(g), np.linalg.inv(G.matrix(g))
    Ad = G.adjoint(g)
    assert Ad.shape == (G.dim, G.dim)
    lhs = G.vee(M @ G.hat(x) @ Mi)
    scale = np.linalg.norm(M) * np.linalg.norm(Mi) * np.linalg.norm(x)
    assert np.linalg.norm(lhs - Ad @ x) <= 1e-13 * max(scale, 1e-300)
    # conjugation of the algebra stays in the algebra (hat(vee(.)) loses nothing)
    assert np.linalg.norm(G.hat(lhs) - M @ G.hat(x) @ Mi) <= 1e-13 * max(scale, 1e-300)
    # homomorphism: Ad(gh) = Ad(g) Ad(h)
    Adgh, AdAd = G.adjoint(G.compose(g, h)), Ad @ G.adjoint(h)
    assert rel(Adgh, AdAd, floor=1.0) <= 1e-12
    # g exp(x) g^-1 = exp(Ad_g x)
    y = Ad @ x
    assume(np.linalg.norm(y) < 50)
    assert rel(G.matrix(G.exp(y)), M @ G.matrix(G.exp(x)) @ Mi) <= 1e-10


# --------------------------------------------------------------------------------------------------------------
# between / geodesic
# --------------------------------------------------------------------------------------------------------------
@every_group(50)
def test_between_and_geodesic(G, data):
    a = data.draw(elements(G, off_max=5.0))
    b = data.draw(elements(G, off_max=5.0))
    x = G.between(a, b)
    assert np.isfinite(x).all()
    ends = G.geodesic(a, x, np.array([0.0, 1.0]))
    first = make(G, [p[0] for p in parts(G, ends)])
    last = make(G, [p[1] for p in parts(G, ends)])
    assert_matrix_close(G, first, a, 1e-15)
    assert_matrix_close(G, last, b, 1e-11)
    # the midpoint is the same from either end
    mid_a = G.compose(a, G.exp(0.5 * x))
    mid_b = G.compose(b, G.exp(0.5 * G.between(b, a)))
    assert_matrix_close(G, mid_a, mid_b, 1e-10)


# --------------------------------------------------------------------------------------------------------------
# Batching
# --------------------------------------------------------------------------------------------------------------
def index(G, g, i):
    return make(G, [np.asarray(p)[i] for p in parts(G, g)])


@groups
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_batching_matches_elementwise(G, seed):
    rng = np.random.default_rng(seed)
    shape = (2, 3)
    x = random_tangents(G, rng, shape)
    y = random_tangents(G, rng, shape)
    g, h = G.exp(x), G.exp(y)
    assert np.shape(parts(G, g)[-1])[:2] == shape
    logs, comp, inv, hat, mat, adj = G.log(g), G.compose(g, h), G.inverse(g), G.hat(x), G.matrix(g), G.adjoint(g)
    assert logs.shape == shape + (G.dim,)
    assert hat.shape == mat.shape == shape + (G.matrix_size, G.matrix_size)
    assert adj.shape == shape + (G.dim, G.dim)
    assert np.array_equal(G.vee(hat), x)
    for i in np.ndindex(*shape):
        gi, hi = G.exp(x[i]), G.exp(y[i])
        assert np.allclose(G.matrix(gi), mat[i], rtol=1e-15, atol=1e-15)
        assert np.allclose(G.log(gi), logs[i], rtol=1e-14, atol=1e-14)
        assert np.allclose(G.log(index(G, g, i)), logs[i], rtol=1e-14, atol=1e-14)
        assert np.allclose(G.matrix(G.compose(gi, hi)), G.matrix(index(G, comp, i)), rtol=1e-14, atol=1e-13)
        assert np.allclose(G.matrix(G.inverse(gi)), G.matrix(index(G, inv, i)), rtol=1e-14, atol=1e-14)
        assert np.array_equal(G.hat(x[i]), hat[i])
        assert np.allclose(G.adjoint(gi), adj[i], rtol=1e-14, atol=1e-14)
    # identity with a batch shape, broadcasting compose against a single element
    e = G.identity(shape)
    assert np.array_equal(G.matrix(e), np.broadcast_to(np.eye(G.matrix_size), shape + (G.matrix_size,) * 2))
    single = G.exp(x[0, 0])
    both = G.compose(single, h)
    for i in np.ndindex(*shape):
        assert np.allclose(
            G.matrix(index(G, both, i)), G.matrix(G.compose(single, index(G, h, i))), rtol=1e-14, atol=1e-13
        )


@groups
def test_geodesic_batch_shape(G):
    rng = np.random.default_rng(7)
    x = random_tangents(G, rng, (4,))
    a = G.exp(random_tangents(G, rng, (4,)))
    t = np.linspace(-1, 2, 5)
    path = G.geodesic(a, x, t)
    assert np.shape(parts(G, path)[-1])[:2] == (5, 4)
    for k, tk in enumerate(t):
        for j in range(4):
            ref = G.compose(index(G, a, j), G.exp(tk * x[j]))
            got = make(G, [np.asarray(p)[k, j] for p in parts(G, path)])
            assert_matrix_close(G, got, ref, 1e-13)


# --------------------------------------------------------------------------------------------------------------
# No NaN for valid input, big batches of adversarial values
# --------------------------------------------------------------------------------------------------------------
@groups
def test_no_nan_on_adversarial_batches(G):
    rng = np.random.default_rng(11)
    x = random_tangents(G, rng, (500,), max_angle=3 * PI, off_max=1e3)
    g = G.exp(x)
    for p in parts(G, g):
        assert np.isfinite(p).all()
    y = G.log(g)
    assert np.isfinite(y).all()
    assert_matrix_close(G, G.exp(y), g, 1e-12)
    assert np.isfinite(G.adjoint(g)).all()
    assert np.isfinite(G.log(G.inverse(g))).all()


def test_shear_exact_special_cases():
    """Exactly equal diagonals, exactly unit diagonals: closed forms known by hand."""
    # exp of a nilpotent algebra element is I + N + N^2 / 2
    x = np.array([2.0, 0.0, 3.0, 5.0, 0.0])
    N = ShearTet.hat(x)
    np.testing.assert_allclose(ShearTet.exp(x), np.eye(3) + N + N @ N / 2, rtol=1e-15, atol=0)
    # log of a unipotent element is N - N^2 / 2
    g = np.eye(3) + N
    np.testing.assert_allclose(ShearTet.hat(ShearTet.log(g)), N - N @ N / 2, rtol=1e-15, atol=0)
    # equal diagonal entries lam: exp(lam I' + N) with the (0,0) slot at 0 is handled by the divided differences
    lam = 0.7
    x = np.array([1.0, lam, 2.0, 3.0, lam])
    ref = expm_hp(ShearTet.hat(x))
    assert rel(ShearTet.exp(x), ref) <= 1e-15
    assert rel(ShearTri.exp(np.array([4.0, 0.0])), np.array([[1.0, 4.0], [0.0, 1.0]])) == 0.0
    assert rel(ShearTri.log(np.array([[1.0, 4.0], [0.0, 1.0]])), np.array([4.0, 0.0])) == 0.0
