"""Every setup object pickles (pickle and cloudpickle, what multiprocessing and Dask send to workers): cholespy's
factor is dropped from the state and rebuilt on the first solve (``linalg.cholesky.SparseSolver``), and the results
after a round trip equal the original's to 1e-12."""

from __future__ import annotations

import pickle

import cloudpickle
import numpy as np
import pytest

from lieshape import shapes
from lieshape.deform.arap import ArapDeformer
from lieshape.deform.deformer import Deformer
from lieshape.deform.handles import Motion
from lieshape.linalg.cholesky import SparseSolver
from lieshape.meshes.methods import interpolation
from lieshape.registry import MESH_INTERPOLATION, TRANSFER
from lieshape.transfer import Markers, make_transfer, marker_correspondence

PICKLERS = [pytest.param(pickle, id="pickle"), pytest.param(cloudpickle, id="cloudpickle")]


def round_trip(obj, pickler):
    return pickle.loads(pickler.dumps(obj))


def bar_pair():
    V, F = shapes.bar(segments=(8, 2, 2))
    return V, shapes.twist(shapes.bend(V, 0.8), 2.0), F


def assert_same(a, b):
    assert np.abs(np.asarray(a) - np.asarray(b)).max() <= 1e-12


@pytest.mark.parametrize("pickler", PICKLERS)
def test_sparse_solver_drops_the_factor_and_refactors(pickler):
    import scipy.sparse as sp

    n = 50
    K = sp.diags([-np.ones(n - 1), 4.0 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1])
    solver = SparseSolver(K)
    B = np.random.default_rng(0).normal(size=(n, 3))
    copy = round_trip(solver, pickler)
    assert copy._chol is None  # nothing of cholespy's travels
    assert_same(copy.solve(B), solver.solve(B))
    assert_same(copy.solve(B[:, 0]), solver.solve(B[:, 0]))


@pytest.mark.parametrize("pickler", PICKLERS)
@pytest.mark.parametrize("method", MESH_INTERPOLATION.names)
def test_interpolations_pickle(method, pickler):
    V0, V1, F = bar_pair()
    path = interpolation(V0, V1, F, method)
    copy = round_trip(path, pickler)
    for t in (0.0, 0.3, 1.0, 1.4):
        assert_same(copy(t), path(t))


@pytest.mark.parametrize("pickler", PICKLERS)
@pytest.mark.parametrize("pose", [False, True], ids=["transfer", "pose-transfer"])
@pytest.mark.parametrize("method", TRANSFER.names)
def test_transfers_pickle(method, pose, pickler):
    V0, P1, F = bar_pair()
    tr = make_transfer(method, V0, F, 1.5 * V0 + 1.0, F, pose=pose)
    assert_same(round_trip(tr, pickler)(P1), tr(P1))


@pytest.mark.parametrize("pickler", PICKLERS)
@pytest.mark.parametrize("method", ["lie", "sumner"])
def test_marker_transfers_and_correspondences_pickle(method, pickler):
    Vc, Fc = shapes.cylinder(rings=10, sectors=8)
    Vf, Ff = shapes.cylinder(rings=20, sectors=16)
    pairs = [(r * 8 + s, 2 * r * 16 + 2 * s) for r in (0, 5, 10) for s in (0, 4)]
    C = marker_correspondence(Vc, Fc, Vf, Ff, Markers(np.array(pairs)), weights="biharmonic")
    C2 = round_trip(C, pickler)
    assert (C2.matrix != C.matrix).nnz == 0
    tr = make_transfer(method, Vc, Fc, Vf, Ff, correspondence=C)
    P1 = shapes.bend(Vc, 1.0)
    assert_same(round_trip(tr, pickler)(P1), tr(P1))


@pytest.mark.parametrize("pickler", PICKLERS)
def test_deformers_pickle(pickler):
    V, F = shapes.bar(segments=(12, 3, 3))
    z = V[F].mean(axis=1)[:, 2]
    bottom, top = np.flatnonzero(z < 0.02), np.flatnonzero(z > z.max() - 0.02)
    motions = [Motion(fixed=True), Motion(rotation=np.array([0.0, 0.0, 2.0]), center=V[F[top]].mean(axis=(0, 1)))]
    d = Deformer(V, F, [bottom, top], weights="biharmonic")
    copy = round_trip(d, pickler)
    assert_same(copy.update(motions), d.update(motions))
    assert_same(copy.update(motions, refine=1), d.update(motions, refine=1))
    arap = ArapDeformer(V, F, np.unique(F[top]).tolist() + np.unique(F[bottom]).tolist(), iterations=3)
    target = np.vstack([V[np.unique(F[top])] + [0.5, 0.0, 0.0], V[np.unique(F[bottom])]])
    assert_same(round_trip(arap, pickler).update(target), arap.update(target))
