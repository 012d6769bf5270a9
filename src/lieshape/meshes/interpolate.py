"""Interpolation, extrapolation and morphing of meshes with one connectivity (thesis ch. 5, Alg. 5).

``MeshInterpolation(V0, V1, F, method=...)`` does all per-pair work once (encoding, tangents, unwrapping, the
reconstruction's factorisation); calling it with t returns the vertices at t, for any real t.

Methods (``METHODS``, a part of ``registry.MESH_INTERPOLATION``; ``meshes.methods.interpolation`` makes any of them):
- ``lie``: the geodesic of M^n (Alg. 5), principal log per element.
- ``lie-unwrap``: as ``lie`` with rotation angles unwrapped over the dual graph (rotations past pi; see ``unwrap``).
- ``linear``: linear vertex blending (1 - t) V0 + t V1, the baseline.
- ``lie-bodies``: the Lie-bodies ablation (Freifeld & Black 2012): rotations, shears and scales per element without
  their translations (SO(3) in place of SE(3)); the mesh is placed by blending its centroid linearly.
Reconstruction (``reconstruct``, ``registry.RECONSTRUCTION``): ``poisson`` (default) or ``ls`` (the thesis' least
squares). Placement of the Poisson reconstruction: ``base.placement_weights``.
"""

from __future__ import annotations

import numpy as np

from ..errors import LieshapeError
from ..registry import MESH_INTERPOLATION
from .base import check_pair, check_time, finite_result, placement_weights
from .dual_graph import dual_graph
from .encoding import MeshTangent, blend_tangents, mesh_log
from .fast_frames import FastFrames
from .ordering import least_stretch_ordering
from .reconstruct import make_reconstructor
from .unwrap import translation_for_rotation, unwrap_rotations

METHODS = MESH_INTERPOLATION.subset("lie", "lie-unwrap", "linear", "lie-bodies")


def unwrapped_tangent(tangent: MeshTangent, F: np.ndarray, anchor=None) -> tuple[MeshTangent, np.ndarray]:
    """The tangent with rotation branches unwrapped over the dual graph, and per-element reliability."""
    G = tangent.group
    D = tangent.D.copy()
    w = unwrap_rotations(D[:, :3], dual_graph(F), anchor)
    rel = G.factors[0].exp(D[:, :6])  # relative rigid motion E_p^-1 E_q
    v, reliability = translation_for_rotation(w, rel[:, :3, 3])
    D[:, :3], D[:, 3:6] = w, v
    return MeshTangent(G, tangent.base, D), reliability


class MeshInterpolation:
    """Vertices at any t along the chosen path from (V0, F) to (V1, F)."""

    def __init__(
        self, V0, V1, F, method="lie", reconstruct="poisson", canonical=None, anchor=None, ordering="least-stretch"
    ):
        MESH_INTERPOLATION.check(method, among=METHODS)
        if method == "lie-bodies" and reconstruct != "poisson":
            raise LieshapeError("lie-bodies has no element translations: it needs the poisson reconstruction")
        self.V0, self.V1, self.F = check_pair(V0, V1, F)
        self.method = method
        self.canonical = canonical
        self.weights = None
        if method == "linear":
            return
        # element orderings only change the per-element paths; reconstruction is per vertex
        self.F_paths = least_stretch_ordering(self.V0, self.V1, self.F) if ordering == "least-stretch" else self.F
        self.tangent = mesh_log(self.V0, self.V1, self.F_paths, canonical)
        reliability = np.ones(len(self.F))
        if method == "lie-unwrap":
            self.tangent, reliability = unwrapped_tangent(self.tangent, self.F_paths, anchor)
        # placement: towards the elements that turn least (base.placement_weights)
        self.weights = placement_weights(np.linalg.norm(self.tangent.D[:, :3], axis=1), reliability)
        self.reconstructor = make_reconstructor(reconstruct, self.V0, self.F_paths)
        self.frames = FastFrames.of(self)  # fused per-frame path (numba), same numbers as reconstruct_at

    def __call__(self, t: float) -> np.ndarray:
        """Vertices (n, 3) at t. t NaN or infinite: NonFiniteError; vertices that overflow float64:
        UnrepresentableError (``base.finite_result``)."""
        t = check_time(t)
        if self.method == "linear":
            with np.errstate(over="ignore", invalid="ignore"):
                return finite_result((1.0 - t) * self.V0 + t * self.V1, t)
        X = self.frames(t)
        if self.method == "lie-bodies":  # no element translations: only the centroid places the mesh
            with np.errstate(over="ignore", invalid="ignore"):
                X = X - X.mean(axis=0) + (1.0 - t) * self.V0.mean(axis=0) + t * self.V1.mean(axis=0)
            X = finite_result(X, t)
        return X


class MeshMorph:
    """Morph a base mesh towards several targets with weights: exp_{base}(t sum_k w_k D_k) (Fig. 5.2, 5.5)."""

    def __init__(self, V0, targets, F, weights, reconstruct: str = "poisson", canonical=None):
        V0 = np.asarray(V0, dtype=float)
        tangents = [mesh_log(V0, check_pair(V0, Vk, F)[1], F, canonical) for Vk in targets]
        self.tangent = blend_tangents(tangents, weights)
        self.reconstructor = make_reconstructor(reconstruct, V0, F)
        self.canonical = canonical
        self.frames = FastFrames(self.tangent, self.reconstructor, canonical)

    def __call__(self, t: float) -> np.ndarray:
        return self.frames(t)
