"""Deformation transfer and pose transfer (thesis ch. 4): exactness, the fused kernel, markers, Alg. 4, Sumner, CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.spatial.distance import cdist

from lieshape import shapes
from lieshape.cli.main import main
from lieshape.errors import LieshapeError
from lieshape.groups.se3 import so3_exp
from lieshape.io.data import data_dir
from lieshape.io.meshes import read_mesh, write_mesh
from lieshape.transfer import (
    Correspondence,
    Markers,
    SumnerTransfer,
    make_transfer,
    marker_correspondence,
    match_weights,
    read_markers,
    vertex_faces,
)
from lieshape.transfer.deformation_transfer import fit_similarity
from lieshape.transfer.frame_relative import MODES, FrameRelative, reference_corners

ROT = so3_exp(np.array([0.3, -1.2, 0.7]))
SUMNER = data_dir() / "sumner"
needs_sumner = pytest.mark.data("sumner/horse_camel.cons", "sumner/horse-gallop", "sumner/camel_ref.obj")


def similarity(X):
    return 1.7 * X @ ROT.T + np.array([1.0, 2.0, -3.0])


def diag(V):
    return float(np.linalg.norm(V.max(0) - V.min(0)))


def tri_mesh():
    return shapes.bar(segments=(12, 3, 3))


def tet_mesh():
    return shapes.tet_bar(segments=(8, 2, 2))


def pose_of(V, seed=0):
    rng = np.random.default_rng(seed)
    return shapes.twist(shapes.bend(V, 1.2), 2.5) + np.array([0.3, -0.2, 0.1]) + 0.004 * rng.normal(size=V.shape)


MESHES = [pytest.param(tri_mesh, id="triangles"), pytest.param(tet_mesh, id="tets")]


# ------------------------------------------------------------------------------------------- the fused kernel


@pytest.mark.parametrize("mesh", MESHES)
@pytest.mark.parametrize("mode", MODES)
def test_kernel_matches_group_operations(mesh, mode):
    V, F = mesh()
    rng = np.random.default_rng(1)
    Q = V * np.array([1.3, 0.8, 1.1]) + 0.01 * rng.normal(size=V.shape)
    P1 = pose_of(V)
    fr = FrameRelative(V[F], Q[F], mode)
    ref = reference_corners(V[F], P1[F], Q[F], mode)
    assert np.abs(fr.corners(P1, F) - ref).max() < 1e-12 * diag(V)
    assert np.abs(fr._numpy(P1[F]) - ref).max() < 1e-12 * diag(V)


# ------------------------------------------------------------------------------------------- exactness


@pytest.mark.parametrize("mesh", MESHES)
@pytest.mark.parametrize("method", ["lie", "rotation-only", "sumner"])
def test_identity_transfer_gives_target_back(mesh, method):
    V, F = mesh()
    Q = V * np.array([1.2, 0.7, 1.0]) + 0.3
    tr = make_transfer(method, V, F, Q, F)
    assert np.abs(tr(V) - Q).max() < 1e-9 * diag(Q)


@pytest.mark.parametrize("mesh", MESHES)
@pytest.mark.parametrize("method", ["lie", "sumner"])
def test_target_equal_to_source_reproduces_poses(mesh, method):
    V, F = mesh()
    tr = make_transfer(method, V, F, V, F)
    for seed in range(2):
        P1 = pose_of(V, seed)
        assert np.abs(tr(P1) - P1).max() < 1e-9 * diag(V)


@pytest.mark.parametrize("mesh", MESHES)
def test_similar_target_gets_the_similar_poses(mesh):
    V, F = mesh()
    tr = make_transfer("lie", V, F, similarity(V), F)
    P1 = pose_of(V)
    assert np.abs(tr(P1) - similarity(P1)).max() < 1e-9 * diag(similarity(V))


def test_sumner_is_not_rotation_equivariant():
    """The control: Sumner's world-space gradients do not give the rotated copy (the Lie transfer does)."""
    V, F = tri_mesh()
    P1 = pose_of(V)
    X = make_transfer("sumner", V, F, similarity(V), F)(P1)
    assert np.abs(X - similarity(P1)).max() > 0.05 * diag(similarity(V))


