"""libigl ARAP baseline (lieshape.deform.arap), deformation metrics and the Botsch & Sorkine survey loader."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from lieshape.errors import LieshapeError
from lieshape.io.data import data_dir

igl = pytest.importorskip("igl")

from lieshape.bench.survey import SURVEY_MODELS, load_survey, survey_constraints, survey_dir  # noqa: E402
from lieshape.deform import metrics as M  # noqa: E402
from lieshape.deform.arap import ArapDeformer, arap_deform  # noqa: E402

DATA = data_dir()
SURVEY = DATA / "survey"


# --------------------------------------------------------------------------------------------------- meshes


def grid(nx=12, ny=4, h=1.0):
    """Planar triangle grid in z = 0; cell (i, j) split along the (i+1, j)-(i, j+1) diagonal, so the corner
    vertex 0 lies in one triangle only. Vertex index = j * (nx + 1) + i."""
    i, j = np.meshgrid(np.arange(nx + 1), np.arange(ny + 1))
    V = np.stack([i.ravel() * h, j.ravel() * h, np.zeros(i.size)], axis=1)
    idx = lambda a, b: b * (nx + 1) + a  # noqa: E731
    F = []
    for a, b in itertools.product(range(nx), range(ny)):
        F.append([idx(a, b), idx(a + 1, b), idx(a, b + 1)])
        F.append([idx(a + 1, b), idx(a + 1, b + 1), idx(a, b + 1)])
    return V, np.array(F, dtype=np.int64)


def tube(n_around=12, n_along=16, radius=1.0, length=8.0):
    """Open cylinder of triangles along z (a bar to twist and bend)."""
    t = 2 * np.pi * np.arange(n_around) / n_around
    z = np.linspace(0.0, length, n_along + 1)
    V = np.array([[radius * np.cos(a), radius * np.sin(a), zz] for zz in z for a in t])
    F = []
    for k in range(n_along):
        for a in range(n_around):
            p, q = k * n_around + a, k * n_around + (a + 1) % n_around
            F += [[p, q, p + n_around], [q, q + n_around, p + n_around]]
    return V, np.array(F, dtype=np.int64)


def tet_box(nx=6, ny=2, nz=2):
    """Box of unit cubes, each split into 6 positively oriented tets (Kuhn triangulation)."""
    P = np.array(list(itertools.product(range(nx + 1), range(ny + 1), range(nz + 1))), dtype=float)
    index = {tuple(p): k for k, p in enumerate(P.astype(int))}
    T = []
    for c in itertools.product(range(nx), range(ny), range(nz)):
        for perm in itertools.permutations(range(3)):
            path, cur = [np.array(c)], np.array(c)
            for ax in perm:
                cur = cur + np.eye(3, dtype=int)[ax]
                path.append(cur)
            T.append([index[tuple(p)] for p in path])
    T = np.array(T, dtype=np.int64)
    vol = M._signed_measure(P, T)
    T[vol < 0] = T[vol < 0][:, [1, 0, 2, 3]]
    return P, T


def rotation(axis, angle):
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


RIGID = [
    (rotation([1, 2, 3], 0.7), np.array([3.0, -1.0, 2.0])),
    (rotation([0, 0, 1], np.pi), np.array([0.0, 5.0, 0.0])),  # a half turn is no flip
    (rotation([1, 0, 0], np.pi), np.zeros(3)),
]
MESHES = {"grid": grid, "tube": tube, "tets": tet_box}


# --------------------------------------------------------------------------------------------------- metrics


@pytest.mark.parametrize("mesh", MESHES)
def test_cotangent_weights_match_libigl(mesh):
    V, F = MESHES[mesh]()
    V = V + 0.05 * np.random.default_rng(0).standard_normal(V.shape) * (F.shape[1] == 4)
    w = M.cotangent_weights(V, F)
    pairs = M.TRI_EDGES if F.shape[1] == 3 else M.TET_EDGES
    L = np.zeros((len(V), len(V)))
    np.add.at(L, (F[:, pairs[:, 0]], F[:, pairs[:, 1]]), w)
    L = L + L.T
    L -= np.diag(L.sum(axis=1))
    assert np.abs(L - igl.cotmatrix(V, F).toarray()).max() < 1e-12


@pytest.mark.parametrize("mesh", MESHES)
@pytest.mark.parametrize("R, t", RIGID)
def test_rigid_motion_is_zero(mesh, R, t):
    V, F = MESHES[mesh]()
    W = V @ R.T + t
    energies = ("spokes_and_rims", "elements") if F.shape[1] == 3 else ("elements",)
    for energy in energies:
        assert M.arap_energy(V, W, F, energy) < 1e-20
    assert M.flipped_fraction(V, W, F) == 0.0
    assert M.flipped_fraction(V, W, F, "neighbours") == 0.0
    lo, hi = M.area_ratio(V, W, F)
    assert abs(lo - 1) < 1e-12 and abs(hi - 1) < 1e-12


@pytest.mark.parametrize("mesh", MESHES)
def test_energy_positive_and_scale_free(mesh):
    V, F = MESHES[mesh]()
    rng = np.random.default_rng(1)
    W = V * np.array([1.3, 1.0, 0.9]) + 0.05 * rng.standard_normal(V.shape)
    e = M.arap_energy(V, W, F)
    assert e > 1e-3
    for s in (1e-3, 7.0, 1e4):
        assert abs(M.arap_energy(s * V, s * W, F) - e) < 1e-9 * e
    R, t = RIGID[0]
    assert abs(M.arap_energy(V, W @ R.T + t, F) - e) < 1e-9 * e  # rotating the result changes nothing
    lo, hi = M.area_ratio(V, 2.0 * V, F)
    d = F.shape[1] - 1
    assert abs(lo - 2.0**d) < 1e-12 and abs(hi - 2.0**d) < 1e-12


def test_stretch_energy_value():
    """Elements energy of a uniform stretch J = diag(1.2, 1, 1) of a tet box: ||J - I||^2 / 3."""
    V, T = tet_box()
    assert abs(M.arap_energy(V, V * [1.2, 1, 1], T) - 0.04 / 3) < 1e-12


def test_inverted_triangle_counted():
    V, F = grid()
    W = V.copy()
    W[0] = [0.8, 0.8, 0.0]  # the corner vertex crosses its opposite edge: only face 0 folds over
    for R, t in RIGID:
        Wr = W @ R.T + t
        for mode in ("rotation", "neighbours"):
            flipped = M.flipped_elements(V, Wr, F, mode)
            assert flipped.sum() == 1 and flipped[0], mode
            assert M.flipped_fraction(V, Wr, F, mode) == 1 / len(F)
    assert M.report(V, W, F, [0], W[[0]], 0.0)["flipped_count"] == 1


def test_tet_with_negative_volume_counted():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, -1]], dtype=float)
    T = np.array([[0, 1, 2, 3], [0, 2, 1, 4]])
    assert (M._signed_measure(V, T) > 0).all()
    W = V.copy()
    W[3] = [0.1, 0.1, -0.5]  # apex of tet 0 pushed through the shared face
    for R, t in RIGID:
        Wr = W @ R.T + t
        assert M.flipped_elements(V, Wr, T).tolist() == [True, False]
        assert M.flipped_fraction(V, Wr, T) == 0.5
        assert M.area_ratio(V, Wr, T)[0] < 0  # signed volume ratio
    P, Tb = tet_box()
    assert M.flipped_fraction(P, P * [-1, 1, 1], Tb) == 1.0  # a mirror inverts every tet


def test_report_and_handle_error():
    V, F = grid()
    W = V * 1.1
    h = np.array([0, 5])
    r = M.report(V, W, F, h, V[h], 0.25)
    assert set(r) == {
        "elements", "n_elements", "arap_energy_rel", "flipped_pct", "flipped_count",
        "area_ratio_min", "area_ratio_max", "handle_error_rel_bbox", "time_s",
    }  # fmt: skip
    assert r["time_s"] == 0.25 and r["flipped_pct"] == 0.0
    assert abs(r["handle_error_rel_bbox"] - 0.1 * np.linalg.norm(V[5]) / M.bbox_diagonal(V)) < 1e-12
    P, T = tet_box()
    assert "volume_ratio_min" in M.report(P, P, T, [0], P[[0]], 0.0)


def test_metric_input_errors():
    V, F = grid()
    with pytest.raises(LieshapeError, match="differ in shape"):
        M.arap_energy(V, V[:-1], F)
    with pytest.raises(LieshapeError, match="must lie in"):
        M.flipped_fraction(V, V, F + len(V))
    with pytest.raises(LieshapeError, match="spokes_and_rims"):
        M.arap_energy(V, V, F, energy="rims")
    P, T = tet_box()
    with pytest.raises(LieshapeError, match="'elements'"):
        M.arap_energy(P, P, T, energy="spokes_and_rims")
    with pytest.raises(LieshapeError, match=r"\(2, 3\)"):
        M.handle_error(V, [0, 1], V[:3], V)


# --------------------------------------------------------------------------------------------------- ARAP


def _bend_tube():
    V, F = tube()
    fixed = np.flatnonzero(V[:, 2] < 1e-9)
    handle = np.flatnonzero(V[:, 2] > V[:, 2].max() - 1e-9)
    R = rotation([1, 0, 0], np.pi / 2)
    c = V[handle].mean(axis=0)
    b = np.concatenate([fixed, handle])
    bc = np.concatenate([V[fixed], (V[handle] - c) @ R.T + c + [0, 3.0, -2.0]])
    return V, F, b, bc


def _twist_box():
    V, T = tet_box()
    fixed = np.flatnonzero(V[:, 0] == 0)
    handle = np.flatnonzero(V[:, 0] == V[:, 0].max())
    c = V[handle].mean(axis=0)
    b = np.concatenate([fixed, handle])
    bc = np.concatenate([V[fixed], (V[handle] - c) @ rotation([1, 0, 0], 2.0).T + c])
    return V, T, b, bc


@pytest.mark.parametrize("case", [_bend_tube, _twist_box])
def test_arap_lands_handles_and_lowers_energy(case):
    V, F, b, bc = case()
    U = arap_deform(V, F, b, bc, iterations=10)
    assert M.handle_error(U, b, bc, V) <= 1e-9
    naive = V.copy()
    naive[b] = bc
    e = M.arap_energy(V, U, F)
    assert np.isfinite(U).all() and e < 0.5 * M.arap_energy(V, naive, F)
    assert e < M.arap_energy(V, arap_deform(V, F, b, bc, iterations=1), F)  # local-global descends


def test_arap_other_energies_and_identity():
    V, F, b, bc = _bend_tube()
    for energy in ("spokes", "elements"):
        U = arap_deform(V, F, b, bc, energy=energy)
        assert M.handle_error(U, b, bc, V) <= 1e-9
    U = arap_deform(V, F, b, V[b])  # handles at rest: the rest mesh is the minimum
    # libigl fits rotations with polar_svd3x3 (a single-precision 3x3 SVD): the rest mesh comes back to ~1e-7
    assert np.abs(U - V).max() < 1e-5 * M.bbox_diagonal(V)


def test_deformer_cold_and_warm():
    V, F, b, bc = _bend_tube()
    cold = ArapDeformer(V, F, b, iterations=5)
    U1 = cold.update(bc)
    assert np.array_equal(cold.update(bc), U1)  # cold: always from the rest mesh
    warm = ArapDeformer(V, F, b, iterations=5, warm=True)
    assert np.array_equal(warm.update(bc), U1)  # first call starts from the rest mesh too
    U2 = warm.update(bc)  # then from the previous result: 10 iterations in all
    assert M.arap_energy(V, U2, F) < M.arap_energy(V, U1, F)
    assert np.abs(warm.update(bc, warm=False) - U1).max() == 0.0
    assert cold.iteration_time(bc, repeats=2) > 0 and cold.precompute_seconds > 0
    assert cold.last_solve_seconds > 0
    assert np.array_equal(cold.update(bc), U1)  # timing left the state alone


def test_deformer_unused_vertex_and_duplicates():
    V, F = grid(6, 2)
    V = np.vstack([V, [[50.0, 50.0, 50.0]]])
    b = np.array([0, 1, 6, len(V) - 1, 1])
    bc = V[b] + [0, 0, 0.5]
    U = arap_deform(V, F, b, bc)
    assert M.handle_error(U, b, bc, V) <= 1e-9 and np.isfinite(U).all()
    bc[-1] += 1.0
    with pytest.raises(LieshapeError, match="listed twice"):
        arap_deform(V, F, b, bc)


def test_arap_input_errors():
    V, F = grid()
    with pytest.raises(LieshapeError, match="must lie in"):
        ArapDeformer(V, F, [0, len(V)])
    with pytest.raises(LieshapeError, match="must lie in"):
        ArapDeformer(V, F + 1, [0])
    with pytest.raises(LieshapeError, match=r"must be \(2, 3\)"):
        ArapDeformer(V, F, [0, 1]).update(V[:3])
    with pytest.raises(LieshapeError, match=r"\(n, 3\)"):
        ArapDeformer(V[:, :2], F, [0])
    with pytest.raises(LieshapeError, match="at least one handle"):
        ArapDeformer(V, F, [])
    with pytest.raises(LieshapeError, match="iterations"):
        ArapDeformer(V, F, [0], iterations=0)
    with pytest.raises(LieshapeError, match="energy"):
        ArapDeformer(*tet_box(), [0], energy="spokes_and_rims")
    V2 = np.vstack([V, V + [100.0, 0, 0]])
    F2 = np.vstack([F, F + len(V)])
    with pytest.raises(LieshapeError, match="no handle vertex") as info:
        ArapDeformer(V2, F2, [0, 1])
    assert "\n" not in str(info.value)


# --------------------------------------------------------------------------------------------------- survey

needs_survey = pytest.mark.data("survey/bar.off", "survey/cactus.off", "survey/cylinder.off")


@needs_survey
@pytest.mark.parametrize("name", SURVEY_MODELS)
def test_survey_arap_metrics(name):
    s = load_survey(name, DATA)
    n = len(s["V"])
    assert s["F"].shape[1] == 3 and len(s["status"]) == n
    assert len(s["fixed"]) + len(s["free"]) + len(s["handle"]) == n and len(s["handle"]) and len(s["fixed"])
    diag = M.bbox_diagonal(s["V"])
    # the survey's own result puts the handles where our reading of X.def does (file precision)
    assert np.abs(s["laplacian_result"][s["handle"]] - s["handle_positions"]).max() < 1e-5 * diag
    b, bc = survey_constraints(s)
    arap = ArapDeformer(s["V"], s["F"], b, iterations=10)
    U = arap.update(bc)
    r = M.report(s["V"], U, s["F"], b, bc, arap.last_solve_seconds)
    assert all(np.isfinite(v) for k, v in r.items() if k != "elements")
    assert r["handle_error_rel_bbox"] <= 1e-9
    assert 0 <= r["flipped_pct"] < 1.0 and 0 < r["area_ratio_min"] <= r["area_ratio_max"]
    lap = M.arap_energy(s["V"], s["laplacian_result"], s["F"])
    assert 0 < r["arap_energy_rel"] < lap  # ARAP is more rigid than the linear Laplacian edit


@needs_survey
def test_survey_paths_and_errors(tmp_path, monkeypatch):
    assert survey_dir(DATA) == survey_dir(SURVEY) == SURVEY
    monkeypatch.setenv("LIESHAPE_DATA", str(DATA))
    assert survey_dir() == SURVEY  # the default folder (this once failed: its argument shadowed io.data.data_dir)
    assert np.array_equal(load_survey("bar")["V"], load_survey("bar", DATA)["V"])
    with pytest.raises(LieshapeError, match="unknown survey model"):
        load_survey("horse", DATA)
    with pytest.raises(LieshapeError, match="no such file"):
        load_survey("bar", tmp_path)


@needs_survey
def test_the_deformation_scenarios_include_the_survey_cases(monkeypatch):
    """The comparison (``lieshape compare deform``) runs the survey's cactus, bar and cylinder when the data is there:
    a loader error once dropped them silently."""
    from lieshape.bench.scenarios import all_scenarios, survey

    monkeypatch.setenv("LIESHAPE_DATA", str(DATA))
    names = [c[0] for c in all_scenarios()]
    assert {"survey cactus", "survey bar", "survey cylinder"} <= set(names)
    monkeypatch.setenv("LIESHAPE_DATA", "/nonexistent")
    assert survey("bar") is None  # missing data: skipped, not an error
