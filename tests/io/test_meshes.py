"""Mesh and sequence I/O: order-preserving round trips, the shipped data, validation messages, repair, atomicity."""

from __future__ import annotations

import os
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

from lieshape.errors import DegenerateElementError, LieshapeError
from lieshape.io import meshes, validate
from lieshape.io.data import data_dir
from lieshape.io.meshes import (
    SURFACE_FORMATS,
    VOLUME_FORMATS,
    DegenerateMeshError,
    MeshRepairWarning,
    MeshValidationError,
    read_mesh,
    validate_mesh,
    write_mesh,
)
from lieshape.io.sequences import natural_key, read_sequence

DATA = data_dir()
needs_data = pytest.mark.data("meshes", "sumner", "tets", "skinning-cylinder")


# ------------------------------------------------------------------------------------------------ small meshes


def _permuted(V, F, seed=0):
    """The same mesh with its vertices shuffled, so a reader that reorders vertices gives a different result."""
    perm = np.random.default_rng(seed).permutation(len(V))
    inv = np.argsort(perm)
    return V[perm], inv[F]


def octahedron(unreferenced=True):
    """Closed, outward-oriented octahedron with full-precision coordinates (+ one unreferenced vertex), shuffled."""
    rng = np.random.default_rng(1)
    V = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    V = V + rng.normal(scale=0.01, size=V.shape)
    F = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    if unreferenced:
        V = np.vstack([V, [np.pi, np.e, np.sqrt(2)]])
    return _permuted(V, F)


def cube_tets():
    """A unit cube as 5 positively oriented tets (+ one unreferenced vertex), shuffled."""
    rng = np.random.default_rng(2)
    V = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    V = V + rng.normal(scale=0.01, size=V.shape)
    T = np.array([[0, 1, 2, 4], [3, 1, 7, 2], [5, 1, 4, 7], [6, 2, 7, 4], [1, 2, 4, 7]])
    vol = validate._signed_measure(V, T)
    T[vol < 0] = T[vol < 0][:, [0, 1, 3, 2]]
    V = np.vstack([V, [[2.0, 2.0, 2.0]]])
    return _permuted(V, T)


def _one_line(exc) -> str:
    msg = str(exc.value)
    assert "\n" not in msg
    return msg


# ------------------------------------------------------------------------------------------------ round trips

EXACT_TRIANGLES = [".obj", ".off", ".ply", ".mesh", ".msh", ".vtk", ".vtu"]


@pytest.mark.parametrize("suffix", EXACT_TRIANGLES)
def test_triangle_round_trip_exact_and_ordered(tmp_path, suffix):
    V, F = octahedron()
    path = tmp_path / f"octa{suffix}"
    write_mesh(path, V, F)
    V2, F2 = read_mesh(path)
    assert V2.dtype == np.float64 and F2.dtype == np.int64
    np.testing.assert_array_equal(F2, F)
    np.testing.assert_allclose(V2, V, rtol=0, atol=1e-12)
    assert np.array_equal(V2, V)  # full double precision, in fact bit-exact
    assert sorted(os.listdir(tmp_path)) == [path.name]


@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_gltf_round_trip_float32_ordered(tmp_path, suffix):
    V, F = octahedron()
    path = tmp_path / f"octa{suffix}"
    write_mesh(path, V, F)
    V2, F2 = read_mesh(path)
    np.testing.assert_array_equal(F2, F)
    np.testing.assert_allclose(V2, V, rtol=1e-7, atol=1e-7)  # glTF positions are float32
    assert sorted(os.listdir(tmp_path)) == [path.name]  # .gltf: one file, buffer embedded