def test_rotation_only_drops_the_stretch():
    """The ablation keeps the target's shear and scale: a rigid pose is carried exactly, a stretch mostly not."""
    V, F = tri_mesh()
    R = so3_exp(np.array([0.2, 0.5, -1.0]))
    rigid = V @ R.T + 1.0
    assert np.abs(make_transfer("rotation-only", V, F, V, F)(rigid) - rigid).max() < 1e-9 * diag(V)
    stretched = V * np.array([1.0, 1.0, 1.5])  # 50 % longer: 2 units of the 4-unit bar
    X = make_transfer("rotation-only", V, F, V, F)(stretched)
    X = X - X.mean(0) + V.mean(0)
    assert np.abs(X - V).max() < 0.1  # measured 0.074: only the Gram-Schmidt frames' tilt gets through
    lie = make_transfer("lie", V, F, V, F)(stretched)
    assert np.abs(lie - stretched).max() < 1e-9 * diag(V)


@pytest.mark.parametrize("mesh", MESHES)
def test_pose_transfer_exactness(mesh):
    V, F = mesh()
    Q = V * np.array([1.2, 0.7, 1.0]) + 0.01 * np.sin(3 * V)
    tr = make_transfer("lie", V, F, Q, F, pose=True)
    assert np.abs(tr(V) - Q).max() < 1e-9 * diag(Q)  # the reference pose: the target reference
    # a pose that is a similarity copy h of the source reference: h in the references' fitted frame g, g h g^-1 Q
    R, sigma, shift = fit_similarity(V, Q)
    g = lambda X: sigma * X @ R.T + shift  # noqa: E731
    g_inv = lambda X: ((X - shift) @ R) / sigma  # noqa: E731
    assert np.abs(tr(similarity(V)) - g(similarity(g_inv(Q)))).max() < 1e-9 * diag(Q)
    P1 = pose_of(V)
    assert np.abs(make_transfer("lie", V, F, V, F, pose=True)(P1) - P1).max() < 1e-9 * diag(V)


@pytest.mark.parametrize("mesh", MESHES)
def test_pose_transfer_onto_a_similar_copy_gives_the_similar_poses(mesh):
    """Target reference = a turned, scaled, moved copy of the source reference: the same copy of every pose."""
    V, F = mesh()
    tr = make_transfer("lie", V, F, similarity(V), F, pose=True)
    for seed in range(2):
        P1 = pose_of(V, seed)
        assert np.abs(tr(P1) - similarity(P1)).max() < 1e-9 * diag(similarity(V))
    # and the equivariance composes: a copy of a non-similar target gets the copies of that target's poses
    Q = V * np.array([1.2, 0.7, 1.0]) + 0.01 * np.sin(3 * V)
    P1 = pose_of(V)
    moved = make_transfer("lie", V, F, similarity(Q), F, pose=True)(P1)
    assert np.abs(moved - similarity(make_transfer("lie", V, F, Q, F, pose=True)(P1))).max() < 1e-9 * diag(moved)


def test_fit_similarity_recovers_a_similarity():
    rng = np.random.default_rng(5)
    a = rng.normal(size=(30, 3))
    R, sigma, shift = fit_similarity(a, similarity(a))
    np.testing.assert_allclose(R, ROT, atol=1e-12)
    assert abs(sigma - 1.7) < 1e-12 and np.allclose(shift, [1.0, 2.0, -3.0], atol=1e-12)


@needs_sumner
def test_real_mesh_similarity_copy():
    """The horse gallop onto a turned, scaled, moved copy of the horse: the copy of every pose."""
    d = data_dir() / "sumner" / "horse-gallop"
    V0, F = read_mesh(d / "horse-gallop-rest.obj")
    tr = make_transfer("lie", V0, F, similarity(V0), F)
    for name in ("0005.obj", "0030.obj"):
        P1, _ = read_mesh(d / name)
        assert np.abs(tr(P1) - similarity(P1)).max() < 1e-9 * diag(similarity(V0))


@needs_sumner
def test_real_mesh_pose_transfer_onto_a_similar_copy():
    """Gallop poses pose-transferred onto a turned, scaled, moved copy of the horse: the copy of every pose."""
    d = data_dir() / "sumner" / "horse-gallop"
    V0, F = read_mesh(d / "horse-gallop-rest.obj")
    tr = make_transfer("lie", V0, F, similarity(V0), F, pose=True)
    for name in ("0005.obj", "0030.obj"):
        P1, _ = read_mesh(d / name)
        assert np.abs(tr(P1) - similarity(P1)).max() < 1e-9 * diag(similarity(V0))


