"""As-rigid-as-possible deformation (Sorkine & Alexa 2007) with libigl's ARAP, for triangle and tet meshes.

The baseline the Lie-group deformer is compared against. ``ArapDeformer(V, F, handles)`` runs libigl's
``arap_precomputation`` once per handle set (cotangent Laplacian, its Cholesky factorisation with the handles as
known values, the covariance scatter matrices); each ``update(positions)`` then runs ``arap_solve``: ``iterations``
local-global steps, each = fit one rotation per vertex (spokes, spokes and rims) or per element (elements) by SVD,
then one back-substitution per coordinate. Handle vertices are hard constraints: libigl sets them to the given
positions (up to rounding, ~1e-15 relative), they are not a penalty.

Energies (libigl ``ARAP_ENERGY_TYPE_*``): ``"spokes_and_rims"`` (triangles' default), ``"spokes"`` (the original
Sorkine & Alexa energy), ``"elements"`` (tets' default; also for triangles). ``metrics.arap_energy`` evaluates
the spokes-and-rims / elements energies.

Vertices that no element uses are left where they are (or put at their handle position). Every connected
component of the mesh needs at least one handle vertex, else ARAP is undetermined and a LieshapeError says so.

Timing one iteration: ``ArapDeformer.iteration_time(positions)`` (best of a few solves with ``max_iter = 1``), or
``update`` with ``iterations=1`` and read ``last_solve_seconds``; ``precompute_seconds`` is the setup time.

Example::

    arap = ArapDeformer(V, F, handle_vertices)          # once per handle set
    V1 = arap.update(positions)                         # from the rest mesh, 10 iterations
    V2 = arap.update(positions2, warm=True)             # from the previous result (interactive dragging)
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from ..errors import LieshapeError

ENERGIES = ("spokes_and_rims", "spokes", "elements")


def _igl():
    try:
        import igl
    except ImportError:  # pragma: no cover - libigl is a test dependency here
        raise LieshapeError("ARAP needs libigl: pip install libigl") from None
    return igl


def _energy_type(energy: str | None, tri: bool):
    igl = _igl()
    energy = energy or ("spokes_and_rims" if tri else "elements")
    allowed = ENERGIES if tri else ("elements", "spokes")
    if energy not in allowed:
        kind = "triangles" if tri else "tets"
        raise LieshapeError(f"ARAP energy {energy!r} is not one of {', '.join(map(repr, allowed))} for {kind}")
    types = {
        "spokes_and_rims": igl.ARAP_ENERGY_TYPE_SPOKES_AND_RIMS,
        "spokes": igl.ARAP_ENERGY_TYPE_SPOKES,
        "elements": igl.ARAP_ENERGY_TYPE_ELEMENTS,
    }
    return energy, types[energy]


def _check_mesh(V, F) -> tuple[np.ndarray, np.ndarray]:
    V = np.asarray(V, dtype=float)
    F = np.asarray(F)
    if V.ndim != 2 or V.shape[1] != 3 or len(V) == 0:
        raise LieshapeError(f"vertices must be (n, 3) with n > 0, got shape {V.shape}")
    if not np.isfinite(V).all():
        raise LieshapeError(f"vertices must be finite ({int((~np.isfinite(V)).any(axis=1).sum())} are not)")
    if F.ndim != 2 or F.shape[1] not in (3, 4) or len(F) == 0:
        raise LieshapeError(f"elements must be (m, 3) triangles or (m, 4) tetrahedra, m > 0, got shape {F.shape}")
    if not np.issubdtype(F.dtype, np.integer):
        raise LieshapeError(f"element indices must be integers, got dtype {F.dtype}")
    if F.min() < 0 or F.max() >= len(V):
        raise LieshapeError(f"element indices must lie in [0, {len(V)}), got range [{F.min()}, {F.max()}]")
    return V, F.astype(np.int64)


def _check_handles(handle_vertices, n: int) -> np.ndarray:
    h = np.asarray(handle_vertices)
    if h.ndim != 1 or not (np.issubdtype(h.dtype, np.integer) or h.size == 0):
        raise LieshapeError(f"handle vertices must be a 1-D integer array, got shape {h.shape} dtype {h.dtype}")
    if h.size == 0:
        raise LieshapeError("ARAP needs at least one handle vertex")
    if h.min() < 0 or h.max() >= n:
        raise LieshapeError(f"handle vertex indices must lie in [0, {n}), got range [{h.min()}, {h.max()}]")
    return h.astype(np.int64)


class ArapDeformer:
    """libigl ARAP, precomputed once for a rest mesh and a handle vertex set; ``update`` per handle positions.

    ``V`` (n, 3), ``F`` (m, 3) triangles or (m, 4) tets, ``handle_vertices`` (k,) vertex indices (a vertex may be
    listed more than once if every listing gets the same position). ``energy``: ``"spokes_and_rims"`` (default for
    triangles), ``"spokes"`` or ``"elements"`` (default for tets). ``warm``: default initial guess of ``update``,
    False = the rest mesh (the same handle positions always give the same result), True = the previous result
    (what an interactive session does while a handle is dragged; converges further with every call).

    Attributes: ``precompute_seconds`` (setup time), ``last_solve_seconds`` (time of the last ``arap_solve``),
    ``result`` (last output or None), ``energy`` (name), ``iterations``.
    """

    def __init__(self, V, F, handle_vertices, iterations: int = 10, *, energy: str | None = None, warm: bool = False):
        self.V, self.F = _check_mesh(V, F)
        self.handle_vertices = _check_handles(handle_vertices, len(self.V))
        self.iterations = self._check_iterations(iterations)
        self.energy, etype = _energy_type(energy, self.F.shape[1] == 3)
        self.warm = bool(warm)
        self.result: np.ndarray | None = None
        self._last_positions: np.ndarray | None = None
        self.last_solve_seconds = 0.0
        n = len(self.V)
        self._unique, self._first = np.unique(self.handle_vertices, return_index=True)
        used = np.zeros(n, dtype=bool)
        used[self.F.ravel()] = True
        self._used = np.flatnonzero(used)  # solve on referenced vertices only
        local = np.full(n, -1, dtype=np.int64)
        local[self._used] = np.arange(len(self._used))
        self._F_local = local[self.F]
        on_mesh = used[self._unique]
        self._b_global = self._unique[on_mesh]  # handle vertices the solve sees, and where their positions sit
        self._b_pos = self._first[on_mesh]
        self._b = local[self._b_global].astype(np.int32)
        self._check_components()
        self._V_local = np.ascontiguousarray(self.V[self._used])
        self._etype = etype
        t0 = time.perf_counter()
        self._data = self._precompute()
        self.precompute_seconds = time.perf_counter() - t0

    def _precompute(self):
        """libigl's ARAP precomputation (its ARAPData), None when every vertex is a handle (nothing to solve)."""
        if len(self._b) == len(self._used):
            return None
        igl = _igl()
        data = igl.ARAPData()
        data.energy = self._etype
        data.max_iter = self.iterations
        try:
            igl.arap_precomputation(self._V_local, self._F_local, 3, self._b, data)
        except RuntimeError as exc:
            raise LieshapeError(f"libigl ARAP precomputation failed ({exc}); is the rest mesh degenerate?") from None
        return data

    def __getstate__(self) -> dict:  # picklable: libigl's ARAPData is not; it is precomputed again on unpickling
        state = self.__dict__.copy()
        state["_data"] = None
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._data = self._precompute()

    @staticmethod
    def _check_iterations(iterations) -> int:
        if isinstance(iterations, bool) or not isinstance(iterations, int | np.integer) or iterations < 1:
            raise LieshapeError(f"ARAP iterations must be an integer >= 1, got {iterations!r}")
        return int(iterations)

    def _check_components(self) -> None:
        k = len(self._used)
        m, c = self._F_local.shape
        rows = np.repeat(self._F_local, c, axis=1).ravel()
        cols = np.tile(self._F_local, (1, c)).ravel()
        graph = sp.csr_matrix((np.ones(m * c * c, dtype=np.int32), (rows, cols)), shape=(k, k))
        count, labels = connected_components(graph, directed=False)
        if len(self._b) == 0:
            raise LieshapeError("ARAP needs a handle vertex on the mesh (all handle vertices are unused by elements)")
        missing = np.setdiff1d(np.arange(count), labels[self._b])
        if len(missing):
            sizes = np.bincount(labels)[missing]
            raise LieshapeError(
                f"{len(missing)} of {count} connected components have no handle vertex ({int(sizes.sum())} vertices,"
                f" e.g. vertex {int(self._used[np.flatnonzero(labels == missing[0])[0]])}): ARAP is undetermined there"
            )

    def _positions(self, handle_positions) -> np.ndarray:
        P = np.asarray(handle_positions, dtype=float)
        k = len(self.handle_vertices)
        if P.shape != (k, 3):
            raise LieshapeError(f"handle positions must be ({k}, 3) for {k} handle vertices, got shape {P.shape}")
        if not np.isfinite(P).all():
            raise LieshapeError("handle positions must be finite")
        if len(self._unique) < k:  # repeated vertices must agree
            first = P[self._first[np.searchsorted(self._unique, self.handle_vertices)]]
            gap = np.linalg.norm(first - P, axis=1)
            scale = max(float(np.ptp(self.V, axis=0).max()), 1.0)
            if gap.max() > 1e-12 * scale:
                i = int(np.argmax(gap))
                raise LieshapeError(
                    f"handle vertex {int(self.handle_vertices[i])} is listed twice with different positions"
                )
        return P

    def update(self, handle_positions, *, warm: bool | None = None, iterations: int | None = None, initial_guess=None):
        """Deformed vertices (n, 3) for handle positions (k, 3), in the order of ``handle_vertices``.

        Initial guess: ``initial_guess`` (n, 3) if given, else the previous result if ``warm`` (default: the
        constructor's ``warm``) and there is one, else the rest mesh. ``iterations`` overrides the constructor's
        count for this call only.
        """
        P = self._positions(handle_positions)
        its = self.iterations if iterations is None else self._check_iterations(iterations)
        warm = self.warm if warm is None else warm
        if initial_guess is not None:
            U0 = np.asarray(initial_guess, dtype=float)
            if U0.shape != self.V.shape:
                raise LieshapeError(f"initial guess must be {self.V.shape}, got shape {U0.shape}")
        elif warm and self.result is not None:
            U0 = self.result
        else:
            U0 = self.V
        out = np.array(U0, dtype=float)
        out[self._unique] = P[self._first]
        bc = np.ascontiguousarray(P[self._b_pos])
        if self._data is not None:
            self._data.max_iter = its
            U = np.ascontiguousarray(U0[self._used])
            t0 = time.perf_counter()
            try:
                U = self._igl_solve(bc, U)
            finally:
                self._data.max_iter = self.iterations
            self.last_solve_seconds = time.perf_counter() - t0
            if not np.isfinite(U).all():
                raise LieshapeError("libigl ARAP returned non-finite positions (degenerate rest mesh?)")
            out[self._used] = U  # handles as libigl left them (exact up to rounding), not overwritten
        self.result = out
        self._last_positions = P
        return out.copy()

    def _igl_solve(self, bc: np.ndarray, U: np.ndarray) -> np.ndarray:
        return _igl().arap_solve(bc, self._data, U)

    def iteration_time(self, handle_positions=None, *, repeats: int = 3, iterations: int = 1) -> float:
        """Seconds per local-global iteration: best of ``repeats`` solves of ``iterations`` iterations each, from
        the rest mesh, divided by ``iterations``. Handle positions default to the last ones given (else the rest
        positions). Leaves ``result`` unchanged. Limit threads yourself (e.g. threadpoolctl) for one-core numbers.
        """
        if handle_positions is None:
            last = self._last_positions
            handle_positions = self.V[self.handle_vertices] if last is None else last
        P = self._positions(handle_positions)
        its = self._check_iterations(iterations)
        if self._data is None:
            return 0.0
        bc = np.ascontiguousarray(P[self._b_pos])
        best = np.inf
        self._data.max_iter = its
        try:
            for _ in range(max(1, int(repeats))):
                U = self._V_local.copy()
                t0 = time.perf_counter()
                self._igl_solve(bc, U)
                best = min(best, time.perf_counter() - t0)
        finally:
            self._data.max_iter = self.iterations
        return best / its


def arap_deform(
    V, F, handle_vertices, handle_positions, iterations: int = 10, energy: str | None = None, initial_guess=None
) -> np.ndarray:
    """Deformed vertices (n, 3): libigl ARAP with ``handle_vertices`` (k,) held at ``handle_positions`` (k, 3).

    One precomputation, then ``iterations`` local-global iterations from ``initial_guess`` (default: the rest
    mesh). ``energy``: ``"spokes_and_rims"`` (default for triangles), ``"spokes"``, ``"elements"`` (default for
    tets). See :class:`ArapDeformer` to reuse the precomputation for several handle positions.
    """
    arap = ArapDeformer(V, F, handle_vertices, iterations, energy=energy)
    return arap.update(handle_positions, initial_guess=initial_guess)