def test_stl_round_trip_keeps_faces_and_corners(tmp_path):
    V, F = octahedron(unreferenced=False)
    path = tmp_path / "octa.stl"
    write_mesh(path, V, F)
    V2, F2 = read_mesh(path)
    # STL has no shared vertices: they come back merged in order of first use; faces and corners keep their order
    first_use = list(dict.fromkeys(F.ravel().tolist()))
    relabel = np.empty(len(V), dtype=int)
    relabel[first_use] = np.arange(len(first_use))
    np.testing.assert_array_equal(F2, relabel[F])
    np.testing.assert_allclose(V2, V[first_use], rtol=1e-7, atol=1e-7)  # float32
    np.testing.assert_allclose(V2[F2], V[F], rtol=1e-7, atol=1e-7)


@pytest.mark.parametrize("suffix", [".mesh", ".msh", ".vtk", ".vtu", ".ele", ".node"])
def test_tet_round_trip_exact_and_ordered(tmp_path, suffix):
    V, T = cube_tets()
    path = tmp_path / f"cube{suffix}"
    write_mesh(path, V, T)
    V2, T2 = read_mesh(path)
    np.testing.assert_array_equal(T2, T)
    assert np.array_equal(V2, V)
    expected = ["cube.ele", "cube.node"] if suffix in (".ele", ".node") else [path.name]
    assert sorted(os.listdir(tmp_path)) == expected
    if suffix in (".ele", ".node"):  # either name reads the pair
        other = path.with_suffix(".node" if suffix == ".ele" else ".ele")
        np.testing.assert_array_equal(read_mesh(other)[1], T)


def test_formats_listed():
    assert SURFACE_FORMATS == (".obj", ".ply", ".off", ".stl", ".glb", ".gltf")
    assert VOLUME_FORMATS == (".mesh", ".msh", ".vtk", ".vtu", ".node", ".ele")


def test_tets_refused_by_surface_formats(tmp_path):
    V, T = cube_tets()
    with pytest.raises(LieshapeError, match=r"cube\.obj: \.obj holds triangles, got tetrahedra") as exc:
        write_mesh(tmp_path / "cube.obj", V, T)
    _one_line(exc)
    with pytest.raises(LieshapeError, match="TetGen"):
        write_mesh(tmp_path / "octa.ele", *octahedron())
    assert os.listdir(tmp_path) == []


def test_obj_reader_keeps_file_order(tmp_path):
    text = """# comment
mtllib none.mtl
o first
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 0
vt 0 0
vt 1 0
vn 0 0 1
v 9 9 9
f 1/1/1 2/2/1 3/1/1 4/2/1
o second
usemtl red
f -2 -3 -4
v 0.1 0.2 0.30000000000000004
f 5//1 6//1 7//1
v 4 4 4
"""
    path = tmp_path / "odd.obj"
    path.write_text(text)
    V, F = read_mesh(path)
    assert V.shape == (8, 3)  # vertex 5 repeats vertex 1's position: kept; the unreferenced last one too
    np.testing.assert_array_equal(V[[4, 7]], [[0, 0, 0], [4, 4, 4]])
    assert V[6, 2] == 0.30000000000000004
    # quad fan-triangulated (1 2 3), (1 3 4); negative ids relative to the 6 vertices read so far
    np.testing.assert_array_equal(F, [[0, 1, 2], [0, 2, 3], [4, 3, 2], [4, 5, 6]])


def test_off_reader_variants_in_file_order(tmp_path):
    text = """COFF 6 3 0
# colours after the coordinates, comments anywhere
0 0 0 255 0 0 255
1 0 0 255 0 0 255
1 1 0 255 0 0 255
0 1 0 255 0 0 255  # a comment
2 2 2 0 0 0 255
0 0 1 0 0 0 255
4 0 1 2 3
3 1 0 5 1 2 3
3 3 2 1
"""
    path = tmp_path / "variant.off"
    path.write_text(text)
    V, F = read_mesh(path)
    assert V.shape == (6, 3)  # vertex 4 unreferenced, kept
    np.testing.assert_array_equal(V[5], [0, 0, 1])
    np.testing.assert_array_equal(F, [[0, 1, 2], [0, 2, 3], [1, 0, 5], [3, 2, 1]])