# ------------------------------------------------------------------------------------------- Sumner baseline


def test_sumner_solves_its_least_squares():
    """Against an independent sparse least-squares solve of sum_i ||T_i(x) - S_i||^2 with the fourth vertices."""
    V, F = shapes.bar(segments=(4, 1, 1))
    P1 = pose_of(V)
    X = SumnerTransfer(V, F, V * np.array([1.0, 2.0, 1.0]), F)(P1)
    Q0 = V * np.array([1.0, 2.0, 1.0])
    n, m = len(V), len(F)

    def frames(P):
        e1, e2 = P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]
        nrm = np.cross(e1, e2)
        return np.stack([e1, e2, nrm / np.sqrt(np.linalg.norm(nrm, axis=1, keepdims=True))], axis=2)

    S = frames(P1[F]) @ np.linalg.inv(frames(V[F]))
    W = np.linalg.inv(frames(Q0[F]))
    rows, cols, vals, rhs = [], [], [], []
    for i in range(m):  # a plain loop: the reference, written independently of the implementation
        idx = [F[i, 0], F[i, 1], F[i, 2], n + i]
        for r in range(3):
            coef = [-(W[i, 0, r] + W[i, 1, r] + W[i, 2, r]), W[i, 0, r], W[i, 1, r], W[i, 2, r]]
            for a in range(4):
                rows.append(3 * i + r)
                cols.append(idx[a])
                vals.append(coef[a])
            rhs.append(S[i, :, r])
    A = sp.csr_matrix((vals, (rows, cols)), shape=(3 * m, n + m))
    b = np.array(rhs)
    Y = np.stack([spla.lsqr(A, b[:, c], atol=1e-14, btol=1e-14, iter_lim=20000)[0] for c in range(3)], axis=1)[:n]
    # lsqr's translation is arbitrary: compare shapes
    assert np.abs((X - X.mean(0)) - (Y - Y.mean(0))).max() < 1e-7 * diag(V)


# ------------------------------------------------------------------------------------------- markers, Alg. 4


def test_read_cons_and_json(tmp_path):
    p = tmp_path / "m.cons"
    p.write_text("3\n1, 2\n3,4\n 5 6\n")
    mk = read_markers(p)
    assert mk.kind == "vertex" and mk.pairs.tolist() == [[1, 2], [3, 4], [5, 6]]
    q = tmp_path / "m.json"
    q.write_text(json.dumps({"pairs": [[0, 1], [2, 3]], "kind": "face"}))
    mk = read_markers(q)
    assert mk.kind == "face" and mk.pairs.tolist() == [[0, 1], [2, 3]]


@pytest.mark.parametrize(
    "name, text, message",
    [
        ("a.cons", "3\n1, 2\n", "announces 3 pairs"),
        ("a.cons", "x\n1, 2\n", "line 1"),
        ("a.cons", "1\n1, 2, 3\n", "line 2"),
        ("a.cons", "", "empty"),
        ("a.json", "{", "not valid JSON"),
        ("a.json", '{"pairs": [[1, "a"]]}', "integer pairs"),
        ("a.json", '{"pairs": [[1, 2]], "kind": "edge"}', "kind"),
    ],
)
def test_bad_marker_files(tmp_path, name, text, message):
    p = tmp_path / name
    p.write_text(text)
    with pytest.raises(LieshapeError, match=message):
        read_markers(p)


@needs_sumner
def test_real_cons_file():
    mk = read_markers(data_dir() / "sumner" / "horse_camel.cons")
    assert mk.pairs.shape == (107, 2)


def test_vertex_faces_are_incident_and_distinct():
    V, F = tri_mesh()
    verts = np.array([0, 1, 2, 3, 10, 11])  # neighbours: they must not share a face
    f = vertex_faces(V, F, verts)
    assert (F[f] == verts[:, None]).any(axis=1).all()
    assert len(set(f.tolist())) == len(f)


def test_markers_out_of_range():
    V, F = tri_mesh()
    with pytest.raises(LieshapeError, match="out of range"):
        Markers(np.array([[0, 10**6]])).faces(V, F, V, F)


