"""The real-time deformer of Algorithm 1 (thesis sec. 3.4): handle tangents blended with weights, exp, reconstruct.

Everything that depends only on the rest mesh and the handle set is done once in ``Deformer(...)``: encoding into
M^n, the dual-graph weights, the Poisson factorisation with every handle vertex as a hard constraint, and the
tables of the fused kernel (``_fast_update``). Each ``update(motions)`` then costs: the handle tangents d_k (a
few numbers per handle), one compiled pass over the elements with a free vertex (blend w_i = W_i d, exp, decode
and the Poisson right-hand side fused, nothing stored per element) and one solve. Handles land exactly where
asked. ``update_reference`` is the same computation by the generic path (D = W d for every element,
``corners_at``, ``PoissonReconstructor``); refinement and the data-driven blend take that path.

Tangent of a handle element: d = log(M_P,i^-1 M_P',i) (Alg. 1 line 6), except that a rotation given by axis and
angle keeps its angle whole: the rotation part of every element of the handle is -angle * axis (the left-trivialised
rotation part equals minus the world rotation vector, for every element), so 540 degrees twists 1.5 turns. The
handle's d_k is the mean over its elements (equal rotation parts; the translation parts differ per element and do
not matter for the Poisson reconstruction, which takes only linear parts and the handles' positions).
"""

from __future__ import annotations

import numpy as np

from ..elements import encode, group_of
from ..elements.edge_frames import edge_frames
from ..errors import LieshapeError, UnrepresentableError
from ..groups.se3 import nearest_rotation, polar_decomposition
from ..io.progress import stage
from ..meshes.base import check_time
from ..meshes.encoding import encode_mesh
from ..meshes.fast_frames import corners_at
from ..meshes.reconstruct import PoissonReconstructor
from ..meshes.unwrap import nearest_branch, translation_for_rotation
from ..registry import DEFAULT_HANDLE_WEIGHTS, HANDLE_WEIGHTS
from . import _fast_update as _fast
from .handles import Handle, Motion, check_disjoint

MAX_ANGLE = 2.0**40  # radians: float64 angles there are 2^-12 rad apart; beyond, the rounding soon spans turns


def _check_motions(motions: list[Motion], t: float) -> None:
    """t finite, and every handle's rotation angle at t within MAX_ANGLE: a larger angle is a float but hardly a
    rotation (its neighbouring floats are far apart on the circle), and its blends overflow the kernels' norms."""
    check_time(t)
    for k, m in enumerate(motions):
        if m.rotation is not None:
            big = float(np.abs(m.rotation).max(initial=0.0)) * abs(t)
            if not big <= MAX_ANGLE:
                raise LieshapeError(
                    f"handle {k}: rotation angle {np.degrees(big):.3g} degrees is beyond the supported "
                    f"{np.degrees(MAX_ANGLE):.3g} (float64 no longer resolves the turn)"
                )


