"""Marker pairs between a source and a target mesh (thesis Alg. 4 line 2; Sumner & Popovic 2004's markers).

Two file forms:

- ``.cons`` (Sumner's): first line the number of pairs, then ``source_vertex, target_vertex`` per line, 0-based;
- ``.json``: ``{"pairs": [[s, t], ...], "kind": "vertex" | "face"}`` (``kind`` defaults to ``"vertex"``).

Alg. 4 puts its markers on the dual graphs, i.e. on faces. A vertex marker becomes the incident face of largest
area (:func:`vertex_faces`); face markers are used as given. Every marker must be a different face on each mesh.
Markers are one-to-one: a source vertex (or face) paired with two targets, or two sources with one target, is
refused (a typo in a marker file, most often) unless ``allow_many`` is given (``transfer --allow-many-markers``).
Indices are integers of at most 2**53 (``lieshape.io.json_files``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import LieshapeError
from ..io.json_files import read_json
from ..meshes.dual_laplacian import element_measures

__all__ = ["Markers", "check_one_to_one", "read_markers", "vertex_faces"]


@dataclass(frozen=True)
class Markers:
    """Marker pairs (k, 2) int (source, target), of vertices or of faces."""

    pairs: np.ndarray
    kind: str = "vertex"

    def __post_init__(self):
        pairs = np.asarray(self.pairs)
        if pairs.ndim != 2 or pairs.shape[1] != 2 or len(pairs) == 0:
            raise LieshapeError(f"markers: expected a non-empty list of [source, target] pairs, got {pairs.shape}")
        if self.kind not in ("vertex", "face"):
            raise LieshapeError(f"markers: kind must be 'vertex' or 'face', got {self.kind!r}")
        object.__setattr__(self, "pairs", pairs.astype(np.int64))

    def faces(self, VP, FP, VQ, FQ, name: str = "markers") -> tuple[np.ndarray, np.ndarray]:
        """Marker faces (k,) on the source and (k,) on the target; checks ranges and uniqueness."""
        s, t = self.pairs[:, 0], self.pairs[:, 1]
        if self.kind == "vertex":
            _check_range(s, len(VP), f"{name}: source vertex")
            _check_range(t, len(VQ), f"{name}: target vertex")
            fs, ft = vertex_faces(VP, FP, s, f"{name}: source"), vertex_faces(VQ, FQ, t, f"{name}: target")
        else:
            _check_range(s, len(FP), f"{name}: source face")
            _check_range(t, len(FQ), f"{name}: target face")
            fs, ft = s, t
        for side, f in (("source", fs), ("target", ft)):
            u, c = np.unique(f, return_counts=True)
            if (c > 1).any():
                raise LieshapeError(f"{name}: two markers fall on the same {side} face {int(u[c > 1][0])}")
        return fs, ft

    def points(self, VP, FP, VQ, FQ) -> tuple[np.ndarray, np.ndarray]:
        """Marker positions (k, 3) on the source and the target: the vertices, or the faces' centroids."""
        VP, VQ = np.asarray(VP, dtype=float), np.asarray(VQ, dtype=float)
        s, t = self.pairs[:, 0], self.pairs[:, 1]
        if self.kind == "vertex":
            return VP[s], VQ[t]
        return VP[np.asarray(FP)[s]].mean(axis=1), VQ[np.asarray(FQ)[t]].mean(axis=1)


def _check_range(idx: np.ndarray, n: int, what: str) -> None:
    bad = (idx < 0) | (idx >= n)
    if bad.any():
        raise LieshapeError(f"{what} {int(idx[bad][0])} out of range (0..{n - 1}); {int(bad.sum())} such marker(s)")


def vertex_faces(V, F, vertices, name: str = "mesh") -> np.ndarray:
    """For each vertex, an incident element: the one of largest area / volume not taken by an earlier vertex of the
    list (neighbouring markers get different faces). A LieshapeError if a vertex is in no free element.

    >>> from lieshape.shapes import bar
    >>> V, F = bar(segments=(2, 1, 1))
    >>> f = vertex_faces(V, F, [0, 1])
    >>> bool((F[f] == np.array([[0], [1]])).any(axis=1).all()), bool(f[0] != f[1])
    (True, True)
    """
    V = np.asarray(V, dtype=float)
    F = np.asarray(F, dtype=np.int64)
    vertices = np.asarray(vertices, dtype=np.int64)
    size = element_measures(V, F)
    rows = np.repeat(np.arange(len(F)), F.shape[1])
    corner_vertex = F.ravel()
    order = np.lexsort((-size[rows], corner_vertex))  # corners by vertex, largest element first
    v_sorted, r_sorted = corner_vertex[order], rows[order]
    start = np.searchsorted(v_sorted, vertices, side="left")
    stop = np.searchsorted(v_sorted, vertices, side="right")
    taken: set[int] = set()
    out = np.empty(len(vertices), dtype=np.int64)
    for q, (a, b) in enumerate(zip(start, stop, strict=True)):  # one short loop over the markers, not the mesh
        free = [int(f) for f in r_sorted[a:b] if int(f) not in taken]
        if not free:
            what = "is in no element" if a == b else "has no incident element left (all taken by other markers)"
            raise LieshapeError(f"{name} vertex {int(vertices[q])} {what}")
        out[q] = free[0]
        taken.add(free[0])
    return out


