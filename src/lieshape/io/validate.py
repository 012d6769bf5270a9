"""Validating triangle and tetrahedral meshes (``io.meshes.read_mesh`` validates every mesh it reads).

A mesh is refused, in one line naming the file, for indices out of range, degenerate (zero-area or zero-volume)
elements, duplicate elements, inverted tetrahedra and inconsistently oriented faces (against their neighbours
across shared edges), with counts and the first indices of each problem; ``repair=True`` drops or flips what can be
fixed, with a ``MeshRepairWarning`` saying what it changed. The size test is relative (``DEGENERATE_TOL``), so it
does not depend on the mesh's units.
"""

from __future__ import annotations

import warnings

import numpy as np
from numpy.typing import ArrayLike

from ..errors import DegenerateElementError, LieshapeError

#: An element is degenerate when twice its area (triangle) or six times its volume (tet) is at most
#: ``DEGENERATE_TOL`` times its longest edge squared (cubed).
DEGENERATE_TOL = 1e-12


class MeshValidationError(LieshapeError):
    """A mesh failed validation. ``problems`` maps each problem (e.g. ``"faces are degenerate (zero area)"``) to
    the element (or vertex) indices concerned; ``indices`` are those of the first problem; ``repairable``: whether
    ``repair=True`` fixes every problem (drops or flips those elements)."""

    repairable = False

    def __init__(self, name: str, problems: list[tuple[str, np.ndarray, int]], repairable: bool = False):
        self.repairable = repairable
        parts = [str(DegenerateElementError(what, idx, total)) for what, idx, total in problems]
        LieshapeError.__init__(self, f"{name}: " + "; ".join(parts))
        self.problems = {what: np.asarray(idx, dtype=int) for what, idx, _ in problems}
        self.indices = np.asarray(problems[0][1], dtype=int)


class DegenerateMeshError(MeshValidationError, DegenerateElementError):
    """Validation found degenerate, inverted or inconsistently oriented elements (also a DegenerateElementError)."""


class MeshRepairWarning(UserWarning):
    """``repair=True`` changed a mesh; the message says what was dropped or flipped."""


def validate_mesh(
    V: ArrayLike, F: ArrayLike, name: str = "mesh", repair: bool = False, *, tol: float = DEGENERATE_TOL
) -> tuple[np.ndarray, np.ndarray]:
    """Check a mesh and return ``(V, F)`` as float64 / int64 arrays; raise a one-line LieshapeError on problems.

    Checks: shapes, indices in range, finite coordinates (these always raise), then degenerate elements (repeated
    vertex or zero area / volume relative to the longest edge, see ``DEGENERATE_TOL``), duplicate elements (same
    vertex set as an earlier one), orientation (triangles: every edge shared by exactly two faces is used once in
    each direction; faces disagreeing with the majority of their connected component are reported; edges used by
    more than two faces are allowed and ignored; tets: inverted = negative volume). ``repair=True`` drops
    degenerate and duplicate elements and flips the wrongly oriented ones (warning with a
    :class:`MeshRepairWarning`); non-orientable components cannot be repaired.

    Example::

        V, F = validate_mesh(V, F, name="my mesh")
        V, F = validate_mesh(V, F, repair=True)
    """
    return _validate(V, F, name, repair, tol, stacklevel=3)