@pytest.mark.parametrize("K", [1, 3])
def test_match_weights_is_nearest_neighbour(K):
    rng = np.random.default_rng(3)
    WP, WQ = rng.random((500, 7)), rng.random((300, 7))
    M = match_weights(WP, WQ, K)
    assert np.allclose(M.sum(axis=1), 1.0)
    D = cdist(WQ, WP)
    if K == 1:
        assert (M.indices == D.argmin(axis=1)).all()
    else:
        best = np.sort(np.argsort(D, axis=1)[:, :K], axis=1)
        got = np.sort(M.indices.reshape(-1, K), axis=1)
        assert (best == got).all()


def test_match_weights_keeps_ties():
    WP = np.array([[0.0, 1.0], [0.0, 1.0], [1.0, 0.0]])
    M = match_weights(WP, np.array([[0.0, 1.0]]), 1)
    assert sorted(M.indices.tolist()) == [0, 1] and np.allclose(M.data, 0.5)


def _cylinders():
    Vc, Fc = shapes.cylinder(rings=20, sectors=12)
    Vf, Ff = shapes.cylinder(rings=40, sectors=24)
    pairs = [(r * 12 + s, 2 * r * 24 + 2 * s) for r in (0, 10, 20) for s in (0, 4, 8)]
    pairs += [(len(Vc) - 2, len(Vf) - 2), (len(Vc) - 1, len(Vf) - 1)]
    return Vc, Fc, Vf, Ff, Markers(np.array(pairs))


def test_marker_path_is_exact_on_a_reordered_copy():
    """Same mesh, faces shuffled: face markers give the permutation as correspondence, and the marker path (not
    the registered one) reproduces the scaled, moved copy of each pose exactly."""
    V, F = tri_mesh()
    perm = np.random.default_rng(5).permutation(len(F))
    FQ = F[perm]
    src_faces = np.array([3, 40, 77, 150, 201])
    inv = np.argsort(perm)
    mk = Markers(np.stack([src_faces, inv[src_faces]], axis=1), kind="face")
    C = marker_correspondence(V, F, 2.0 * V + 1.0, FQ, mk, weights="biharmonic")
    assert C.is_single and (C.nearest() == perm).all()
    tr = make_transfer("lie", V, F, 2.0 * V + 1.0, FQ, correspondence=C)
    assert not tr.registered
    P1 = pose_of(V)
    assert np.abs(tr(P1) - (2.0 * P1 + 1.0)).max() < 1e-9 * diag(2.0 * V)


def test_marker_transfer_between_resolutions():
    """A coarse cylinder's bend carried to a finer cylinder (other connectivity) against the analytic bend."""
    Vc, Fc, Vf, Ff, mk = _cylinders()
    C = marker_correspondence(Vc, Fc, Vf, Ff, mk, weights="biharmonic")
    assert C.matrix.shape == (len(Ff), len(Fc))
    gt = shapes.bend(Vf, np.pi / 2)
    errors = {}
    for method in ("lie", "sumner"):
        X = make_transfer(method, Vc, Fc, Vf, Ff, correspondence=C)(shapes.bend(Vc, np.pi / 2))
        X = X - X.mean(0) + gt.mean(0)
        errors[method] = np.linalg.norm(X - gt, axis=1).max() / diag(Vf)
    assert errors["lie"] < 0.012, errors  # measured 0.86 % (Sumner 0.90 %)
    assert errors["sumner"] < 0.012, errors


def test_the_matching_is_cached_with_the_weights(tmp_path, monkeypatch):
    """With cache_dir the second correspondence reads the matching (and the weights) back, equal exactly; a
    damaged match file is recomputed."""
    import lieshape.transfer.correspondence as corr

    Vc, Fc, Vf, Ff, mk = _cylinders()
    first = marker_correspondence(Vc, Fc, Vf, Ff, mk, cache_dir=tmp_path)
    (cached,) = tmp_path.glob("match-*.npz")
    monkeypatch.setattr(corr, "match_weights", lambda *a, **k: pytest.fail("matched again"))
    again = marker_correspondence(Vc, Fc, Vf, Ff, mk, cache_dir=tmp_path)
    assert (again.matrix != first.matrix).nnz == 0 and again.matrix.shape == first.matrix.shape
    monkeypatch.undo()
    cached.write_bytes(b"torn")
    assert (marker_correspondence(Vc, Fc, Vf, Ff, mk, cache_dir=tmp_path).matrix != first.matrix).nnz == 0


