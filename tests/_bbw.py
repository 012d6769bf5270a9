"""Meshes, handles and the KKT measure shared by the BBW tests (test_bbw*.py)."""

from __future__ import annotations

import numpy as np

from lieshape.deform.bbw.problem import Problem
from lieshape.shapes import bar, cylinder, tet_bar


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


def kkt_violation(V, F, hs, W):
    """Largest violation of the coupled QP's KKT conditions by W, relative to the gradient's size."""
    P = Problem(V, F, hs)
    Qff, B = P.Qff, P.B
    X = W[P.free]
    G = np.asarray(Qff @ X) + B  # gradient (scaled units); KKT: G_ij + lam_i = alpha_ij >= 0, = 0 where X_ij > 0
    pos = X > 1e-9
    lam = -np.array([G[i, pos[i]].mean() for i in range(len(X))])
    alpha = G + lam[:, None]
    return max(np.abs(alpha[pos]).max(), -alpha[~pos].min(initial=0.0)) / np.abs(G).max()


def single_face_markers(F, k, seed=0):
    """k distinct single-face handles spread over the mesh (deformation transfer: one handle per marker)."""
    return [np.array([f]) for f in np.random.default_rng(seed).choice(len(F), size=k, replace=False)]