def _validate(
    vertices: ArrayLike, elements: ArrayLike, name: str, repair: bool, tol: float, stacklevel: int
) -> tuple[np.ndarray, np.ndarray]:
    V, F = _check_arrays(vertices, elements, name)
    n, m = len(V), len(F)
    tet = F.shape[1] == 4
    elem = "tets" if tet else "faces"

    bad_range = np.flatnonzero(((F < 0) | (F >= n)).any(axis=1))
    if bad_range.size:
        raise MeshValidationError(name, [(f"{elem} index vertices out of range [0, {n})", bad_range, m)])
    bad_v = np.flatnonzero(~np.isfinite(V).all(axis=1))
    if bad_v.size:
        raise MeshValidationError(name, [("vertices have non-finite coordinates", bad_v, n)])

    P = _scaled_elements(V, F)
    measure = _measure(P)
    degenerate = _degenerate(P, F, measure, tol)
    duplicate = _duplicates(F, ~degenerate)
    keep = ~(degenerate | duplicate)
    if tet:
        wrong = keep & (measure < 0)
        nonorientable = np.zeros(m, dtype=bool)
    else:
        wrong, nonorientable = _misoriented_faces(F, keep, n)

    misoriented = (
        "tets are inverted (negative volume)"
        if tet
        else "faces are inconsistently oriented (against the majority of their component)"
    )
    checks = [
        (f"{elem} are degenerate (zero {'volume' if tet else 'area'})", degenerate),
        (f"{elem} are duplicates (same vertices as an earlier one)", duplicate),
        (misoriented, wrong),
        ("faces lie in non-orientable components", nonorientable),
    ]
    problems: list[tuple[str, np.ndarray, int]] = [
        (what, np.flatnonzero(mask), m) for what, mask in checks if mask.any()
    ]
    if not problems:
        return V, F
    if repair and nonorientable.any():
        what = "faces lie in non-orientable components (cannot repair)"
        raise MeshValidationError(name, [(what, np.flatnonzero(nonorientable), m)])
    if not repair:
        kind = DegenerateMeshError if (degenerate.any() or wrong.any()) else MeshValidationError
        raise kind(name, problems, repairable=not nonorientable.any())

    F = F.copy()
    F[wrong] = F[wrong][:, [0, 1, 3, 2] if tet else [0, 2, 1]]
    F = F[keep]
    counts = [
        (degenerate, "degenerate", "dropped"),
        (duplicate, "duplicate", "dropped"),
        (wrong, "inverted" if tet else "misoriented", "flipped"),
    ]
    done = ", ".join(f"{mask.sum()} {what} {elem} {verb}" for mask, what, verb in counts if mask.any())
    warnings.warn(f"{name}: repaired: {done}", MeshRepairWarning, stacklevel=stacklevel)
    return V, F


def _geometry_ok(V: np.ndarray, F: np.ndarray, tol: float = DEGENERATE_TOL) -> bool:
    """The checks that depend on coordinates only (finite, not degenerate, tets not inverted), for arrays whose
    element list already passed :func:`validate_mesh`."""
    if not np.isfinite(V).all():
        return False
    P = _scaled_elements(V, F)
    measure = _measure(P)
    if F.shape[1] == 4 and (measure < 0).any():
        return False
    return not _degenerate(P, F, measure, tol).any()


def _check_arrays(vertices: ArrayLike, elements: ArrayLike, name: str) -> tuple[np.ndarray, np.ndarray]:
    V = np.asarray(vertices)
    F = np.asarray(elements)
    if V.ndim != 2 or V.shape[1] != 3 or V.dtype.kind not in "fiu":
        raise LieshapeError(f"{name}: vertices must be an (n, 3) array of numbers, got shape {V.shape} {V.dtype}")
    if F.ndim != 2 or F.shape[1] not in (3, 4):
        raise LieshapeError(f"{name}: elements must be an (m, 3) or (m, 4) array, got shape {F.shape}")
    if F.dtype.kind not in "iu":
        if F.dtype.kind != "f" or not np.all(np.isfinite(F) & (F == np.round(F))):
            raise LieshapeError(f"{name}: element indices must be integers, got dtype {F.dtype}")
    if len(V) == 0 or len(F) == 0:
        raise LieshapeError(f"{name}: empty mesh ({len(V)} vertices, {len(F)} elements)")
    return V.astype(np.float64), F.astype(np.int64)


def _scaled_elements(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Each element's corners (m, k, 3) relative to its first, scaled by a power of 2 (exact) to a largest offset
    in [0.5, 1): the relative size test and the orientation below then neither overflow (1e150) nor underflow
    (1e-150), and they do not change (the scaling is exact)."""
    P = V[F] - V[F[:, :1]]
    big = np.abs(P).max(axis=(1, 2))
    _, ex = np.frexp(np.where(np.isfinite(big), big, 1.0))
    return np.ldexp(P, -ex[:, None, None])


def _signed_measure(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Twice the triangle area (unsigned) or six times the signed tet volume."""
    return _measure(V[F])


def _measure(P: np.ndarray) -> np.ndarray:
    """``_signed_measure`` of corners P (m, k, 3)."""
    e1, e2 = P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]
    if P.shape[1] == 3:
        return np.linalg.norm(np.cross(e1, e2), axis=1)
    return np.einsum("ij,ij->i", np.cross(e1, e2), P[:, 3] - P[:, 0])


