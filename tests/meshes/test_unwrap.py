"""Rotation unwrapping over the dual graph (lieshape.meshes.unwrap): the compiled BFS pass against the level-batched
sparse reference, bit for bit, on the bundled meshes, a random mesh and inside lie-winding."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.spatial import ConvexHull

import lieshape.meshes.winding as winding
from lieshape import shapes
from lieshape.meshes.dual_graph import dual_graph
from lieshape.meshes.methods import interpolation
from lieshape.meshes.unwrap import fill_branches, fill_branches_reference, nearest_branch, unwrap_rotations


def _random_mesh(n=400, seed=0):
    P = np.random.default_rng(seed).normal(size=(n, 3))
    P /= np.linalg.norm(P, axis=1, keepdims=True)
    return P, ConvexHull(P).simplices


MESHES = {
    "bar": lambda: shapes.bar(segments=(30, 3, 3)),
    "cylinder": lambda: shapes.cylinder(rings=20, sectors=12),
    "capsule": lambda: shapes.capsule(rings=12),
    "tet_bar": lambda: shapes.tet_bar(segments=(8, 2, 2)),
    "random": _random_mesh,
}


def _principal(w):
    """Rotation vectors with angles wrapped into [0, pi] (the principal log's)."""
    th = np.linalg.norm(w, axis=1)
    a = w / np.maximum(th, 1e-300)[:, None]
    th = np.mod(th + np.pi, 2 * np.pi) - np.pi
    return a * th[:, None]  # a negative angle is the opposite axis with angle |th|


@pytest.mark.parametrize("name", list(MESHES))
@pytest.mark.parametrize("weighted", [False, True])
def test_compiled_fill_matches_the_level_batched_reference(name, weighted):
    V, F = MESHES[name]()
    rng = np.random.default_rng(len(F))
    C = V[F].mean(axis=1)
    z = (C[:, 2] - C[:, 2].min()) / np.ptp(C[:, 2])
    axis = np.array([0.1, -0.2, 1.0]) / np.linalg.norm([0.1, -0.2, 1.0])
    w_true = (5 * np.pi * z)[:, None] * axis + 0.3 * rng.normal(size=(len(F), 3))
    w_true[rng.random(len(F)) < 0.05] = 0.0  # elements without their own axis
    w = _principal(w_true)
    A = dual_graph(F)
    if weighted:
        A = A.copy()
        A.data = rng.random(len(A.data)) + 0.5  # non-unit weights (the sums' order matters)
        A = A + A.T
    # a second, disconnected copy of the mesh with no known element: keeps w
    A2 = sp.block_diag([A, A], format="csr")
    w2 = np.concatenate([w, w])
    known = np.zeros(2 * len(F), dtype=bool)
    known[rng.choice(len(F), size=3, replace=False)] = True
    values = np.where(known[:, None], np.concatenate([w_true, w_true]), w2)
    got = fill_branches(w2, values, known, A2)
    ref = fill_branches_reference(w2, values, known, A2)
    assert np.array_equal(got, ref)
    assert np.array_equal(got[len(F) :], w)  # not connected to a known element
    changed = np.abs(np.linalg.norm(got[: len(F)], axis=1) - np.linalg.norm(w, axis=1)) > 1
    assert changed.sum() > len(F) // 4  # branches moved: the comparison is not vacuous


def test_unwrap_rotations_recovers_a_multi_turn_twist():
    V, F = shapes.bar(segments=(60, 2, 2))
    z = V[F].mean(axis=1)[:, 2] / 4.0
    w_true = (3 * np.pi * z)[:, None] * np.array([0, 0, 1.0])
    out = unwrap_rotations(_principal(w_true), dual_graph(F))
    assert np.abs(out - w_true).max() < 1e-12


def test_nearest_branch_of_an_axisless_element_takes_the_reference_axis():
    out = nearest_branch(np.zeros((1, 3)), np.array([[0, 0, 2 * np.pi + 0.1]]))
    assert np.allclose(out, [[0, 0, 2 * np.pi]])


@pytest.mark.parametrize("angle", [3 * np.pi, 5 * np.pi])
def test_lie_winding_unwraps_as_before(monkeypatch, angle):
    """Inside lie-winding (the twist angles, and the refill around garbage elements): the same branches."""
    calls = []

    def both(w, values, known, adjacency):
        got = fill_branches(w, values, known, adjacency)
        calls.append(np.array_equal(got, fill_branches_reference(w, values, known, adjacency)))
        return got

    monkeypatch.setattr(winding, "fill_branches", both)
    V, F = shapes.bar(segments=(40, 3, 3))
    V1 = shapes.twist(V, angle, axis="z")
    V1[F[7]] += 0.5  # garbage elements: the unwrapping is redone around them
    interpolation(V, V1, F, method="lie-winding")(0.5)
    assert calls and all(calls)
