"""Dual-graph Laplacian and bounded biharmonic weights (thesis sec. 3.4)."""

from __future__ import annotations

import doctest
import itertools

import numpy as np
import pytest
import scipy.sparse as sp

import lieshape.deform.weights as wmod
import lieshape.meshes.dual_laplacian as dlmod
from lieshape.deform.weights import bbw_dual, biharmonic_dual, biharmonic_energy
from lieshape.errors import DegenerateElementError, LieshapeError
from lieshape.meshes.dual_graph import dual_graph
from lieshape.meshes.dual_laplacian import dual_laplacian
from lieshape.shapes import bar, cylinder, tet_bar

# ------------------------------------------------------------------------------------------------- meshes


def equilateral_grid(n=10):
    """Planar grid of equilateral triangles (centroids = circumcentres, so the two-point flux is exact)."""
    ids = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)  # ids[j, i]
    j, i = np.divmod(np.arange((n + 1) ** 2), n + 1)
    V = np.stack([i + 0.5 * j, j * np.sqrt(3) / 2, np.zeros_like(i, dtype=float)], -1).astype(float)
    a, b, c, d = ids[:-1, :-1], ids[:-1, 1:], ids[1:, :-1], ids[1:, 1:]
    F = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([b, d, c], -1).reshape(-1, 3)])
    return V, F


def bcc_tets(n=4):
    """Body-centred-cubic tetrahedra: for each pair of face-adjacent cube centres, 4 tets around the shared square.

    All tets are congruent disphenoids (opposite edges equal), whose centroid is the circumcentre, and the mesh is
    Delaunay, so centroid-to-centroid segments are orthogonal to the shared faces.
    """
    corner = {p: t for t, p in enumerate(itertools.product(range(n + 1), repeat=3))}
    centre = {p: len(corner) + t for t, p in enumerate(itertools.product(range(n), repeat=3))}
    V = np.array([*corner, *(np.array(list(centre)) + 0.5)], dtype=float)
    T = []
    for c in centre:
        for ax in range(3):
            d = list(c)
            d[ax] += 1
            if d[ax] >= n:
                continue
            u, v = [a for a in range(3) if a != ax]
            sq = []
            for du, dv in ((0, 0), (1, 0), (1, 1), (0, 1)):  # corners of the shared square, in order
                q = list(c)
                q[ax] += 1
                q[u] += du
                q[v] += dv
                sq.append(corner[tuple(q)])
            for s in range(4):
                T.append([centre[c], centre[tuple(d)], sq[s], sq[(s + 1) % 4]])
    T = np.array(T)
    P = V[T]
    neg = np.linalg.det(P[:, 1:] - P[:, :1]) < 0
    T[neg] = T[neg][:, [0, 1, 3, 2]]
    return V, T


def patch(C, p, n):
    """The n elements whose centroids are nearest p."""
    return np.argsort(np.linalg.norm(C - np.asarray(p), axis=1))[:n]


def three_patches(V, F):
    C = V[F].mean(axis=1)
    return [patch(C, [0, 0, 0], 2), patch(C, [0.25, 0, 2.0], 2), patch(C, [0, 0, 4.0], 2)]


MESHES = {
    "bar": lambda: bar(segments=(12, 2, 2)),
    "cylinder": lambda: cylinder(rings=10, sectors=8),
    "tet_bar": lambda: tet_bar(segments=(6, 2, 2)),
}


# ------------------------------------------------------------------------------------------------- dual Laplacian


@pytest.mark.parametrize("module", [dlmod, wmod])
def test_doctests(module):
    assert doctest.testmod(module, raise_on_error=False).failed == 0


@pytest.mark.parametrize("name", list(MESHES))
def test_dual_laplacian_structure(name):
    V, F = MESHES[name]()
    L, M = dual_laplacian(V, F)
    m = len(F)
    assert L.shape == M.shape == (m, m)
    assert abs(L - L.T).max() == 0.0  # exactly symmetric
    assert np.abs(L @ np.ones(m)).max() < 1e-12 * abs(L).max()  # rows sum to 0
    off = (L - sp.diags(L.diagonal())).tocsr()
    off.eliminate_zeros()
    assert (off.data > 0).all()  # positive weights off the diagonal: an M-matrix, NSD
    assert ((off != 0).astype(int) != dual_graph(F)).nnz == 0  # the same pairs as dual_graph
    ev = np.linalg.eigvalsh(L.toarray())
    assert ev.max() < 1e-10 * abs(ev).max()  # negative semi-definite
    assert ev[-2] < -1e-6 * abs(ev).max()  # kernel: only the constants (connected mesh)
    vol = {"bar": 2 * (0.25 + 0.5 * 4 * 2), "cylinder": None, "tet_bar": 0.5 * 0.5 * 4}[name]
    if vol is not None:
        assert M.diagonal().sum() == pytest.approx(vol)
    assert (M.diagonal() > 0).all()