def test_tetgen_one_based_with_markers(tmp_path):
    V, T = cube_tets()
    node = f"# nodes\n{len(V)} 3 1 1\n" + "".join(
        f"  {i + 1}  {x!r} {y!r} {z!r}  0.5  {i % 2}\n" for i, (x, y, z) in enumerate(V.tolist())
    )
    ele = (
        f"{len(T)} 4 1\n"
        + "".join(f"{i + 1} {a + 1} {b + 1} {c + 1} {d + 1} 7\n" for i, (a, b, c, d) in enumerate(T.tolist()))
        + "# generated\n"
    )
    (tmp_path / "one.node").write_text(node)
    (tmp_path / "one.ele").write_text(ele)
    V2, T2 = read_mesh(tmp_path / "one.ele")
    np.testing.assert_array_equal(T2, T)
    assert np.array_equal(V2, V)


def test_volume_file_prefers_tets_and_falls_back_to_triangles(tmp_path):
    import meshio

    V, T = cube_tets()
    boundary = T[:, :3]
    meshio.write(tmp_path / "both.vtu", meshio.Mesh(V, [("triangle", boundary), ("tetra", T)]))
    np.testing.assert_array_equal(read_mesh(tmp_path / "both.vtu")[1], T)
    Vs, Fs = octahedron()
    meshio.write(tmp_path / "tris.mesh", meshio.Mesh(Vs, [("triangle", Fs)]))
    np.testing.assert_array_equal(read_mesh(tmp_path / "tris.mesh")[1], Fs)


def test_glb_scene_with_several_meshes_is_concatenated_in_order(tmp_path):
    import trimesh

    a = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], process=False)
    b = trimesh.Trimesh([[0, 0, 1], [1, 0, 1], [0, 1, 1], [5, 5, 5]], [[0, 2, 1]], process=False)
    scene = trimesh.Scene()
    scene.add_geometry(b, geom_name="zz", node_name="zz")
    scene.add_geometry(
        a, geom_name="aa", node_name="aa", transform=trimesh.transformations.translation_matrix([10, 0, 0])
    )
    (tmp_path / "two.glb").write_bytes(scene.export(file_type="glb"))
    V, F = read_mesh(tmp_path / "two.glb")
    np.testing.assert_allclose(V, [[0, 0, 1], [1, 0, 1], [0, 1, 1], [5, 5, 5], [10, 0, 0], [11, 0, 0], [10, 1, 0]])
    np.testing.assert_array_equal(F, [[0, 2, 1], [4, 5, 6]])


# ------------------------------------------------------------------------------------------------ shipped data

# (path under the data folder, vertices, elements) as stated in its README.md; None: no count stated
DATA_COUNTS = [
    ("meshes/armadillo-86k.obj", 43243, 86482),
    ("meshes/armadillo-29k.obj", 14587, 29170),
    ("meshes/dragon-20k.obj", 10002, 20000),
    ("meshes/face.obj", 25905, 51712),
    ("meshes/decimated-knight.off", None, None),
    ("meshes/decimated-max.obj", None, None),
    ("meshes/elephant.obj", None, None),
    ("meshes/camelhead.off", None, None),
    ("meshes/arm.obj", None, None),
    ("meshes/lion.off", None, None),
    ("meshes/bumpy.off", None, None),
    *[
        (f"survey/{m}{s}.off", nv, nf)
        for m, nv, nf in [("bar", 6084, 12106), ("cactus", 5261, 10518), ("cylinder", 4802, 9600)]
        for s in ("", "-laplacian_editing")
    ],
    ("sumner/horse-gallop/horse-gallop-rest.obj", 8431, 16843),
    ("sumner/horse-poses/horse_ref.obj", 8431, 16843),
    *[(f"sumner/horse-poses/horse-{k:02d}.obj", 8431, 16843) for k in range(1, 11)],
    *[(f"skinning-cylinder/cylinder-{k}.obj", 420, 800) for k in ("rest", 1, 2, 3, 4)],
    ("tets/bunny.mesh", 5433, 34055),
    ("tets/hand.mesh", 7234, 29998),
    ("tets/octopus-low.mesh", 452, 1140),
    ("tets/decimated-knight.mesh", 1822, 5452),
    ("tets/armadillo_10k.ele", 14779, 54855),
    ("tets/armadillo_10k.node", 14779, 54855),
]


