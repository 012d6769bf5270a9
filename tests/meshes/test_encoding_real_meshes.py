"""Encode then reconstruct gives back every mesh of ../shared/data (triangles and tets), both reconstructions."""

from __future__ import annotations

import numpy as np
import pytest

from lieshape.elements import decode, element_maps
from lieshape.io.data import data_dir
from lieshape.io.meshes import MESH_FORMATS, read_mesh
from lieshape.meshes import LeastSquaresReconstructor, PoissonReconstructor, encode_mesh

DATA = data_dir()
FILES = sorted(
    p for p in DATA.rglob("*") if p.suffix.lower() in MESH_FORMATS and p.suffix.lower() != ".node"
) if DATA.is_dir() else []  # fmt: skip
REPAIR = {"camel_ref.obj"}  # ships with 14 duplicate faces (see io.meshes); repaired, as a user would with --repair


@pytest.mark.data("meshes", "sumner", "tets", "survey", "skinning-cylinder")
@pytest.mark.parametrize("path", FILES or [DATA], ids=lambda p: str(p.relative_to(DATA)))
def test_encode_reconstruct_round_trip(path):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        V, F = read_mesh(path, repair=path.name in REPAIR)
    e = encode_mesh(V, F)
    corners = decode(e)
    diag = np.linalg.norm(V.max(0) - V.min(0))
    used = np.unique(F)
    poisson = PoissonReconstructor(V, F)(corners, previous=V)
    assert np.abs(poisson[used] - V[used]).max() <= 1e-10 * diag
    ls = LeastSquaresReconstructor(V, F)(corners, previous=V, linear=element_maps(e)[:, :3, :3])
    assert np.abs(ls[used] - V[used]).max() <= 1e-10 * diag