def test_dual_laplacian_weight_formula():
    """Edge weight = shared edge length / centroid distance, checked element by element on the bar."""
    V, F = bar(segments=(3, 2, 2))
    L, _ = dual_laplacian(V, F)
    C = V[F].mean(axis=1)
    A = dual_graph(F).tocoo()
    for a, b in zip(A.row, A.col, strict=True):
        shared = np.intersect1d(F[a], F[b])
        assert len(shared) == 2
        expect = np.linalg.norm(V[shared[0]] - V[shared[1]]) / np.linalg.norm(C[a] - C[b])
        assert L[a, b] == pytest.approx(expect, rel=1e-12)


@pytest.mark.parametrize("mesh", [equilateral_grid, bcc_tets])
def test_dual_laplacian_exact_on_linear_functions(mesh):
    V, F = mesh()
    L, _ = dual_laplacian(V, F)
    C = V[F].mean(axis=1)
    u = C @ np.array([0.3, -0.7, 1.1]) + 2.0
    r = L @ u
    interior = np.diff(L.indptr) == F.shape[1] + 1  # all F.shape[1] sides shared: away from the boundary
    assert interior.sum() > len(F) // 4
    assert np.abs(r[interior]).max() < 1e-12
    assert np.abs(r[~interior]).max() > 1e-3  # the boundary is not exact: the check can fail


def test_dual_laplacian_rejects_degenerate():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0]])
    with pytest.raises(DegenerateElementError):
        dual_laplacian(V, np.array([[0, 1, 2], [0, 1, 3]]))
    with pytest.raises(LieshapeError):
        dual_laplacian(V, np.array([[0, 1, 7]]))


# ------------------------------------------------------------------------------------------------- weights


def _qp(V, F, handles):
    P = wmod._Problem(V, F, handles)
    return P, P.Qff, P.B


@pytest.mark.parametrize("name", list(MESHES))
def test_bbw_constraints(name):
    V, F = MESHES[name]()
    hs = three_patches(V, F)
    W = bbw_dual(V, F, hs)
    assert W.shape == (len(F), 3) and W.dtype == np.float64
    for j, h in enumerate(hs):
        assert (W[h, j] == 1.0).all()
        assert (np.delete(W[h], j, axis=1) == 0.0).all()
    assert W.min() >= 0.0 and W.max() <= 1.0
    assert np.abs(W.sum(axis=1) - 1.0).max() < 1e-12


def kkt_violation(V, F, hs, W):
    """Largest violation of the coupled QP's KKT conditions by W, relative to the gradient's size."""
    P, Qff, B = _qp(V, F, hs)
    X = W[P.free]
    G = np.asarray(Qff @ X) + B  # gradient (scaled units); KKT: G_ij + lam_i = alpha_ij >= 0, = 0 where X_ij > 0
    pos = X > 1e-9
    lam = -np.array([G[i, pos[i]].mean() for i in range(len(X))])
    alpha = G + lam[:, None]
    return max(np.abs(alpha[pos]).max(), -alpha[~pos].min(initial=0.0)) / np.abs(G).max()