def _degenerate(P: np.ndarray, F: np.ndarray, measure: np.ndarray, tol: float) -> np.ndarray:
    """Repeated corners, or measure <= tol * longest edge^(k-1), on the scaled corners P of ``_scaled_elements``."""
    k = F.shape[1]
    S = np.sort(F, axis=1)
    repeated = (S[:, 1:] == S[:, :-1]).any(axis=1)
    longest = np.zeros(len(F))
    for i in range(k):
        for j in range(i + 1, k):
            longest = np.maximum(longest, np.linalg.norm(P[:, i] - P[:, j], axis=1))
    return repeated | (np.abs(measure) <= tol * longest ** (k - 1))


def _duplicates(F: np.ndarray, candidates: np.ndarray) -> np.ndarray:
    """Elements (among ``candidates``) whose vertex set equals an earlier candidate's."""
    idx = np.flatnonzero(candidates)
    dup = np.zeros(len(F), dtype=bool)
    if idx.size:
        _, first = np.unique(_row_keys(np.sort(F[idx], axis=1)), return_index=True)
        later = np.ones(idx.size, dtype=bool)
        later[first] = False
        dup[idx[later]] = True
    return dup


def _row_keys(S: np.ndarray) -> np.ndarray:
    """One int64 per row, equal exactly for equal rows (non-negative ints), without overflow."""
    key = S[:, 0].copy()
    for c in range(1, S.shape[1]):
        base = int(S[:, c].max(initial=0)) + 1
        if int(key.max(initial=0)) >= (2**62) // base:
            key = np.unique(key, return_inverse=True)[1].ravel()
        key = key * base + S[:, c]
    return key


def _misoriented_faces(F: np.ndarray, keep: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(minority-oriented faces, faces in non-orientable components) among the ``keep`` faces."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import breadth_first_order, connected_components

    idx = np.flatnonzero(keep)
    G = F[idx]
    m = len(G)
    wrong = np.zeros(len(F), dtype=bool)
    nonorientable = np.zeros(len(F), dtype=bool)
    a, b = G.ravel(), G[:, [1, 2, 0]].ravel()
    face = np.repeat(np.arange(m), 3)
    key = np.minimum(a, b) * np.int64(n) + np.maximum(a, b)
    order = np.argsort(key, kind="stable")
    _, start, count = np.unique(key[order], return_index=True, return_counts=True)
    two = start[count == 2]
    h1, h2 = order[two], order[two + 1]
    f1, f2 = face[h1], face[h2]
    flip = (a[h1] < b[h1]) == (a[h2] < b[h2])  # same direction: the two faces disagree
    if not flip.any():
        return wrong, nonorientable

    ncomp, label = connected_components(coo_matrix((np.ones(len(f1)), (f1, f2)), shape=(m, m)), directed=False)
    # a virtual root joined to the first face of each component; one BFS spans everything
    _, rep = np.unique(label, return_index=True)
    rows = np.concatenate([f1, np.full(ncomp, m)])
    cols = np.concatenate([f2, rep])
    graph = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(m + 1, m + 1)).tocsr()
    _, pred = breadth_first_order(graph, m, directed=False, return_predecessors=True)
    pred[m] = m
    parity = coo_matrix((flip.astype(np.int8) + 1, (f1, f2)), shape=(m + 1, m + 1)).tocsr()
    parity = parity + parity.T
    acc = np.zeros(m + 1, dtype=np.int8)
    tree = np.arange(m)
    has_pred = pred[tree] != m
    acc[tree[has_pred]] = np.asarray(parity[pred[tree[has_pred]], tree[has_pred]]).ravel() - 1
    # pointer jumping: acc[f] becomes the XOR of parities on the path from f to the root
    up = pred.copy()
    while np.any(up != m):
        acc, up = acc ^ acc[up], up[up]
    bit = acc[:m].astype(bool)
    conflict = (bit[f1] ^ bit[f2]) != flip
    bad_comp = np.zeros(ncomp, dtype=bool)
    bad_comp[label[f1[conflict]]] = True
    ones = np.bincount(label, weights=bit, minlength=ncomp)
    sizes = np.bincount(label, minlength=ncomp)
    majority = ones > sizes - ones  # ties: the orientation of the component's first face wins
    wrong[idx] = (bit != majority[label]) & ~bad_comp[label]
    nonorientable[idx] = bad_comp[label]
    return wrong, nonorientable