def read_markers(path, allow_many: bool = False) -> Markers:
    """Read a ``.cons`` or ``.json`` marker file (see the module docstring); one-to-one unless ``allow_many``."""
    p = Path(path)
    if p.suffix.lower() == ".json":
        data = read_json(p, "marker file")
        if not isinstance(data, dict) or "pairs" not in data:
            raise LieshapeError(f'{p}: expected {{"pairs": [[s, t], ...], "kind": "vertex"|"face"}}')
        unknown = set(data) - {"pairs", "kind"}
        if unknown:
            raise LieshapeError(f"{p}: unknown field {sorted(unknown)[0]!r}")
        pairs = data["pairs"]
        if not isinstance(pairs, list) or not all(
            isinstance(q, list) and len(q) == 2 and all(isinstance(x, int) and not isinstance(x, bool) for x in q)
            for q in pairs
        ):
            raise LieshapeError(f"{p}: 'pairs' must be a list of [source, target] integer pairs")
        rows, kind = pairs, data.get("kind", "vertex")
    else:
        rows, kind = _read_cons(p), "vertex"
    try:
        markers = Markers(np.array(rows, dtype=np.int64).reshape(-1, 2), kind)
    except LieshapeError as exc:
        raise LieshapeError(f"{p}: {exc}") from None
    if not allow_many:
        check_one_to_one(markers.pairs, str(p))
    return markers


def check_one_to_one(pairs: np.ndarray, name: str = "markers") -> None:
    """Refuse a source paired with two targets or a target with two sources (LieshapeError naming the first).

    >>> try:
    ...     check_one_to_one(np.array([[0, 5], [0, 6]]), "m.cons")
    ... except LieshapeError as exc:
    ...     print(str(exc).split(";")[0])
    m.cons: source 0 is paired with 2 targets (5, 6)
    """
    for col, side, other in ((0, "source", "targets"), (1, "target", "sources")):
        u, c = np.unique(pairs[:, col], return_counts=True)
        if (c > 1).any():
            x = int(u[c > 1][0])
            partners = ", ".join(str(int(y)) for y in pairs[pairs[:, col] == x, 1 - col][:5])
            raise LieshapeError(
                f"{name}: {side} {x} is paired with {int(c[c > 1][0])} {other} ({partners}); markers are "
                "one-to-one (--allow-many-markers allows many)"
            )


def _read_cons(p: Path) -> list[list[int]]:
    """The pairs of Sumner's ``.cons`` file: a count, then ``source, target`` per line (integers <= 2**53)."""
    from ..io.json_files import MAX_INT_DIGITS

    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        raise LieshapeError(f"{p}: cannot read the marker file") from None
    lines = [ln.strip() for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise LieshapeError(f"{p}: empty marker file")
    head = lines[0]
    if not head.isdigit() or len(head) > MAX_INT_DIGITS:
        raise LieshapeError(f"{p}: line 1 must be the number of marker pairs, got {head[:40]!r}")
    count = int(head)
    rows = []
    for i, ln in enumerate(lines[1:], start=2):
        parts = ln.replace(",", " ").split()
        if len(parts) != 2 or not all(x.isdigit() for x in parts):
            raise LieshapeError(f"{p}: line {i}: expected 'source_vertex, target_vertex', got {ln[:60]!r}")
        if any(len(x) > MAX_INT_DIGITS for x in parts):
            raise LieshapeError(f"{p}: line {i}: vertex index out of range (at most 2**53)")
        rows.append([int(parts[0]), int(parts[1])])
    if len(rows) != count:
        raise LieshapeError(f"{p}: line 1 announces {count} pairs, the file has {len(rows)}")
    return rows