@pytest.mark.parametrize("name", list(MESHES))
def test_bbw_is_optimal(name):
    """KKT of the coupled QP, and energy <= that of feasible candidates on segments from the optimum."""
    V, F = MESHES[name]()
    hs = three_patches(V, F)
    W = bbw_dual(V, F, hs)
    assert kkt_violation(V, F, hs, W) < 1e-6
    Wb = biharmonic_dual(V, F, hs)
    clipped = np.clip(Wb, 0, 1) / np.clip(Wb, 0, 1).sum(axis=1, keepdims=True)
    assert kkt_violation(V, F, hs, clipped) > 1e-2  # clip-and-renormalise is not the optimum: the check can fail

    def energy(W_):
        return biharmonic_energy(V, F, W_).sum()

    rng = np.random.default_rng(0)
    E0 = energy(W)
    assert energy(clipped) > E0
    rand = rng.random(W.shape) ** 4
    rand /= rand.sum(axis=1, keepdims=True)
    rand[np.concatenate(hs)] = W[np.concatenate(hs)]
    for cand in (clipped, rand, np.roll(W, 1, axis=0)):
        cand = cand.copy()
        cand[np.concatenate(hs)] = W[np.concatenate(hs)]
        for t in (1e-3, 1e-2, 0.1, 1.0):
            Wt = (1 - t) * W + t * cand  # feasible by convexity
            assert energy(Wt) >= E0 - 1e-12 * E0


@pytest.mark.parametrize("solver", ["clarabel", "osqp"])
@pytest.mark.parametrize("active", ["dual-active-set", "primal-active-set"])
def test_bbw_matches_generic_qp_solver(solver, active):
    """Both active-set solvers and a generic QP solver on the whole coupled QP agree (to the latter's accuracy)."""
    pytest.importorskip(solver)
    V, F = bar(segments=(24, 3, 3))  # 612 faces
    hs = three_patches(V, F)
    W = bbw_dual(V, F, hs, solver=active)
    assert biharmonic_dual(V, F, hs).min() < -0.01  # bounds active
    Wg = bbw_dual(V, F, hs, solver=solver)
    assert np.abs(W - Wg).max() < 1e-5
    E, Eg = biharmonic_energy(V, F, W).sum(), biharmonic_energy(V, F, Wg).sum()
    assert E <= Eg * (1 + 1e-9)  # the active-set optimum is no worse
    assert E == pytest.approx(Eg, rel=1e-6)


@pytest.mark.parametrize("name", list(MESHES))
def test_primal_and_dual_active_set_agree(name):
    V, F = MESHES[name]()
    hs = three_patches(V, F)
    Wd = bbw_dual(V, F, hs, solver="dual-active-set")
    Wp = bbw_dual(V, F, hs, solver="primal-active-set")
    assert np.abs(Wd - Wp).max() < 1e-8
    assert np.array_equal(bbw_dual(V, F, hs), Wd)  # few handles: "active-set" is the dual solver
    assert kkt_violation(V, F, hs, Wp) < 1e-6


def single_face_markers(F, k, seed=0):
    """k distinct single-face handles spread over the mesh (deformation transfer: one handle per marker)."""
    return [np.array([f]) for f in np.random.default_rng(seed).choice(len(F), size=k, replace=False)]


def test_many_single_face_handles_match_clarabel():
    """Beyond _DUAL_MAX_HANDLES handles "active-set" runs the primal solver: still the coupled QP's optimum."""
    pytest.importorskip("clarabel")
    V, F = bar(segments=(12, 2, 2))  # 208 faces
    hs = single_face_markers(F, 16)
    assert len(hs) > wmod._DUAL_MAX_HANDLES
    Wb = biharmonic_dual(V, F, hs)
    assert Wb.min() < -0.05  # single-face handles overshoot a lot: the bounds matter
    W = bbw_dual(V, F, hs)
    Wg = bbw_dual(V, F, hs, solver="clarabel")
    assert np.abs(W - Wg).max() < 1e-5
    E, Eg = biharmonic_energy(V, F, W).sum(), biharmonic_energy(V, F, Wg).sum()
    assert E <= Eg * (1 + 1e-9)
    assert kkt_violation(V, F, hs, W) < 1e-6
    assert np.abs(bbw_dual(V, F, hs, solver="dual-active-set") - W).max() < 1e-8
    for j, h in enumerate(hs):
        assert W[h[0], j] == 1.0 and (np.delete(W[h[0]], j) == 0.0).all()
    assert W.min() >= 0.0 and np.abs(W.sum(axis=1) - 1.0).max() < 1e-12


def test_many_handles_on_tets():
    V, T = tet_bar(segments=(6, 2, 2))
    hs = single_face_markers(T, 16, seed=1)
    W = bbw_dual(V, T, hs, solver="primal-active-set")
    assert kkt_violation(V, T, hs, W) < 1e-6
    assert np.abs(bbw_dual(V, T, hs, solver="dual-active-set") - W).max() < 1e-8


