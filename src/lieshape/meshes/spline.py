"""``lie-spline``: C1 interpolation of meshes through K >= 2 keyframes (thesis sec. 2.4.1, lifted to meshes).

Keys V_0 .. V_{K-1} at times t_0 < ... < t_{K-1} (uneven allowed); tau = (t - t_k) / d_k in [0, 1] on segment k,
d_k = t_{k+1} - t_k, and the Hermite weights a(tau) = tau (1 - tau)^2, b(tau) = tau^2 (tau - 1) (0 at both ends,
slope 1 at 0 and at 1 respectively). Two keys: exactly the ``lie-winding`` path. More keys, two models:

``paths`` (the default): segment k is a two-key path P_k from key k to key k+1 (``segment``, by default the
``lie-winding`` path with its per-element twists, windings and straight stretch), made C1 by a vertex correction
that vanishes at both keys,

    x(t) = P_k(tau) + a(tau) d_k (V_k - S_k) + b(tau) d_k (V_{k+1} - E_k),

with S_k, E_k the path's own vertex velocities per unit time at its start and end (central differences of step
``VELOCITY_STEP``) and V_k the key velocity: the two one-sided velocities at key k weighted as the three-key
parabola weights two chords (``hermite_velocities``). Where consecutive paths already join smoothly (a steady
twist or bend) the correction is 0 and the spline is lie-winding per segment; with straight segments (linear
blending) it is the Catmull-Rom spline. Beyond the ends: the end segment's path with its correction continued along
its slope. One path set-up (for lie-winding, a Poisson factorisation) per segment.

``algebra``: per element the curve in M of eqs. 2.5-2.6 with local velocities. Segment k is a geodesic times a
correction that vanishes at both ends::

    N_k(tau) = K_k exp(tau X_k) exp(h_k(tau)),  h_k(tau) = a(tau) (d_k W_k - X_k) + b(tau) (d_k W_{k+1} - X_k)

with X_k = log(K_k^-1 K_{k+1}) (one branch per element, below) and W_k the body velocity at key k per unit time.
N_k(0) = K_k, N_k(1) = K_{k+1}, and the time derivatives at the ends are K_k W_k and K_{k+1} W_{k+1}: C1 through
every key. The thesis' global recurrence for B_i (eq. 2.6) is numerically unstable over many keys
(``affine.spline``); here the velocities are local: W_k = (d_k X_{k-1} / d_{k-1} + d_{k-1} X_k / d_k) / (d_{k-1} +
d_k), the derivative of the parabola through three keys (Catmull-Rom for even times, exact for quadratic motion in
a vector space), and at the ends the parabola's end derivative W_0 = 2 X_0 / d_0 - W_1 (and mirrored), so a
constant-speed one-parameter motion is reproduced exactly. Outside [t_0, t_{K-1}] the curve continues along the end
velocity, K_0 exp((t - t_0) W_0). Branches: per segment the rotation part of X_k is unwrapped over the dual graph
(``unwrap``, as ``lie-unwrap``), then each later segment's whole turns per connected component are the ones nearest
to the previous segment's rotation vectors, so a steady spin keeps its branch along the whole sequence; the
translation part is recomputed for the branch (``unwrap.translation_for_rotation``). Vertices per frame: every
element's corners by one fused kernel (``_spline_kernel``), Poisson (factored once on the first key) or the thesis'
least squares; the placement weights (``base.placement_weights``) per key from the turning of the neighbouring
segments, linear in time between keys, so the vertex path is C1 at the keys too.

``tension`` (Kochanek-Bartels): every key velocity scaled by 1 - tension (0: the above; 1: the curve stops at each
key). Keys sparser than about half the motion's period (a gallop keyed every 8 of its 12 frames) alias: no velocity
estimated from the keys is better than none there, and tension 1 is the better choice.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.sparse.csgraph import connected_components

from ..elements import group_of
from ..errors import LieshapeError
from ..groups import Element
from ..io.arrays import check_times
from ._spline_kernel import place_components, spline_corners
from .base import check_pair, check_time, finite_result, placement_weights, reconstruct_elements
from .dual_graph import dual_graph
from .encoding import encode_mesh
from .fast_frames import _canonical_C
from .ordering import least_stretch_ordering
from .reconstruct import PoissonReconstructor, make_reconstructor
from .unwrap import TWO_PI, principal_axis, translation_for_rotation, unwrap_rotations
from .winding import WindingInterpolation

__all__ = ["MODELS", "MeshSpline", "hermite_velocities", "key_velocities"]

MODELS = ("paths", "algebra")
NO_ELEMENTS = "this spline is made of two-key paths, which have no elements of M (model 'algebra' has)"
VELOCITY_STEP = 1e-4  # the segments' end velocities by central differences of this step in their parameter


def key_velocities(X: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Velocities (K, ...) per unit time at the keys from the segment steps X (K-1, ...) over durations d (K-1,):
    the three-key parabola's derivative inside, its end derivative at both ends (module docstring). Works on any
    vector space of steps (tangents of M^n, vertex displacements)."""
    slope = X / d.reshape((-1,) + (1,) * (X.ndim - 1))
    return hermite_velocities(slope, slope, d)