def test_marker_transfer_with_alignment_follows_a_turned_target():
    Vc, Fc, Vf, Ff, mk = _cylinders()
    turned = similarity(Vf)
    C = marker_correspondence(Vc, Fc, turned, Ff, mk, weights="biharmonic")
    pose = shapes.bend(Vc, np.pi / 2)
    gt = similarity(shapes.bend(Vf, np.pi / 2))

    def err(X):
        return np.linalg.norm(X - X.mean(0) + gt.mean(0) - gt, axis=1).max() / diag(turned)

    aligned = make_transfer("lie", Vc, Fc, turned, Ff, correspondence=C, align=True)(pose)
    plain = make_transfer("lie", Vc, Fc, turned, Ff, correspondence=C)(pose)
    assert err(aligned) < 0.012 < err(plain)


def _nearest_centroid_correspondence(VP, FP, VQ, FQ):
    """One source face per target face: the one with the nearest centroid (a single-face correspondence)."""
    j = cdist(VQ[FQ].mean(axis=1), VP[FP].mean(axis=1)).argmin(axis=1)
    M = sp.csr_matrix((np.ones(len(FQ)), (np.arange(len(FQ)), j)), shape=(len(FQ), len(FP)))
    pairs = np.arange(0, len(FQ), max(len(FQ) // 10, 1))  # marker pairs for align=True: target faces, their sources
    return Correspondence(M, source_points=VP[FP[j[pairs]]].mean(axis=1), target_points=VQ[FQ[pairs]].mean(axis=1))


@pytest.mark.parametrize("kind", ["tri", "tet"])
@pytest.mark.parametrize("align", [False, True])
def test_single_face_kernel_matches_the_numpy_corners(kind, align):
    from _threads import same_bits_at_1_and_more_threads

    if kind == "tri":
        (VP, FP), (VQ, FQ) = shapes.cylinder(rings=20, sectors=12), shapes.cylinder(rings=40, sectors=24)
    else:
        (VP, FP), (VQ, FQ) = shapes.tet_bar(segments=(8, 2, 2)), shapes.tet_bar(segments=(16, 3, 3))
    VQ = 1.3 * VQ @ so3_exp(np.array([0.1, -0.2, 0.3])).T + 0.2  # another size and stance
    C = _nearest_centroid_correspondence(VP, FP, VQ, FQ)
    assert C.is_single
    tr = make_transfer("lie", VP, FP, VQ, FQ, correspondence=C, align=align)
    pose = shapes.bend(shapes.twist(VP, 1.5), 1.0)
    reference = tr._general_corners_reference(pose)
    assert np.abs(tr.corners(pose) - reference).max() <= 1e-12 * diag(VQ)
    same_bits_at_1_and_more_threads(lambda: (tr.corners(pose).copy(), tr(pose)))


def test_averaged_correspondence_stays_close():
    Vc, Fc, Vf, Ff, mk = _cylinders()
    C = marker_correspondence(Vc, Fc, Vf, Ff, mk, weights="biharmonic", neighbours=4)
    assert not C.is_single
    gt = shapes.bend(Vf, np.pi / 2)
    X = make_transfer("lie", Vc, Fc, Vf, Ff, correspondence=C)(shapes.bend(Vc, np.pi / 2))
    X = X - X.mean(0) + gt.mean(0)
    assert np.linalg.norm(X - gt, axis=1).max() / diag(Vf) < 0.015


def test_registered_references_required_without_markers():
    V, F = tri_mesh()
    Vf, Ff = shapes.cylinder()
    with pytest.raises(LieshapeError, match="markers"):
        make_transfer("lie", V, F, Vf, Ff)
    with pytest.raises(LieshapeError, match="markers"):
        make_transfer("sumner", V, F, Vf, Ff)
    uniform = Correspondence(sp.csr_matrix(np.full((len(Ff), len(F)), 1.0 / len(F))))
    with pytest.raises(LieshapeError, match="registered"):
        make_transfer("lie", V, F, Vf, Ff, correspondence=uniform, pose=True)


# ------------------------------------------------------------------------------------------- CLI


def _write_poses(tmp_path, V, F, n=3):
    paths = []
    for k in range(n):
        p = tmp_path / "poses" / f"pose{k + 1}.obj"
        p.parent.mkdir(exist_ok=True)
        write_mesh(p, shapes.twist(V, 0.5 * (k + 1)), F)
        paths.append(p)
    return paths


def test_cli_registered_sequence(tmp_path):
    V, F = tri_mesh()
    write_mesh(tmp_path / "src.obj", V, F)
    write_mesh(tmp_path / "tgt.obj", similarity(V), F)
    paths = _write_poses(tmp_path, V, F)
    out = tmp_path / "out"
    rc = main(["transfer", "--source-ref", str(tmp_path / "src.obj"), "--source", str(tmp_path / "poses"),
               "--target-ref", str(tmp_path / "tgt.obj"), "-o", str(out)])  # fmt: skip
    assert rc == 0
    listing = json.loads((out / "frames.json").read_text())
    assert [e["source"] for e in listing["frames"]] == [str(p) for p in paths]
    for e, p in zip(listing["frames"], paths, strict=True):
        X, _ = read_mesh(out / e["file"])
        P, _ = read_mesh(p)
        assert np.abs(X - similarity(P)).max() < 1e-6 * diag(X)  # OBJ text precision


def test_cli_markers_and_methods(tmp_path):
    Vc, Fc, Vf, Ff, mk = _cylinders()
    write_mesh(tmp_path / "src.obj", Vc, Fc)
    write_mesh(tmp_path / "tgt.obj", Vf, Ff)
    write_mesh(tmp_path / "pose.obj", shapes.bend(Vc, 1.0), Fc)
    (tmp_path / "m.cons").write_text(f"{len(mk.pairs)}\n" + "\n".join(f"{a}, {b}" for a, b in mk.pairs) + "\n")
    for method in ("lie", "sumner", "rotation-only"):
        out = tmp_path / method
        rc = main(["transfer", "--source-ref", str(tmp_path / "src.obj"), "--source", str(tmp_path / "pose.obj"),
                   "--target-ref", str(tmp_path / "tgt.obj"), "--markers", str(tmp_path / "m.cons"),
                   "--weights", "biharmonic", "--method", method, "-o", str(out)])  # fmt: skip
        assert rc == 0
        X, FX = read_mesh(out / "pose.obj")
        assert X.shape == Vf.shape and np.array_equal(FX, Ff)


def test_cli_errors(tmp_path, capsys):
    V, F = tri_mesh()
    Vf, Ff = shapes.cylinder()
    write_mesh(tmp_path / "src.obj", V, F)
    write_mesh(tmp_path / "cyl.obj", Vf, Ff)
    base = ["transfer", "--source-ref", str(tmp_path / "src.obj"), "-o", str(tmp_path / "out")]
    rc = main(base + ["--source", str(tmp_path / "src.obj"), "--target-ref", str(tmp_path / "cyl.obj")])
    assert rc == 2 and "--markers" in capsys.readouterr().err
    rc = main(base + ["--source", str(tmp_path / "cyl.obj"), "--target-ref", str(tmp_path / "src.obj")])
    assert rc == 2 and "cyl.obj" in capsys.readouterr().err
    rc = main(base + ["--source", str(tmp_path / "nope*.obj"), "--target-ref", str(tmp_path / "src.obj")])
    assert rc == 2 and "no files match" in capsys.readouterr().err
    (tmp_path / "bad.cons").write_text("2\n0, 1\n")
    rc = main(base + ["--source", str(tmp_path / "src.obj"), "--target-ref", str(tmp_path / "cyl.obj"),
                      "--markers", str(tmp_path / "bad.cons")])  # fmt: skip
    assert rc == 2 and "bad.cons" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    "module",
    ["lieshape.transfer", "lieshape.transfer.markers", "lieshape.io.json_files", "lieshape.elements.edge_frames"],
)
def test_doctests(module):
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(module), raise_on_error=False)
    assert result.attempted > 0 and result.failed == 0


def test_markers_one_to_one_unless_allowed(tmp_path):
    from lieshape.errors import LieshapeError
    from lieshape.transfer import read_markers

    for suffix, text in ((".cons", "3\n0, 0\n0, 5\n7, 7\n"), (".json", '{"pairs": [[0, 0], [4, 0], [7, 7]]}')):
        p = tmp_path / f"m{suffix}"
        p.write_text(text)
        with pytest.raises(LieshapeError, match="one-to-one"):
            read_markers(p)
        assert read_markers(p, allow_many=True).pairs.shape == (3, 2)
    p = tmp_path / "big.cons"
    p.write_text(f"2\n{2**70}, 0\n1, 1\n")
    with pytest.raises(LieshapeError, match="out of range"):
        read_markers(p)