@needs_data
@pytest.mark.parametrize("rel,nv,nf", DATA_COUNTS, ids=[r for r, _, _ in DATA_COUNTS])
def test_shipped_mesh_counts(rel, nv, nf):
    V, F = read_mesh(DATA / rel)
    assert F.shape[1] == (4 if rel.startswith("tets/") else 3)
    if nv is not None:
        assert V.shape == (nv, 3) and len(F) == nf
    if rel.endswith(".off"):  # the OFF header's own counts (all shipped OFF files are triangles)
        header = (DATA / rel).read_text().split()[1:3]
        assert [len(V), len(F)] == [int(h) for h in header]
    assert F.min() >= 0 and F.max() < len(V)


@needs_data
def test_tetgen_armadillo_is_one_based():
    ele = (DATA / "tets/armadillo_10k.ele").read_text().split()
    assert ele[4:8] == ["4512", "4745", "4120", "14356"]  # first tet, 1-based ids
    V, T = read_mesh(DATA / "tets/armadillo_10k.ele")
    np.testing.assert_array_equal(T[0], [4511, 4744, 4119, 14355])
    assert T.min() == 0 and T.max() == len(V) - 1


@needs_data
def test_camel_ships_with_duplicate_faces():
    # sumner/camel_ref.obj (21887 V / 43814 F): 14 faces repeat an earlier face with the opposite orientation
    path = DATA / "sumner/camel_ref.obj"
    with pytest.raises(MeshValidationError) as exc:
        read_mesh(path)
    assert not isinstance(exc.value, DegenerateElementError)  # duplicates only
    msg = _one_line(exc)
    assert msg.startswith(f"{path}: 14 of 43814 faces are duplicates (same vertices as an earlier one): indices [")
    assert exc.value.indices[:3].tolist() == [12585, 12586, 12638]
    with pytest.warns(MeshRepairWarning, match="14 duplicate faces dropped"):
        V, F = read_mesh(path, repair=True)
    assert V.shape == (21887, 3) and F.shape == (43814 - 14, 3)


# ------------------------------------------------------------------------------------------------ validation


def test_index_out_of_range(tmp_path):
    path = tmp_path / "bad.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 7\nf 0 1 2\n")
    for repair in (False, True):
        with pytest.raises(LieshapeError) as exc:
            read_mesh(path, repair=repair)
        assert _one_line(exc) == f"{path}: 2 of 3 faces index vertices out of range [0, 3): indices [1, 2]"


def test_write_refuses_indices_out_of_range(tmp_path):
    V, F = octahedron()
    F[3, 1] = 99
    with pytest.raises(LieshapeError) as exc:
        write_mesh(tmp_path / "bad.ply", V, F)
    assert _one_line(exc) == f"{tmp_path / 'bad.ply'}: 1 of 8 elements index vertices out of range [0, 7): indices [3]"
    assert os.listdir(tmp_path) == []


def test_non_finite_coordinates():
    V, F = octahedron()
    V[[2, 5], 1] = [np.nan, np.inf]
    for repair in (False, True):
        with pytest.raises(MeshValidationError) as exc:
            validate_mesh(V, F, name="octa", repair=repair)
        assert not isinstance(exc.value, DegenerateElementError)
        assert _one_line(exc) == "octa: 2 of 7 vertices have non-finite coordinates: indices [2, 5]"


def test_nan_in_obj_file(tmp_path):
    path = tmp_path / "nan.obj"
    path.write_text("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n")
    with pytest.raises(LieshapeError, match=r"nan\.obj: 1 of 3 vertices have non-finite coordinates: indices \[1\]"):
        read_mesh(path)