def hermite_velocities(starts: np.ndarray, ends: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Velocities (K, ...) per unit time at the keys from each segment's own velocity at its start and its end
    (K-1, ...), over durations d (K-1,): inside, the two one-sided velocities weighted as the three-key parabola
    weights the two chords, (d_k ends_{k-1} + d_{k-1} starts_k) / (d_{k-1} + d_k); at an end key, the velocity
    whose correction mirrors the one at the segment's other key (for straight segments, whose velocities are their
    chords, the parabola's end derivative 2 X_0 / d_0 - W_1). One segment keeps its own velocities."""
    d = d.reshape((-1,) + (1,) * (starts.ndim - 1))
    W = np.empty((len(starts) + 1,) + starts.shape[1:])
    if len(starts) == 1:
        W[0], W[1] = starts[0], ends[0]
        return W
    W[1:-1] = (d[1:] * ends[:-1] + d[:-1] * starts[1:]) / (d[:-1] + d[1:])
    W[0] = starts[0] - (W[1] - ends[0])
    W[-1] = ends[-1] - (W[-2] - starts[-1])
    return W


def hermite_weights(tau):
    """The two Hermite basis functions with value 0 at both ends and unit slope at 0 and at 1, at ``tau``."""
    return tau * (1.0 - tau) ** 2, tau * tau * (tau - 1.0)


def locate(t: float, times: np.ndarray) -> tuple[int, float]:
    """Segment index k (0 .. K-2) and its local parameter tau = (t - t_k) / d_k (< 0 or > 1 outside)."""
    k = int(np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2))
    return k, (t - times[k]) / (times[k + 1] - times[k])


def _whole_turns(w: np.ndarray, previous: np.ndarray, labels: np.ndarray, n: int) -> np.ndarray:
    """``w`` (m, 3) moved by whole turns per component (the same count for each element of one component, so the
    spatial unwrapping stays) to be nearest to ``previous`` (m, 3) in the least-squares sense."""
    theta, axis = principal_axis(w)
    gap = np.sum(axis * (previous - w), axis=1)
    count = np.maximum(np.bincount(labels, weights=(theta > 1e-12).astype(float), minlength=n), 1.0)
    turns = np.round(np.bincount(labels, weights=gap, minlength=n) / count / TWO_PI)
    return w + TWO_PI * turns[labels][:, None] * axis


