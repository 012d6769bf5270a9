"""``lie-adaptive``: the ``lie-winding`` path where its elements' paths fit together, linear corners where they do not.

On real motion (a simulated crumple, captured animation) many elements turn by tens of degrees between two keys
while their vertices move on nearly straight lines: a fold passes through them. Each such element's own path (a
constant-speed rotation) is then wrong, its neighbours' paths disagree with it, and the Poisson reconstruction
spreads the disagreement over the whole mesh (issue 17). The disagreement is visible without the true in-between:
the reconstructed mesh cannot follow the corner targets there. Per element i, at t = 1/2, with C_i the element's own
corners on the ``lie-winding`` path (``WindingInterpolation.corners``), L_i its linear corners (1 - t) X0_i + t X1_i
and x the Poisson reconstruction of all C, each centred on its mean corner,

    rho_i = ||x[F_i] - C_i|| / ||L_i - C_i||,

the share of the element's own turn (its departure from linear blending) that the mesh failed to follow. Elements
with rho_i >= ``UNFIT[1]`` take the linear corners, those below ``UNFIT[0]`` keep their Lie corners, a smoothstep
in between. The same for the element's swing (``WindingInterpolation.w_swing``: its turn about axes other than the
component's dominant one, ~0 on twists and bends, which turn about one axis) between the radians ``SWING``: a turn
about a varying axis is a constant-speed rotation's guess that linear blending beats on real motion (a galloping
leg). The larger of the two weights counts, widened by one ring of the dual graph (a fold spoils the elements on
both sides). Where nearly all of a connected component leans linear (``LINEAR_SHARE``: a crumple), the few elements
whose paths fit are islands whose turns only disturb the linear solution around them, and the whole component
takes the linear corners:

    corners_i(t) = C_i(t) + w_i (L_i(t) - C_i(t)),

then Poisson, placed as ``lie-winding`` is. Linear corners of neighbouring elements agree with each other, so where
w = 1 the result is linear blending; where the Lie paths fit (analytic twists and bends, where the reconstruction
follows C to a tiny share of the turn) it is the ``lie-winding`` path. Both corner sets are the keys at t = 0 and 1,
so the path passes through the keys. Triangle and tet meshes; Poisson reconstruction only.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from ..errors import LieshapeError
from .base import check_time, finite_result
from .dual_graph import dual_graph
from .winding import WindingInterpolation

UNFIT = (0.1, 0.5)  # rho below the first: the Lie corners; above the second: the linear corners (smoothstep between)
RINGS = 1  # the linear weights widened by this many rings of the dual graph
LINEAR_SHARE = 0.9  # a component with at least this share of elements leaning linear goes linear as a whole
SWING = (0.05, 0.2)  # radians of swing (turn off the dominant axis): the Lie corners below, linear ones above


def _centred(C: np.ndarray) -> np.ndarray:
    return C - C.mean(axis=1, keepdims=True)


def unfit_share(own: np.ndarray, linear: np.ndarray, reconstructed: np.ndarray) -> np.ndarray:
    """rho (m,): per element, the distance of the reconstructed corners from its own (Lie) corners over the
    distance of those from the linear corners, all (m, k, 3) and centred on their mean corner (module docstring).
    An element whose own corners are its linear corners (no turn of its own) gets 0."""
    miss = np.linalg.norm(_centred(reconstructed) - _centred(own), axis=(1, 2))
    turn = np.linalg.norm(_centred(linear) - _centred(own), axis=(1, 2))
    size = np.linalg.norm(_centred(own), axis=(1, 2))
    return np.where(turn > 1e-12 * size, miss / np.maximum(turn, 1e-300), 0.0)


def smoothstep(x: np.ndarray, edges: tuple[float, float]) -> np.ndarray:
    """0 below edges[0], 1 above edges[1], 3 s^2 - 2 s^3 in between (s the position between the edges)."""
    s = np.clip((x - edges[0]) / (edges[1] - edges[0]), 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def linear_weights(
    rho: np.ndarray, adjacency: sp.csr_matrix, unfit=UNFIT, rings: int = RINGS, floor=None
) -> np.ndarray:
    """Per-element weights (m,) of the linear corners: smoothstep of rho between ``unfit``, then the largest over
    each element and its neighbours, ``rings`` times.

    >>> A = sp.csr_matrix(np.array([[0, 1, 0], [1, 0, 1], [0, 1, 0]]))
    >>> linear_weights(np.array([0.0, 0.0, 1.0]), A).tolist()
    [0.0, 1.0, 1.0]
    """
    w = smoothstep(rho, unfit) if floor is None else np.maximum(smoothstep(rho, unfit), floor)
    A = sp.csr_matrix(adjacency, dtype=float)
    for _ in range(rings):
        w = np.maximum(w, np.asarray(A.multiply(w[None, :]).max(axis=1).todense()).ravel())
    return w


def whole_components(weights: np.ndarray, adjacency: sp.csr_matrix, share: float = LINEAR_SHARE) -> np.ndarray:
    """The weights, with every connected component in which at least ``share`` of the elements lean linear
    (weight > 1/2) made wholly linear (weight 1)."""
    n, labels = connected_components(adjacency, directed=False)
    leaning = np.bincount(labels, weights=(weights > 0.5).astype(float), minlength=n) / np.bincount(labels, minlength=n)
    return np.where(leaning[labels] >= share, 1.0, weights)


class AdaptiveInterpolation:
    """Vertices at any t along the ``lie-adaptive`` path from (V0, F) to (V1, F); see the module docstring.

    ``weights`` (m,): each element's share of linear corners; ``lie``: the ``lie-winding`` path it builds on.
    """

    method = "lie-adaptive"

    def __init__(self, V0, V1, F, reconstruct="poisson", anchor=None):
        if reconstruct != "poisson":
            raise LieshapeError(
                "lie-adaptive reconstructs with poisson only (--reconstruct ls is not available for it)"
            )
        self.lie = WindingInterpolation(V0, V1, F, reconstruct, anchor)
        self.V0, self.V1, self.F = self.lie.V0, self.lie.V1, self.lie.F
        own = self.lie.corners(0.5)
        self.rho = unfit_share(own, self._linear(0.5), self.lie._solve(own)[self.F])
        self.swing = np.linalg.norm(self.lie.w_swing, axis=1)
        adjacency = dual_graph(self.F)
        self.weights = whole_components(
            linear_weights(self.rho, adjacency, floor=smoothstep(self.swing, SWING)), adjacency
        )

    def _linear(self, t: float) -> np.ndarray:
        return ((1.0 - t) * self.V0 + t * self.V1)[self.F]

    def corners(self, t: float) -> np.ndarray:
        """Element corners (m, k, 3) at t: the Lie corners moved by ``weights`` towards the linear ones."""
        C = self.lie.corners(t)
        C += self.weights[:, None, None] * (self._linear(t) - C)
        return C

    def __call__(self, t: float) -> np.ndarray:
        """Vertices (n, 3) at t; NonFiniteError / UnrepresentableError as ``MeshInterpolation``."""
        t = check_time(t)
        with np.errstate(over="ignore", invalid="ignore"):
            corners = finite_result(self.corners(t), t, "element corners")
            return finite_result(self.lie._solve(corners), t)