def test_dual_hands_over_to_primal_when_working_set_grows(monkeypatch):
    V, F = MESHES["cylinder"]()
    hs = three_patches(V, F)
    W = bbw_dual(V, F, hs)
    calls = []
    real = wmod.solve_primal
    monkeypatch.setattr(wmod, "solve_primal", lambda *a, **kw: calls.append(1) or real(*a, **kw))
    monkeypatch.setattr(wmod, "_DUAL_MAX_ENTRIES", 3)
    assert np.abs(bbw_dual(V, F, hs) - W).max() < 1e-8
    assert calls  # the primal solver finished the job
    calls.clear()
    bbw_dual(V, F, hs, solver="dual-active-set")  # named explicitly: no cap, no hand-over
    assert not calls


def test_primal_result_is_kkt_checked(monkeypatch):
    V, F = MESHES["bar"]()
    hs = three_patches(V, F)
    real = wmod.solve_primal

    def perturbed(*a, **kw):
        X, A = real(*a, **kw)
        X = X.copy()
        X[:, 0] += 1e-4
        X[:, 1] -= 1e-4  # rows still sum to one, but no longer stationary
        return X, A

    monkeypatch.setattr(wmod, "solve_primal", perturbed)
    with pytest.raises(LieshapeError, match="KKT"):
        bbw_dual(V, F, hs, solver="primal-active-set")


def test_primal_gives_up_after_max_iter(monkeypatch):
    import lieshape.deform._bbw_primal as pmod

    V, F = MESHES["bar"]()
    monkeypatch.setattr(pmod, "MAX_ITER", 1)
    with pytest.raises(LieshapeError, match="did not converge"):
        bbw_dual(V, F, three_patches(V, F), solver="primal-active-set")


def test_primal_start_support_is_bounded():
    import lieshape.deform._bbw_primal as pmod

    rng = np.random.default_rng(0)
    X0 = rng.random((50, 40)) * 0.02  # every entry positive: the support must still be thinned
    S = pmod.start_support(X0)
    assert S.sum() <= pmod.START_MEAN_SUPPORT * 50
    assert S[np.arange(50), X0.argmax(axis=1)].all()


def test_bbw_versus_biharmonic():
    V, F = MESHES["bar"]()
    hs = three_patches(V, F)
    W, Wb = bbw_dual(V, F, hs), biharmonic_dual(V, F, hs)
    assert Wb.min() < -0.01  # the unconstrained weights leave [0, 1] ...
    assert W.min() >= 0.0  # ... the bounded ones do not
    assert np.abs(Wb.sum(axis=1) - 1).max() < 1e-9  # partition of unity holds without being imposed
    for j, h in enumerate(hs):
        assert (Wb[h, j] == 1.0).all()
    E, Eb = biharmonic_energy(V, F, W).sum(), biharmonic_energy(V, F, Wb).sum()
    assert Eb < E  # the bounds cost energy: biharmonic is the minimiser without them
    # where the biharmonic weights are feasible already, both coincide
    V2, F2 = bar(segments=(12, 2, 2))
    z = V2[F2].mean(axis=1)[:, 2]
    ends = [np.flatnonzero(z < 0.01), np.flatnonzero(z > 3.99)]
    assert np.abs(bbw_dual(V2, F2, ends) - biharmonic_dual(V2, F2, ends)).max() < 1e-12


def test_bbw_monotone_along_bar():
    V, F = bar(segments=(16, 2, 2))
    z = V[F].mean(axis=1)[:, 2]
    C = V[F].mean(axis=1)
    hs = [patch(C, [0, 0, 0], 1), patch(C, [0, 0, 4], 1)]  # two single faces at the end centres
    W = bbw_dual(V, F, hs)
    side = (z > 0.01) & (z < 3.99)
    zs = np.round(z[side] * 4) / 4  # slices of one segment
    means = np.array([W[side, 0][zs == s].mean() for s in np.unique(zs)])
    assert (np.diff(means) < 0).all()  # w_1 decreases along z ...
    assert np.corrcoef(z, W[:, 0])[0, 1] < -0.95  # ... monotone-ish face by face
    assert np.allclose(W[:, 0] + W[:, 1], 1.0)