class MeshSpline:
    """Vertices at any time along the C1 ``lie-spline`` through key meshes ``keys`` (K, n, 3) with faces or tets F.

    ``times`` (K,): the keys' times (default 0, 1, ..., K-1), strictly increasing. ``evaluate(t)`` (or calling the
    object) returns the vertices (n, 3) at t; any real t (outside the keys' times: extrapolation). ``model``:
    ``"paths"`` (the default with Poisson reconstruction) or ``"algebra"`` (the default with ``reconstruct="ls"``,
    which lie-winding does not offer; ``canonical`` is its canonical element); ``segment``: the ``paths`` model's
    two-key path, a class called as ``segment(V0, V1, F, reconstruct)`` whose instances take t in [0, 1]
    (default ``WindingInterpolation``); ``tension``: Kochanek-Bartels tension of the key velocities (module
    docstring). Two keys: the ``segment`` path (lie-winding) whatever the model.
    """

    method = "lie-spline"

    def __init__(
        self,
        keys,
        F,
        times=None,
        reconstruct: str = "poisson",
        canonical=None,
        model: str | None = None,
        tension: float = 0.0,
        segment: Callable[..., Callable[[float], np.ndarray]] | None = None,
    ):
        keys = [np.asarray(V, dtype=float) for V in keys]
        if len(keys) < 2:
            raise LieshapeError(f"a spline needs at least two keyframes, got {len(keys)}")
        for V in keys[1:]:
            check_pair(keys[0], V, F)
        self.F = np.asarray(F, dtype=np.int64)
        self.keys = np.stack(keys)
        self.times = np.arange(float(len(keys))) if times is None else check_times(times, len(keys))
        self.reconstruct, self.canonical = reconstruct, canonical
        self.model = ("paths" if reconstruct == "poisson" else "algebra") if model is None else model
        if self.model not in MODELS:
            raise LieshapeError(f"unknown spline model {self.model!r}; choose one of {', '.join(MODELS)}")
        self.tension = float(tension)
        if not np.isfinite(self.tension):
            raise LieshapeError(f"the tension must be a finite number, got {tension}")
        self._segments: list[Callable[[float], np.ndarray]] = []
        if len(keys) == 2:  # the two-key path (lie-winding unless ``segment`` is given), on the keys' time scale
            self._pair: Callable[[float], np.ndarray] | None = (segment or WindingInterpolation)(
                keys[0], keys[1], F, reconstruct
            )
            return
        self._pair = None
        if self.model == "paths":
            self._path_segments(WindingInterpolation if segment is None else segment, reconstruct)
        else:
            self._algebra_curves(reconstruct, canonical)

    def _algebra_curves(self, reconstruct: str, canonical) -> None:
        """The ``algebra`` model: per element the steps X, key velocities W and placement weights of the curve in
        M (module docstring), and the tables of the fused frame."""
        keys = self.keys
        G = self.group = group_of(self.F.shape[1])
        self.F_paths = least_stretch_ordering(self.keys[0], self.keys[1:], self.F)
        el = [encode_mesh(V, self.F_paths, canonical) for V in self.keys]
        self.key_elements = Element(*(np.stack(parts) for parts in zip(*el, strict=True)))  # (K, m, ...)
        K, m = len(keys), len(self.F)
        X = np.stack([G.between(el[k], el[k + 1]) for k in range(K - 1)])  # principal logs, (K-1, m, dim)
        reliability = np.ones((K - 1, m))
        adjacency = dual_graph(self.F_paths)
        n_comp, labels = connected_components(adjacency, directed=False)
        rigid = G.factors[0]
        for k in range(K - 1):
            w = unwrap_rotations(X[k, :, :3], adjacency)
            if k:
                w = _whole_turns(w, X[k - 1, :, :3], labels, n_comp)
            step = rigid.exp(X[k, :, :6])  # relative rigid motion E_k^-1 E_{k+1}
            X[k, :, 3:6], reliability[k] = translation_for_rotation(w, step[:, :3, 3])
            X[k, :, :3] = w
        self.X = X
        self.W = (1.0 - self.tension) * key_velocities(X, np.diff(self.times))
        turning = np.linalg.norm(X[:, :, :3], axis=2)
        turn_at = np.maximum(np.r_[turning[:1], turning], np.r_[turning, turning[-1:]])  # (K, m): both sides
        rel_at = np.minimum(np.r_[reliability[:1], reliability], np.r_[reliability, reliability[-1:]])
        self.key_weights = placement_weights(turn_at, rel_at)
        self.reconstructor = make_reconstructor(reconstruct, self.keys[0], self.F_paths)
        self._key_parts = tuple(np.ascontiguousarray(p, dtype=float) for p in self.key_elements)
        self._C = _canonical_C(canonical, self.F.shape[1])
        self._fast = isinstance(self.reconstructor, PoissonReconstructor)
        if self._fast:  # the placement's components: vertex and element labels (-1: in none)
            self._vertex_labels = np.full(len(self.keys[0]), -1, dtype=np.int64)
            for j, members in enumerate(self.reconstructor.free_components):
                self._vertex_labels[members] = j
            self._element_labels = np.ascontiguousarray(self._vertex_labels[self.F_paths[:, 0]])

    def _path_segments(self, segment, reconstruct: str) -> None:
        """The ``paths`` model: one two-key path per segment and the vertex corrections that make the curve C1
        (module docstring)."""
        keys, d = self.keys, np.diff(self.times)
        self._segments = [segment(keys[k], keys[k + 1], self.F, reconstruct) for k in range(len(d))]
        h = VELOCITY_STEP
        starts = np.stack([(p(h) - p(-h)) / (2.0 * h * dk) for p, dk in zip(self._segments, d, strict=True)])
        ends = np.stack([(p(1.0 + h) - p(1.0 - h)) / (2.0 * h * dk) for p, dk in zip(self._segments, d, strict=True)])
        self.velocities = (1.0 - self.tension) * hermite_velocities(starts, ends, d)  # (K, n, 3) per unit time
        self._start_fix = d[:, None, None] * (self.velocities[:-1] - starts)
        self._end_fix = d[:, None, None] * (self.velocities[1:] - ends)

    def _paths_at(self, t: float) -> np.ndarray:
        """Vertices at t of the ``paths`` model: segment k's path plus a (tau) d_k (V_k - S_k) +
        b (tau) d_k (V_{k+1} - E_k); beyond the ends the end segment's path with its correction continued along
        its slope there."""
        T = self.times
        if t < T[0]:
            tau = (t - T[0]) / (T[1] - T[0])
            return self._segments[0](tau) + tau * self._start_fix[0]
        if t > T[-1]:
            tau = (t - T[-2]) / (T[-1] - T[-2])
            return self._segments[-1](tau) + (tau - 1.0) * self._end_fix[-1]
        k, tau = locate(t, T)
        a, b = hermite_weights(tau)
        return self._segments[k](tau) + a * self._start_fix[k] + b * self._end_fix[k]

    @property
    def n_keys(self) -> int:
        return len(self.keys)

    def _algebra_step(self, t: float) -> tuple[int, np.ndarray, np.ndarray, np.ndarray, float, float, float, float]:
        """The key k whose element N(t) starts from, and (X, W0, W1, tau, a, b, d) with
        N(t) = K_k exp(tau X) exp(a (d W0 - X) + b (d W1 - X)): inside segment k its step, the velocities at its
        ends and the Hermite weights; at the ends and beyond the end velocity with a = b = 0 (no correction)."""
        T = self.times
        if t <= T[0] or t >= T[-1]:  # ends and beyond: along the end velocity
            end = 0 if t <= T[0] else len(T) - 1
            W = self.W[end]
            return end, W, W, W, t - T[end], 0.0, 0.0, 0.0
        k, tau = locate(t, T)
        a, b = hermite_weights(tau)
        return k, self.X[k], self.W[k], self.W[k + 1], tau, a, b, T[k + 1] - T[k]

    def elements(self, t: float) -> Element:
        """Every element's point of M at time t (K >= 3), leading axis m: the numpy reference of ``corners``."""
        if self._pair is not None or self._segments:
            raise LieshapeError(NO_ELEMENTS)
        G = self.group
        k, X, W0, W1, tau, a, b, d = self._algebra_step(float(t))
        at = G.compose(self.key_elements.take(k), G.exp(tau * X))
        return at if a == b == 0.0 else G.compose(at, G.exp(a * (d * W0 - X) + b * (d * W1 - X)))

    def corners(self, t: float, out: np.ndarray | None = None) -> np.ndarray:
        """Every element's corners (m, k, 3) at time t (K >= 3), decoded on its own: ``decode(elements(t))``
        by the fused kernel (``_spline_kernel.spline_corners``)."""
        if self._pair is not None or self._segments:
            raise LieshapeError(NO_ELEMENTS)
        k, X, W0, W1, tau, a, b, d = self._algebra_step(float(t))
        E, A, s = self._key_parts
        out = np.empty((len(self.F), self.F.shape[1], 3)) if out is None else out
        return spline_corners(E[k], A[k], s[k], X, W0, W1, tau, a, b, d, self._C, out)

    def placement(self, t: float) -> np.ndarray:
        """Placement weights (m,) at time t: the keys' weights, linear in time between them."""
        k, tau = locate(float(t), self.times)
        tau = min(max(tau, 0.0), 1.0)
        return (1.0 - tau) * self.key_weights[k] + tau * self.key_weights[k + 1]

    def evaluate(self, t: float) -> np.ndarray:
        """Vertices (n, 3) at time t."""
        t = check_time(t)
        if self._pair is not None:
            return self._pair((t - self.times[0]) / (self.times[1] - self.times[0]))
        if self._segments:
            return finite_result(self._paths_at(t), t)
        if not self._fast:
            return reconstruct_elements(self.elements(t), self.reconstructor, self.canonical, self.placement(t))
        with np.errstate(over="ignore", invalid="ignore"):
            corners = finite_result(self.corners(t), t, "element corners")
            rec = self.reconstructor
            x = np.zeros((rec.n, 3))
            x[rec.free] = rec.solve_free((rec.R @ corners.reshape(-1, 3))[rec.free])
            n_comp = len(rec.free_components)
            shift = place_components(x, corners, self.F_paths, self.placement(t), self._element_labels, n_comp)
            placed = self._vertex_labels >= 0
            x[placed] += shift[self._vertex_labels[placed]]
            return finite_result(x, t)

    __call__ = evaluate


def spline_pair(V0, V1, F, reconstruct: str = "poisson") -> MeshSpline:
    """The registry's two-mesh form of ``lie-spline`` (keys at t = 0 and 1)."""
    V0, V1, F = check_pair(V0, V1, F)
    return MeshSpline([V0, V1], F, reconstruct=reconstruct)