def _with_degenerate(V, F):
    a, b = F[0, 0], F[0, 1]
    mid = len(V)
    V = np.vstack([V, (V[a] + V[b]) / 2])  # collinear with a, b
    F = np.vstack([F[:3], [[a, a, b]], F[3:6], [[a, mid, b]], F[6:]])
    return V, F  # degenerate faces at 3 and 7


def test_degenerate_faces(tmp_path):
    V, F = _with_degenerate(*octahedron())
    path = tmp_path / "degenerate.off"
    write_mesh(path, V, F)
    with pytest.raises(DegenerateElementError) as exc:
        read_mesh(path)
    assert _one_line(exc) == f"{path}: 2 of 10 faces are degenerate (zero area): indices [3, 7]"
    with pytest.warns(MeshRepairWarning, match="2 degenerate faces dropped"):
        V2, F2 = read_mesh(path, repair=True)
    np.testing.assert_array_equal(F2, np.delete(F, [3, 7], axis=0))
    assert np.array_equal(V2, V)  # vertices untouched, the unreferenced ones kept


def test_degenerate_tolerance_is_relative():
    V, F = octahedron()
    validate_mesh(V * 1e-9, F)  # tiny but well-shaped: fine
    validate_mesh(V * 1e9, F)
    V, T = cube_tets()
    validate_mesh(V * 1e-9, T)
    flat = V.copy()
    a, b, c, d = T[0]
    flat[d] = flat[a] + 0.3 * (flat[b] - flat[a]) + 0.2 * (flat[c] - flat[a])  # coplanar tet 0
    with pytest.raises(DegenerateElementError) as exc:
        validate_mesh(flat, T, name="flat")
    assert _one_line(exc).startswith("flat: 1 of 5 tets are degenerate (zero volume): indices [0]")


def test_duplicate_faces():
    V, F = octahedron()
    F = np.vstack([F, F[[2]], F[[5]][:, ::-1]])  # same and opposite orientation
    with pytest.raises(LieshapeError) as exc:
        validate_mesh(V, F, name="dup")
    assert _one_line(exc) == "dup: 2 of 10 faces are duplicates (same vertices as an earlier one): indices [8, 9]"
    with pytest.warns(MeshRepairWarning, match="2 duplicate faces dropped"):
        _, F2 = validate_mesh(V, F, repair=True)
    np.testing.assert_array_equal(F2, F[:8])


def test_inconsistent_orientation(tmp_path):
    V, F = octahedron()
    bad = F.copy()
    bad[[1, 6]] = bad[[1, 6]][:, [0, 2, 1]]
    path = tmp_path / "flipped.ply"
    write_mesh(path, V, bad)
    with pytest.raises(LieshapeError) as exc:
        read_mesh(path)
    assert _one_line(exc) == (
        f"{path}: 2 of 8 faces are inconsistently oriented (against the majority of their component): indices [1, 6]"
    )
    with pytest.warns(MeshRepairWarning, match="2 misoriented faces flipped"):
        _, F2 = read_mesh(path, repair=True)
    np.testing.assert_array_equal(F2[[0, 2, 3, 4, 5, 7]], F[[0, 2, 3, 4, 5, 7]])
    np.testing.assert_array_equal(F2[[1, 6]], bad[[1, 6]][:, [0, 2, 1]])
    validate_mesh(V, F2)


def test_orientation_majority_per_component():
    V, F = octahedron()
    V2 = np.vstack([V, V + 5])
    F2 = np.vstack([F, F[:, ::-1] + len(V)])  # second copy entirely inward: consistent on its own
    validate_mesh(V2, F2)
    F3 = F2.copy()
    F3[[8, 9, 10, 11, 12]] = F3[[8, 9, 10, 11, 12]][:, ::-1]  # 5 of 8 flipped: the other 3 are the minority
    with pytest.raises(LieshapeError, match=r"3 of 16 faces are inconsistently oriented .*: indices \[13, 14, 15\]"):
        validate_mesh(V2, F3)