def test_active_set_with_tiny_green_cache(monkeypatch):
    """Evicting Green's functions and adding one entry at a time changes the path, not the optimum."""
    V, F = MESHES["cylinder"]()
    hs = three_patches(V, F)
    W = bbw_dual(V, F, hs)
    monkeypatch.setattr(wmod, "_GREEN_CACHE", 8)
    monkeypatch.setattr(wmod, "_MAX_ADD", 1)
    assert np.abs(bbw_dual(V, F, hs) - W).max() < 1e-9


def test_k1_is_one():
    V, F = MESHES["bar"]()
    W = bbw_dual(V, F, [np.array([3, 4])])
    assert W.shape == (len(F), 1) and (W == 1.0).all()
    assert (biharmonic_dual(V, F, [np.array([3])]) == 1.0).all()


def test_tets():
    V, T = tet_bar(segments=(8, 2, 2))
    z = V[T].mean(axis=1)[:, 2]
    hs = [np.flatnonzero(z < 0.25), patch(V[T].mean(axis=1), [0.25, 0, 2], 3), np.flatnonzero(z > 3.75)]
    W = bbw_dual(V, T, hs)
    assert W.shape == (len(T), 3)
    assert W.min() >= 0 and np.abs(W.sum(axis=1) - 1).max() < 1e-12
    for j, h in enumerate(hs):
        assert (W[h, j] == 1).all()
    assert biharmonic_dual(V, T, hs).min() < 0  # the bounds are active here, so this exercised the QP


def test_cache(tmp_path, monkeypatch):
    V, F = MESHES["bar"]()
    hs = three_patches(V, F)
    W1 = bbw_dual(V, F, hs, cache_dir=tmp_path)
    files = list(tmp_path.iterdir())
    assert len(files) == 1 and files[0].name.startswith("bbw_dual-") and files[0].suffix == ".npz"
    monkeypatch.setattr(wmod, "_bbw", lambda *a: pytest.fail("cache not used"))
    W2 = bbw_dual(V, F, [h[::-1] for h in hs], cache_dir=tmp_path)  # same sets, other order: same key
    assert np.array_equal(W1, W2)
    assert len(list(tmp_path.iterdir())) == 1
    with np.load(files[0]) as z:
        assert np.array_equal(z["W"], W1)
    monkeypatch.undo()
    biharmonic_dual(V, F, hs, cache_dir=tmp_path)  # another method: another file
    bbw_dual(V, F, hs[:2], cache_dir=tmp_path)  # other handles: another file
    assert len(list(tmp_path.iterdir())) == 3
    files[0].write_bytes(b"garbage")  # a corrupt file is recomputed and replaced
    assert np.array_equal(bbw_dual(V, F, hs, cache_dir=tmp_path), W1)


def test_bad_handles():
    V, F = MESHES["bar"]()
    for hs in ([], [np.array([], dtype=int)], [np.array([0, 1]), np.array([1, 2])], [np.array([len(F)])]):
        with pytest.raises(LieshapeError):
            bbw_dual(V, F, hs)
    with pytest.raises(LieshapeError):
        bbw_dual(V, F, [np.array([0]), np.array([5])], solver="magic")
    # a second, disjoint copy of the bar has no handle: its weights are undetermined
    V2 = np.concatenate([V, V + [5.0, 0, 0]])
    F2 = np.concatenate([F, F + len(V)])
    with pytest.raises(LieshapeError, match="no handle"):
        bbw_dual(V2, F2, [np.array([0]), np.array([5])])


def test_cleanup_refuses_large_violations():
    X = np.array([[0.5, 0.5], [1.0 + 1e-3, -1e-3]])
    with pytest.raises(LieshapeError, match="violates"):
        wmod._clean(X)
    Y = wmod._clean(np.array([[0.5 + 1e-9, 0.5], [1.0, -1e-9]]))
    assert Y.min() == 0.0 and np.abs(Y.sum(axis=1) - 1).max() < 1e-15


