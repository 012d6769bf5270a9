"""Sumner & Popovic 2004's closest-point correspondence: the registration, the triangle pairs, transfers through
them (many-to-one), the cache and the command line."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.spatial import ConvexHull

from lieshape import shapes
from lieshape.cli.main import main
from lieshape.errors import LieshapeError
from lieshape.io.meshes import read_mesh, write_mesh
from lieshape.transfer import Correspondence, Markers, closest_point_correspondence, make_transfer
from lieshape.transfer.registration import face_normals, gradient_operator, register, triangle_pairs
from lieshape.transfer.sumner import SumnerTransfer, sumner_frames

AXES = np.array([1.6, 1.0, 0.7])  # the ellipsoid's half axes


def diag(V):
    return float(np.linalg.norm(V.max(0) - V.min(0)))


def sphere(n, turn=0.0):
    """A unit sphere through n Fibonacci points (their convex hull, faces outward): other n, other tessellation."""
    k = np.arange(n) + 0.5
    z = 1 - 2 * k / n
    phi = np.pi * (1 + 5**0.5) * k + turn
    r = np.sqrt(1 - z * z)
    V = np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)
    F = ConvexHull(V).simplices.astype(np.int64)
    flip = np.einsum("ij,ij->i", face_normals(V, F), V[F].mean(1)) < 0
    F[flip] = F[flip][:, ::-1]
    return V, F


def sphere_and_ellipsoid():
    """A 600-point sphere and a 1500-point ellipsoid, 14 markers (axis ends, octant directions) on both."""
    VP, FP = sphere(600)
    V2, FQ = sphere(1500, 0.3)
    octants = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T / np.sqrt(3)
    dirs = np.concatenate([np.eye(3), -np.eye(3), octants])
    pairs = np.stack([np.argmax(VP @ dirs.T, axis=0), np.argmax(V2 @ dirs.T, axis=0)], axis=1)
    return VP, FP, V2 * AXES, FQ, Markers(pairs)


def cylinders():
    Vc, Fc = shapes.cylinder(rings=20, sectors=12)
    Vf, Ff = shapes.cylinder(rings=40, sectors=24)
    pairs = [(r * 12 + s, 2 * r * 24 + 2 * s) for r in (0, 10, 20) for s in (0, 4, 8)]
    pairs += [(len(Vc) - 2, len(Vf) - 2), (len(Vc) - 1, len(Vf) - 1)]
    return Vc, Fc, Vf, Ff, Markers(np.array(pairs))


def test_identity_pair_gives_the_identity():
    """Source = target, markers on the same vertices: the registration leaves the mesh where it is (every term of
    the energy vanishes there) and the correspondence is the identity."""
    V, F, *_ = sphere_and_ellipsoid()
    mk = Markers(np.stack([np.arange(0, 600, 37)] * 2, axis=1))
    X = register(V, F, V, F, mk)
    assert np.abs(X - V).max() < 1e-9 * diag(V)
    C = closest_point_correspondence(V, F, V, F, mk)
    assert C.is_identity and np.array_equal(C.row_weights, np.ones(len(F)))


def test_sphere_onto_ellipsoid_lands_on_the_surface_at_corresponding_places():
    """A sphere registered onto an ellipsoid of another tessellation: every vertex on the ellipsoid, near where the
    scaling map puts it, and every pair of triangles close on both meshes with compatible normals."""
    VP, FP, VQ, FQ, mk = sphere_and_ellipsoid()
    C = closest_point_correspondence(VP, FP, VQ, FQ, mk)
    X = C.source_registered
    d = diag(VQ)
    assert np.abs(np.linalg.norm(X / AXES, axis=1) - 1).max() * AXES.min() < 0.002 * d  # on the ellipsoid
    assert np.linalg.norm(X - VP * AXES, axis=1).mean() < 0.02 * d  # measured 1.4 % (the map slides a little)
    P = C.matrix.tocoo()
    assert P.shape == (len(FQ), len(FP)) and np.allclose(np.asarray(C.matrix.sum(axis=1)).ravel(), 1.0)
    reg = np.linalg.norm(X[FP].mean(1)[P.col] - VQ[FQ].mean(1)[P.row], axis=1)
    assert reg.max() < 0.03 * d  # paired centroids after registration; the mean edge is 2.6 % of the diagonal
    true = np.linalg.norm((VP[FP].mean(1) * AXES)[P.col] - VQ[FQ].mean(1)[P.row], axis=1)
    assert true.mean() < 0.025 * d and true.max() < 0.07 * d  # under the scaling map: measured 1.8 % / 5.2 %
    ns, nt = face_normals(X, FP)[P.col], face_normals(VQ, FQ)[P.row]
    assert (np.einsum("ij,ij->i", ns, nt) > 0).all()
    used = np.unique(P.col)
    assert len(used) == len(FP)  # every source triangle serves some target triangle (both directions)
    assert (C.row_weights >= 1).all() and (C.row_weights > 1).any()  # some target triangles have several


def test_triangle_pairs_both_directions_and_fallback():
    """Two triangles far apart: no compatible pair within the threshold, so the target triangle falls back to its
    nearest source triangle; a turned-over copy is not compatible either."""
    VS = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    FS = np.array([[0, 1, 2]])
    P, lost = triangle_pairs(VS, FS, VS, FS[:, ::-1])
    assert lost == 1 and P.nnz == 1  # opposite normals: only the target's fallback pair
    P, lost = triangle_pairs(VS, FS, VS + [0.0, 0.0, 0.01], FS)
    assert lost == 0 and P.toarray().tolist() == [[1.0]]


def test_closest_point_transfer_reproduces_a_bend():
    """A coarse cylinder's bend carried to a finer cylinder (another tessellation) against the analytic bend, both
    methods, closer than the weight-space matching (0.86 % / 0.90 %)."""
    Vc, Fc, Vf, Ff, mk = cylinders()
    C = closest_point_correspondence(Vc, Fc, Vf, Ff, mk)
    assert np.abs(C.source_registered - Vc).max() < 1e-6 * diag(Vf)  # the same surface: registered in place
    gt = shapes.bend(Vf, np.pi / 2)
    for method in ("lie", "sumner"):
        X = make_transfer(method, Vc, Fc, Vf, Ff, correspondence=C)(shapes.bend(Vc, np.pi / 2))
        X = X - X.mean(0) + gt.mean(0)
        assert np.linalg.norm(X - gt, axis=1).max() / diag(Vf) < 0.003, method  # measured 0.14 % both


@pytest.mark.parametrize("method, scale", [("lie", 1.0), ("sumner", 1.0), ("sumner", 1.3)])
def test_many_to_one_transfer_of_a_similarity_is_exact(method, scale):
    """Sphere -> ellipsoid pairs (many-to-one and one-to-many) and a pose that turns and moves the sphere (and, for
    Sumner's gradients, scales it: the lie method's unit-normal frames do not scale along the normal): every
    paired source gradient is the same map, so the target gets exactly that map."""
    VP, FP, VQ, FQ, mk = sphere_and_ellipsoid()
    C = closest_point_correspondence(VP, FP, VQ, FQ, mk)
    assert not C.is_single
    from lieshape.groups.se3 import so3_exp

    R = so3_exp(np.array([0.4, -0.9, 0.3]))
    X = make_transfer(method, VP, FP, VQ, FQ, correspondence=C)(scale * VP @ R.T + 0.5)
    want = scale * VQ @ R.T
    assert np.abs(X - X.mean(0) - (want - want.mean(0))).max() < 1e-8 * diag(VQ)


def test_sumner_least_squares_over_pairs():
    """Sumner with pair weights minimises sum over the pairs (i, j) of ||T_i(x) - S_j||^2: against a direct sparse
    least-squares solve that stacks one block per pair."""
    V, F = shapes.bar(segments=(4, 1, 1))
    m = len(F)
    rng = np.random.default_rng(3)
    rows = np.r_[np.arange(m), rng.integers(0, m, 20)]
    cols = np.r_[rng.permutation(m), rng.integers(0, m, 20)]
    pairs = sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(m, m))
    pairs.data[:] = 1.0
    C = Correspondence.from_pairs(pairs)
    Q0 = V * np.array([1.0, 2.0, 1.0])
    P1 = shapes.twist(V, 1.0) + 0.01 * rng.normal(size=V.shape)
    tr = SumnerTransfer(V, F, Q0, F, correspondence=C)
    X = tr(P1)
    S = tr.gradients(P1)
    A, _ = gradient_operator(Q0, F)
    coo = sp.coo_matrix(pairs)
    blocks = sp.vstack([A[3 * i : 3 * i + 3] for i in coo.row]).tocsr()  # one block per pair
    b = np.concatenate([S[j].T for j in coo.col])  # row (pair, r), column c: S_j[c, r]
    sol = np.stack([sp.linalg.lsqr(blocks, b[:, c], atol=1e-14, btol=1e-14, iter_lim=20000)[0] for c in range(3)], 1)
    Y = sol[: len(V)]
    assert np.abs((X - X.mean(0)) - (Y - Y.mean(0))).max() < 1e-7 * diag(V)
    assert sumner_frames(Q0[F]).shape == (m, 3, 3)


def test_the_pairs_are_cached(tmp_path, monkeypatch):
    import lieshape.transfer.registration as registration

    Vc, Fc, Vf, Ff, mk = cylinders()
    first = closest_point_correspondence(Vc, Fc, Vf, Ff, mk, cache_dir=tmp_path)
    (cached,) = tmp_path.glob("closest-*.npz")
    monkeypatch.setattr(registration, "register", lambda *a, **k: pytest.fail("registered again"))
    again = closest_point_correspondence(Vc, Fc, Vf, Ff, mk, cache_dir=tmp_path)
    assert (again.matrix != first.matrix).nnz == 0 and np.array_equal(again.row_weights, first.row_weights)
    assert np.array_equal(again.source_registered, first.source_registered)
    monkeypatch.undo()
    cached.write_bytes(b"torn")
    assert (closest_point_correspondence(Vc, Fc, Vf, Ff, mk, cache_dir=tmp_path).matrix != first.matrix).nnz == 0


def test_tets_are_refused():
    V, T = shapes.tet_bar(segments=(2, 1, 1))
    with pytest.raises(LieshapeError, match="triangle meshes"):
        closest_point_correspondence(V, T, V, T, Markers(np.array([[0, 0], [5, 5]])))


def test_cli_closest_point(tmp_path, capsys):
    Vc, Fc, Vf, Ff, mk = cylinders()
    write_mesh(tmp_path / "src.obj", Vc, Fc)
    write_mesh(tmp_path / "tgt.obj", Vf, Ff)
    write_mesh(tmp_path / "pose.obj", shapes.bend(Vc, np.pi / 2), Fc)
    (tmp_path / "m.cons").write_text(f"{len(mk.pairs)}\n" + "\n".join(f"{a}, {b}" for a, b in mk.pairs) + "\n")
    base = ["transfer", "--source-ref", str(tmp_path / "src.obj"), "--source", str(tmp_path / "pose.obj"),
            "--target-ref", str(tmp_path / "tgt.obj"), "--markers", str(tmp_path / "m.cons"),
            "--correspondence", "closest-point"]  # fmt: skip
    gt = shapes.bend(Vf, np.pi / 2)
    for method in ("lie", "sumner"):
        assert main(base + ["--method", method, "-o", str(tmp_path / method)]) == 0
        X, FX = read_mesh(tmp_path / method / "pose.obj")
        assert np.array_equal(FX, Ff)
        assert np.linalg.norm(X - X.mean(0) + gt.mean(0) - gt, axis=1).max() < 0.003 * diag(Vf)
    capsys.readouterr()
    assert main(base + ["--neighbours", "4", "-o", str(tmp_path / "bad")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["lieshape: error: --neighbours is for --correspondence weights, not closest-point"], err
    with pytest.raises(SystemExit) as exc:  # argparse's errors exit 2 from the parser
        main(base + ["--correspondence", "nearest", "-o", str(tmp_path / "bad")])
    err = capsys.readouterr().err.strip().splitlines()
    assert exc.value.code == 2 and len(err) == 1 and "invalid choice: 'nearest'" in err[0], err
    (tmp_path / "far.cons").write_text("1\n0, 99999\n")
    rc = main(base[:-4] + ["--markers", str(tmp_path / "far.cons"), "--correspondence", "closest-point", "-o",
                           str(tmp_path / "bad")])  # fmt: skip
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "far.cons" in err[0] and "out of range" in err[0], err
    assert not (tmp_path / "bad").exists()