def test_non_manifold_edges_allowed_and_non_orientable_refused():
    fin = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], float)
    validate_mesh(fin, np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]]))  # edge 0-1 used three times: ignored
    t = np.linspace(0, 2 * np.pi, 9)[:-1]  # Moebius strip, 8 quads
    V = np.concatenate(
        [
            [np.cos(t) * (1 + s * np.cos(t / 2)), np.sin(t) * (1 + s * np.cos(t / 2)), s * np.sin(t / 2)]
            for s in (-0.3, 0.3)
        ],
        axis=1,
    ).T
    F = []
    for i in range(8):
        a, b, c, d = i, (i + 1) % 8, 8 + i, 8 + (i + 1) % 8
        if i == 7:
            b, d = d, b  # the half twist
        F += [[a, b, d], [a, d, c]]
    for repair in (False, True):
        with pytest.raises(LieshapeError, match="16 of 16 faces lie in non-orientable components"):
            validate_mesh(V, np.array(F), repair=repair)


def test_inverted_tets(tmp_path):
    V, T = cube_tets()
    bad = T.copy()
    bad[[0, 3]] = bad[[0, 3]][:, [1, 0, 2, 3]]
    path = tmp_path / "inverted.vtu"
    write_mesh(path, V, bad)
    with pytest.raises(DegenerateMeshError) as exc:
        read_mesh(path)
    assert isinstance(exc.value, DegenerateElementError) and isinstance(exc.value, MeshValidationError)
    assert _one_line(exc) == f"{path}: 2 of 5 tets are inverted (negative volume): indices [0, 3]"
    assert exc.value.indices.tolist() == [0, 3]
    with pytest.warns(MeshRepairWarning, match="2 inverted tets flipped"):
        V2, T2 = read_mesh(path, repair=True)
    assert (validate._signed_measure(V2, T2) > 0).all()
    np.testing.assert_array_equal(np.sort(T2, axis=1), np.sort(T, axis=1))


def test_tet_degenerate_and_duplicate_repair():
    V, T = cube_tets()
    bad = np.vstack([T, T[[1]][:, [1, 0, 2, 3]], [[T[0, 0], T[0, 0], T[0, 1], T[0, 2]]]])
    with pytest.raises(LieshapeError) as exc:
        validate_mesh(V, bad, name="t")
    assert _one_line(exc) == (
        "t: 1 of 7 tets are degenerate (zero volume): indices [6]; "
        "1 of 7 tets are duplicates (same vertices as an earlier one): indices [5]"
    )
    with pytest.warns(MeshRepairWarning, match="1 degenerate tets dropped, 1 duplicate tets dropped"):
        _, T2 = validate_mesh(V, bad, repair=True)
    np.testing.assert_array_equal(T2, T)


def test_several_problems_share_one_line():
    V, F = _with_degenerate(*octahedron())
    F = np.vstack([F, F[[0]]])
    F[1] = F[1][[0, 2, 1]]
    with pytest.raises(MeshValidationError) as exc:
        validate_mesh(V, F, name="m")
    msg = _one_line(exc)
    assert msg.count(" of 11 faces ") == 3
    assert set(exc.value.problems) == {
        "faces are degenerate (zero area)",
        "faces are duplicates (same vertices as an earlier one)",
        "faces are inconsistently oriented (against the majority of their component)",
    }
    with pytest.warns(MeshRepairWarning):
        V2, F2 = validate_mesh(V, F, repair=True)
    validate_mesh(V2, F2)
    assert len(F2) == 8


def test_long_index_lists_are_cut():
    V, F = octahedron()
    F = np.vstack([F] * 3)
    with pytest.raises(
        LieshapeError,
        match=re.escape(
            "16 of 24 faces are duplicates (same vertices as an earlier one)"
            ": indices [8, 9, 10, 11, 12, 13, 14, 15, 16, 17, ... (6 more)]"
        ),
    ):
        validate_mesh(V, F)


# ------------------------------------------------------------------------------------------------ bad files