def test_working_set_system_by_cg_matches_the_dense_solve(monkeypatch):
    """The preconditioned CG of the dual working-set system gives the dense Cholesky's multipliers."""
    from lieshape.linalg.green import GreenFunctions

    V, F = MESHES["cylinder"]()
    P = wmod._Problem(V, F, three_patches(V, F))
    X, A = wmod._solve_active_set(P.Qff, P.B)
    Fi, Fj = np.nonzero(A.T > 0)[::-1]  # the final working set, sorted by column
    assert len(Fi) > 50 and len(np.unique(Fj)) > 1
    green = GreenFunctions(P.Qff)
    X0 = green.solve(-P.B)
    r = -X0[Fi, Fj]
    a_cg = wmod._working_set_multipliers(green, Fi, Fj, r, P.k)
    K = green.rows(Fi) * ((Fj[:, None] == Fj[None, :]) - 1.0 / P.k)
    a_ref = np.linalg.solve(K, r)
    assert np.abs(a_cg - a_ref).max() <= 1e-8 * np.abs(a_ref).max()
    monkeypatch.setattr(wmod, "_CG_MAX_ITER", 0)  # CG "stalls": the dense fallback
    assert np.abs(wmod._working_set_multipliers(green, Fi, Fj, r, P.k) - a_ref).max() <= 1e-8 * np.abs(a_ref).max()


def test_dual_active_set_with_dense_solves_reaches_the_same_optimum(monkeypatch):
    V, F = MESHES["cylinder"]()
    hs = three_patches(V, F)
    W = bbw_dual(V, F, hs, solver="dual-active-set")
    monkeypatch.setattr(wmod, "_CG_MAX_ITER", 0)
    monkeypatch.setattr(wmod, "_CG_TOL_LOOSE", 1e-13)
    assert np.abs(bbw_dual(V, F, hs, solver="dual-active-set") - W).max() < 1e-9


def test_dual_active_set_rows_sum_to_one_beyond_the_solves_accuracy():
    """The solves' rows sum to 1 only to the conditioning of Q_ff (1e-9 here, 1.3e-7 on a 100k-face bar, which failed
    the KKT check with two patch handles); the dual solver's X sums to 1 to rounding."""
    from lieshape.linalg.green import GreenFunctions

    V, F = bar(segments=(60, 6, 6))
    C = V[F].mean(axis=1)
    hi = C.max(axis=0)
    P = wmod._Problem(V, F, [patch(C, [hi[0], 0.5, 0.0], 3), patch(C, [hi[0], 0.5, 1.0], 3)])
    X0 = GreenFunctions(P.Qff).solve(-P.B)
    assert np.abs(X0.sum(axis=1) - 1).max() > 1e-11  # what the solves give
    X, A = wmod._solve_active_set(P.Qff, P.B)
    assert (A > 0).sum() > 20
    assert np.abs(X.sum(axis=1) - 1).max() < 1e-13
    wmod._check_kkt(P.Qff, P.B, X, A)


@pytest.mark.parametrize("refactor", [10.0, 0.0])
def test_column_factors_follow_the_working_set(monkeypatch, refactor):
    """The preconditioner's per-column Cholesky factors, updated (entries deleted by rank-1 updates, appended by a
    Schur complement) or refactored as the working set changes, factor (1 - 1/k) G_{W_j W_j} in their own order."""
    from lieshape.linalg.green import GreenFunctions

    monkeypatch.setattr(wmod, "_REFACTOR", refactor)  # 10: always updated in place; 0: always afresh
    V, F = MESHES["bar"]()
    P = wmod._Problem(V, F, three_patches(V, F))
    g = GreenFunctions(P.Qff)
    Ginv = np.linalg.inv(P.Qff.toarray())
    n, k = P.Qff.shape[0], P.k
    rng = np.random.default_rng(5)
    cf = wmod._ColumnFactors(k)
    W = set()
    for it in range(5):
        W = {w for w in W if rng.random() > 0.15}  # some leave ...
        while len(W) < 30 + 8 * it:  # ... and more join
            W.add((int(rng.integers(n)), int(rng.integers(k))))
        Fi, Fj = np.array(sorted(W, key=lambda w: (w[1], w[0]))).T
        E = np.unique(Fi)
        blocks = cf.factors(g.rows(E, lower=True), E, Fi, Fj)
        assert sum(e - s for s, e, _, _ in blocks) == len(Fi)
        for s, e, order, U in blocks:
            ids = Fi[s:e][order]
            assert sorted(ids) == sorted(Fi[s:e])
            B = (1 - 1 / k) * Ginv[np.ix_(ids, ids)]
            R = np.triu(U)
            assert np.abs(R.T @ R - B).max() <= 1e-10 * np.abs(B).max()