class Deformer:
    """Setup once for a rest mesh (V, F) and a list of handle element sets; ``update`` per new handle motions.

    ``weights``: ``"bbw"`` (bounded biharmonic on the dual graph), ``"biharmonic"`` (unconstrained, cheaper) or
    an (m, k) array; default ``registry.DEFAULT_HANDLE_WEIGHTS``. The long steps are reported as stages
    (``io.progress``).
    """

    def __init__(self, V, F, handles: list[np.ndarray], weights=DEFAULT_HANDLE_WEIGHTS, cache_dir=None):
        self.V = np.asarray(V, dtype=float)
        self.F = np.asarray(F, dtype=np.int64)
        self.group = group_of(self.F.shape[1])
        self.handles = [np.unique(np.asarray(h, dtype=np.int64)) for h in handles]
        if not self.handles:
            raise LieshapeError("a deformation needs at least one handle")
        held = np.zeros(len(self.V), dtype=bool)
        held[self.F[np.concatenate(self.handles)].ravel()] = True
        if held[self.F.ravel()].all():  # no free vertex: nothing to solve for (and an empty system for the solver)
            raise LieshapeError(
                "the handles hold every vertex of the mesh: nothing is left to deform (leave elements out of them)"
            )
        self.base = encode_mesh(self.V, self.F)
        self.W = self._weights(weights, cache_dir)
        self.handle_vertices = [np.unique(self.F[h]) for h in self.handles]
        check_disjoint(self.F, self.handles)
        owner = np.full(len(self.V), -1)
        for k, hv in enumerate(self.handle_vertices):
            owner[hv] = k
        self.constrained = np.flatnonzero(owner >= 0)
        self._owner = owner[self.constrained]
        stage(f"factorising ({len(self.V)} vertices)")
        self.reconstructor = PoissonReconstructor(self.V, self.F, self.constrained)
        self._handle_base = [self.base.take(h) for h in self.handles]
        self._handle_sel = [np.flatnonzero(self._owner == k) for k in range(len(self.handles))]
        self._handle_rest = [self.V[self.constrained[sel]] for sel in self._handle_sel]
        self._fast = None
        if not self.reconstructor.free_components:
            self._fast = _fast.FastUpdate(self.base, self.V, self.F, self.reconstructor, self.W)

    def _weights(self, weights, cache_dir) -> np.ndarray:
        m, k = len(self.F), len(self.handles)
        if isinstance(weights, str):
            from . import weights as bbw

            stage(f"handle weights ({weights}, {k} handles, {m} elements)")
            if HANDLE_WEIGHTS.check(weights) == "bbw":
                return bbw.bbw_dual(self.V, self.F, self.handles, cache_dir=cache_dir)
            return bbw.biharmonic_dual(self.V, self.F, self.handles)
        W = np.asarray(weights, dtype=float)
        if W.shape != (m, k):
            raise LieshapeError(f"weights must have shape ({m}, {k}), got {W.shape}")
        return W

    def centroid(self, elements) -> np.ndarray:
        """Mean position of the vertices of the given elements (default rotation centre of a handle)."""
        return self.V[np.unique(self.F[np.asarray(elements)])].mean(axis=0)

    def handle_tangents(self, motions: list[Motion], t: float = 1.0) -> list[np.ndarray]:
        """Per handle, the tangents (len(handle), dim) of its elements for the fraction t of its motion."""
        if len(motions) != len(self.handles):
            raise LieshapeError(f"{len(motions)} motions for {len(self.handles)} handles")
        return [self._handle_tangent(k, m, t) for k, m in enumerate(motions)]

    def _handle_tangent(self, k: int, m: Motion, t: float) -> np.ndarray:
        h, p = self.handles[k], self._handle_base[k]
        if m.fixed:
            return np.zeros((len(h), self.group.dim))
        if m.tangent is not None:
            return np.broadcast_to(t * m.tangent, (len(h), self.group.dim)).copy()
        T = m.matrix(t)
        corners = self.V[self.F[h]] @ T[:3, :3].T + T[:3, 3]
        D = self.group.between(p, encode(corners))
        if m.rotation is not None:  # keep the whole angle: branch -t * angle * axis, translation to match
            w = np.broadcast_to(-t * m.rotation, (len(h), 3))
            rel = self.group.factors[0].exp(D[:, :6])
            D[:, 3:6] = translation_for_rotation(w, rel[:, :3, 3])[0]
            D[:, :3] = w
        return D

    def _fast_dk(self, motions: list[Motion], t: float) -> np.ndarray:
        """The blended handle tangents d_k (k, dim) as far as the fast path reads them: rotation, shear, scale.

        A rigid motion's handle elements all share the rotation part -t * angle * axis (or 0) and keep their
        shape, so the shear and scale parts are 0 (the reference's are rounding noise about 0) and the translation
        parts are not read. Only a motion given as a matrix takes the reference tangents and their mean."""
        if len(motions) != len(self.handles):
            raise LieshapeError(f"{len(motions)} motions for {len(self.handles)} handles")
        dk = np.zeros((len(self.handles), self.group.dim))
        for k, m in enumerate(motions):
            if m.fixed:
                continue
            if m.tangent is not None:
                dk[k] = t * np.asarray(m.tangent, dtype=float)
            elif m.affine is not None:
                dk[k] = self._handle_tangent(k, m, t).mean(axis=0)
            elif m.rotation is not None:
                dk[k, :3] = -t * np.asarray(m.rotation, dtype=float)
        return dk

    def update(self, motions: list[Motion], t: float = 1.0, refine: int = 0, space=None, blend: float = 1.0):
        """Vertices (n, 3) of the mesh deformed by the handles' motions (the fraction t of each).

        ``refine`` > 0 (the ``lie-refined`` method, beyond the thesis): translating a handle blends only
        translations, so nothing turns (translation insensitivity, sec. 3.6). Each refinement step re-estimates
        every free element's rotation from the reconstructed mesh (the log branch nearest to the current one, so
        whole turns are kept), keeps the blended shear and scale, and reconstructs again: a local/global iteration
        in M^n, as ARAP alternates rotations and positions.

        ``space`` (a ``data_driven.DeformationSpace``) and ``blend`` b: Alg. 2, D -> (1 - b) D + b Pi(D).

        Without refinement or a space (and with every connected component holding a handle vertex)
        this is the fused path of ``_fast_update``; it equals ``update_reference`` to rounding.
        """
        _check_motions(motions, t)
        with np.errstate(over="ignore", invalid="ignore"):  # overflow: the error below, not a warning and NaN
            if self._fast is not None and not refine and space is None:
                dk = self._fast_dk(motions, t)
                X = self._fast(dk, self._handle_values(motions, t, None, dk))
            else:
                X = self.update_reference(motions, t, refine, space, blend)
        if not np.isfinite(X).all():
            raise UnrepresentableError(
                "the deformed mesh overflows float64 (a handle's translation, shear or scale is too large)"
            )
        return X

    def update_reference(self, motions: list[Motion], t: float = 1.0, refine: int = 0, space=None, blend=1.0):
        """``update`` by the generic path: every element's tangent, ``corners_at``, ``PoissonReconstructor``."""
        tangents = self.handle_tangents(motions, t)
        dk = np.stack([d.mean(axis=0) for d in tangents])  # (k, dim)
        D = self.W @ dk
        for h, d in zip(self.handles, tangents, strict=True):
            D[h] = d
        if space is not None:  # Alg. 2: blend with the projection onto the learned deformation space
            D = space.blend(D, blend)
        values = self._handle_values(motions, t, D)
        X = self._solve(D, values)
        free = np.ones(len(self.F), dtype=bool)
        for h in self.handles:
            free[h] = False
        for _ in range(refine):
            D[free] = self._rerotated(D, X, free)
            X = self._solve(D, values)
        return X

    def _rerotated(self, D: np.ndarray, X: np.ndarray, free: np.ndarray) -> np.ndarray:
        """Tangents of the free elements whose linear maps keep their stretch (polar U of the blended map) but take
        the rotation (polar R) of the reconstructed mesh X: the local step of the refinement."""
        rest = self._frames(self.V[self.F[free]])
        blended = self._frames(corners_at(self.base.take(free), np.ascontiguousarray(D[free]), 1.0))
        actual = self._frames(X[self.F[free]])
        inv_rest = np.linalg.inv(rest)
        stretch = polar_decomposition(blended @ inv_rest)[1]  # polar U of the blended map
        R = nearest_rotation(actual @ inv_rest)  # polar R; the nearest proper rotation for inverted elements
        target = R @ stretch  # rest -> new linear map
        corners = self.V[self.F[free]]
        new = (corners - corners[:, :1]) @ np.swapaxes(target, 1, 2) + X[self.F[free]].mean(axis=1, keepdims=True)
        Dn = self.group.between(self.base.take(free), encode(new))
        Dn[:, :3] = nearest_branch(Dn[:, :3], D[free, :3])
        return Dn

    @staticmethod
    def _frames(corners: np.ndarray) -> np.ndarray:
        """Edge frames (m, 3, 3): u1-u0, u2-u0 and u3-u0 (tets) or the normal scaled by 1/sqrt|n| (triangles)."""
        return edge_frames(corners, normal="sqrt")

    def _solve(self, D: np.ndarray, values: np.ndarray) -> np.ndarray:
        corners = corners_at(self.base, np.ascontiguousarray(D), 1.0)
        return self.reconstructor(corners, values)

    def _handle_values(self, motions, t, D, dk=None) -> np.ndarray:
        """Positions (len(constrained), 3) of the handle vertices. A ``tangent`` handle's vertices go where its
        own elements put them (the mean over their corners), from D or, when D is None, from its d_k."""
        values = np.empty((len(self.constrained), 3))
        for k, m in enumerate(motions):
            sel = self._handle_sel[k]
            if m.tangent is not None:  # the handle's own elements decide where its vertices go
                h = self.handles[k]
                Dh = np.ascontiguousarray(D[h]) if D is not None else np.broadcast_to(dk[k], (len(h), len(dk[k])))
                corners = corners_at(self._handle_base[k], np.ascontiguousarray(Dh), 1.0)
                # the handle's vertices are constrained[sel] (sorted, as np.unique(F[h])): accumulate locally
                local = np.searchsorted(self.constrained[sel], self.F[h].ravel())
                acc = np.zeros((len(sel), 3))
                cnt = np.zeros(len(sel))
                np.add.at(acc, local, corners.reshape(-1, 3))
                np.add.at(cnt, local, 1.0)
                values[sel] = acc / cnt[:, None]
            elif m.fixed:
                values[sel] = self._handle_rest[k]
            else:
                T = m.matrix(t)
                values[sel] = self._handle_rest[k] @ T[:3, :3].T + T[:3, 3]
        return values


def deform(V, F, handles: list[Handle], weights=DEFAULT_HANDLE_WEIGHTS, t: float = 1.0, cache_dir=None) -> np.ndarray:
    """One-shot: ``Deformer(V, F, [h.elements ...]).update([h.motion ...], t)``."""
    return Deformer(V, F, [h.elements for h in handles], weights, cache_dir).update([h.motion for h in handles], t)