@pytest.mark.parametrize(
    "name,content,pattern",
    [
        ("x.xyz", "1 2 3", r"x\.xyz: unsupported mesh format '\.xyz'"),
        ("missing.obj", None, r"missing\.obj: no such file"),
        ("junk.ply", "not a ply file\n", r"junk\.ply: cannot read PLY file"),
        ("junk.mesh", "garbage\n", r"junk\.mesh: cannot read MESH file"),
        ("short.off", "OFF\n3 1 0\n0 0 0\n", r"short\.off: OFF file ends early"),
        ("junk.off", "hello\n", r"junk\.off: not an OFF file"),
        ("junk2.off", "OFF\n3 1 0\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n", r"junk2\.off: cannot read OFF file"),
        ("empty.stl", "solid x\nendsolid x\n", r"empty\.stl: empty mesh"),
        ("empty.obj", "# nothing\nv 0 0 0\n", r"empty\.obj: empty mesh \(1 vertices, 0 elements\)"),
        ("lone.node", "3 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n", r"lone\.node: no such file lone\.ele"),
    ],
)
def test_unreadable_files_give_one_line(tmp_path, name, content, pattern):
    path = tmp_path / name
    if content is not None:
        path.write_text(content)
    with pytest.raises(LieshapeError, match=pattern) as exc:
        read_mesh(path)
    assert str(exc.value).startswith(str(path))
    _one_line(exc)


# ------------------------------------------------------------------------------------------------ atomic writes


@pytest.mark.parametrize(
    "suffix,target", [(".obj", "_write_obj"), (".vtu", "_write_meshio"), (".glb", "_write_trimesh")]
)
def test_failed_write_leaves_no_temp_file(tmp_path, monkeypatch, suffix, target):
    V, F = octahedron()
    path = tmp_path / f"out{suffix}"
    path.write_bytes(b"old")

    def broken(tmp, *args):
        Path(tmp).write_bytes(b"partial")
        raise OSError("disk full")

    monkeypatch.setattr(meshes, target, broken)
    with pytest.raises(OSError, match="disk full"):
        write_mesh(path, V, F)
    assert os.listdir(tmp_path) == [path.name]
    assert path.read_bytes() == b"old"
    path.unlink()  # a placeholder, not a glTF file: the suite validates every .glb left behind


def test_failed_tetgen_write_leaves_no_temp_file(tmp_path, monkeypatch):
    V, T = cube_tets()
    real = meshes.atomic_write

    def flaky(path, write):
        if Path(path).suffix == ".ele":

            def write(tmp):
                Path(tmp).write_text("partial")
                raise OSError("disk full")

        real(path, write)

    monkeypatch.setattr(meshes, "atomic_write", flaky)
    with pytest.raises(OSError, match="disk full"):
        write_mesh(tmp_path / "t.ele", V, T)
    assert os.listdir(tmp_path) == ["t.node"]  # each file of the pair is atomic, the pair is not


# ------------------------------------------------------------------------------------------------ sequences


def test_natural_key():
    assert sorted(["frame10.obj", "frame2.obj", "Frame1.obj"], key=natural_key) == [
        "Frame1.obj",
        "frame2.obj",
        "frame10.obj",
    ]


def _frames(folder, k=3):
    V, F = octahedron()
    folder.mkdir(exist_ok=True)
    frames = []
    for i in range(k):
        Vi = V * (1 + i)
        write_mesh(folder / f"frame{[1, 2, 10, 11][i]}.obj", Vi, F)
        frames.append(Vi)
    return np.stack(frames), F


def test_sequence_folder_natural_order_and_list(tmp_path, capsys):
    Vs, F = _frames(tmp_path / "seq")
    (tmp_path / "seq" / "notes.txt").write_text("not a mesh")
    paths, V, F2 = read_sequence(tmp_path / "seq")
    assert [p.name for p in paths] == ["frame1.obj", "frame2.obj", "frame10.obj"]
    assert np.array_equal(V, Vs) and np.array_equal(F2, F)
    assert capsys.readouterr().err == ""  # no progress bar when stderr is not a terminal
    paths, V, _ = read_sequence([tmp_path / "seq" / "frame10.obj", tmp_path / "seq" / "frame1.obj"], progress=False)
    assert [p.name for p in paths] == ["frame10.obj", "frame1.obj"]
    assert np.array_equal(V, Vs[[2, 0]])
    paths, V, _ = read_sequence(str(tmp_path / "seq" / "frame1*.obj"))
    assert [p.name for p in paths] == ["frame1.obj", "frame10.obj"]


def test_sequence_mismatch_names_the_file(tmp_path):
    V, F = octahedron()
    _frames(tmp_path / "a")
    bad = F.copy()
    bad[[0, 1]] = bad[[1, 0]]
    write_mesh(tmp_path / "a" / "frame11.obj", V, bad)
    with pytest.raises(LieshapeError) as exc:
        read_sequence(tmp_path / "a")
    assert (
        _one_line(exc) == f"{tmp_path / 'a' / 'frame11.obj'}: faces differ from {tmp_path / 'a' / 'frame1.obj'}'s "
        "(first at element 0)"
    )
    _frames(tmp_path / "b")
    write_mesh(tmp_path / "b" / "frame11.obj", np.vstack([V, [[7.0, 7.0, 7.0]]]), F)
    with pytest.raises(LieshapeError, match=r"frame11\.obj: 8 vertices, but .*frame1\.obj has 7"):
        read_sequence(tmp_path / "b")


def test_sequence_validates_every_frame(tmp_path):
    Vs, F = _frames(tmp_path / "c")
    V = Vs[0].copy()
    V[F[4, 2]] = V[F[4, 0]]  # collapses faces at that vertex
    write_mesh(tmp_path / "c" / "frame11.obj", V, F)
    with pytest.raises(DegenerateElementError, match=r"frame11\.obj: \d of 8 faces are degenerate"):
        read_sequence(tmp_path / "c")


def test_sequence_empty_match(tmp_path):
    with pytest.raises(LieshapeError, match="no files match the pattern"):
        read_sequence(str(tmp_path / "*.obj"))
    (tmp_path / "empty").mkdir()
    with pytest.raises(LieshapeError, match="empty: no mesh files in folder"):
        read_sequence(tmp_path / "empty")
    with pytest.raises(LieshapeError, match="no such file or folder"):
        read_sequence(tmp_path / "nowhere")
    with pytest.raises(LieshapeError, match="empty list"):
        read_sequence([])


@needs_data
def test_horse_gallop_glob_and_folder():
    gallop = DATA / "sumner/horse-gallop"
    paths, V, F = read_sequence(str(gallop / "00*.obj"), progress=False)
    assert [p.name for p in paths] == [f"{k:04d}.obj" for k in range(1, 49)]
    assert V.shape == (48, 8431, 3) and F.shape == (16843, 3)
    V1, F1 = read_mesh(gallop / "0001.obj")
    assert np.array_equal(V[0], V1) and np.array_equal(F, F1)
    # the folder also holds the rest pose (same faces), sorted after the numbered frames
    paths2, V2, F2 = read_sequence(gallop, progress=False)
    assert [p.name for p in paths2] == [p.name for p in paths] + ["horse-gallop-rest.obj"]
    assert V2.shape == (49, 8431, 3) and np.array_equal(V2[:48], V) and np.array_equal(F2, F)


@needs_data
def test_sequence_with_foreign_mesh_names_it():
    files = [
        DATA / "sumner/horse-gallop/0001.obj",
        DATA / "sumner/horse-gallop/0002.obj",
        DATA / "skinning-cylinder/cylinder-1.obj",
    ]
    with pytest.raises(LieshapeError) as exc:
        read_sequence(files, progress=False)
    assert _one_line(exc).startswith(f"{files[2]}: 420 vertices, but {files[0]} has 8431")


def test_no_warnings_on_clean_round_trip(tmp_path):
    V, F = octahedron()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for suffix in EXACT_TRIANGLES + [".stl", ".glb"]:
            write_mesh(tmp_path / f"w{suffix}", V, F)
            read_mesh(tmp_path / f"w{suffix}")
