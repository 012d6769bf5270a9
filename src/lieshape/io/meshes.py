"""Reading, validating and writing triangle and tetrahedral meshes, keeping vertex and element order.

Every reader returns ``(V, F)``: ``V`` (n, 3) float64 vertices, ``F`` (m, 3) int64 triangles or (m, 4) int64
tetrahedra, both in the order the file stores them (unreferenced vertices are kept). Every mesh is validated on
load (see :func:`validate_mesh`); problems raise a one-line :class:`~lieshape.errors.LieshapeError` naming the file.

What each format keeps on a round trip ``read_mesh(write_mesh(p, V, F))``:

- ``.obj`` ``.off``: own reader and writer (shortest repr of each float64: exact). Polygons are fan-triangulated
  on read, in file order. (trimesh would drop unreferenced OBJ vertices, split OBJ objects and reorder quads.)
- ``.ply``: own binary writer with ``double`` coordinates (trimesh writes float32), read by trimesh: exact. Face
  order is kept for triangle files; trimesh triangulates polygon (quad) PLY files in its own order.
- ``.stl``: binary via trimesh, float32 coordinates (about 7 digits). STL stores no shared vertices: on read, equal
  corners are merged in order of first appearance, so face order and corners are kept but vertices come back in
  first-use order and unreferenced vertices are lost.
- ``.glb`` ``.gltf``: via trimesh, float32 coordinates (the glTF spec), vertex and face order kept. A scene with
  several meshes is read as all of them concatenated in the file's mesh order, each instance with its node
  transform applied. ``.gltf`` is written as one file with an embedded buffer.
- ``.mesh`` (Medit, ASCII, 17 digits), ``.msh`` (Gmsh 4.1 binary), ``.vtk`` (legacy VTK 5.1 binary), ``.vtu``
  (binary, zlib): via meshio, exact. A volume file gives its tetrahedra (other cell types are ignored), or its
  triangles when it holds no tetrahedra; 2D points get z = 0.
- ``.node`` / ``.ele`` (TetGen): either path reads or writes the pair ``X.node`` + ``X.ele``; ids are 0- or 1-based
  as the file's own first node id says (read by meshio). Written 0-based with 17 digits, exact; each of the two
  files is replaced atomically, the pair not jointly.

Example::

    V, F = read_mesh("horse.obj")
    write_mesh("horse.ply", V, F)
"""

from __future__ import annotations

import re
import warnings
from pathlib import Path
from types import ModuleType

import numpy as np
from numpy.typing import ArrayLike

from ..errors import LieshapeError
from .arrays import StrPath, atomic_write
from .validate import (
    DEGENERATE_TOL,
    DegenerateMeshError,
    MeshRepairWarning,
    MeshValidationError,
    _check_arrays,
    _validate,
    validate_mesh,
)

__all__ = [  # validation is part of reading: its names are re-exported here
    "DEGENERATE_TOL",
    "MESH_FORMATS",
    "SURFACE_FORMATS",
    "VOLUME_FORMATS",
    "DegenerateMeshError",
    "MeshRepairWarning",
    "MeshValidationError",
    "read_mesh",
    "validate_mesh",
    "write_mesh",
]

SURFACE_FORMATS = (".obj", ".ply", ".off", ".stl", ".glb", ".gltf")
VOLUME_FORMATS = (".mesh", ".msh", ".vtk", ".vtu", ".node", ".ele")
MESH_FORMATS = SURFACE_FORMATS + VOLUME_FORMATS

_MESHIO_FORMATS = {".mesh": "medit", ".msh": "gmsh", ".vtk": "vtk", ".vtu": "vtu", ".node": "tetgen", ".ele": "tetgen"}


# --------------------------------------------------------------------------------------------------- reading


def read_mesh(path: StrPath, *, repair: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Read a triangle or tetrahedral mesh, keeping vertex and element order, and validate it.

    ``repair=True`` drops degenerate and duplicate elements and flips wrongly oriented ones instead of raising
    (with a :class:`MeshRepairWarning`); indices out of range and non-finite coordinates always raise.

    Example::

        V, F = read_mesh("meshes/armadillo.obj")       # F (m, 3) int64
        V, T = read_mesh("tets/armadillo_10k.ele")     # T (m, 4) int64, 1-based ids handled
    """
    p = Path(path)
    V, F = _read_raw(p)
    return _validate(V, F, str(path), repair, DEGENERATE_TOL, stacklevel=3)


def _read_raw(p: Path) -> tuple[np.ndarray, np.ndarray]:
    """Read without validating (beyond shapes); LieshapeError naming the file on any problem."""
    suffix = _suffix(p)
    files = [p]
    if suffix in (".node", ".ele"):
        files = [p.with_suffix(".node"), p.with_suffix(".ele")]
    for f in files:
        if not f.is_file():
            raise LieshapeError(f"{p}: no such file" if f == p else f"{p}: no such file {f.name} (TetGen needs both)")
    try:
        if suffix == ".obj":
            V, F = _read_obj(p)
        elif suffix == ".off":
            V, F = _read_off(p)
        elif suffix in SURFACE_FORMATS:
            V, F = _read_trimesh(p, suffix)
        else:
            V, F = _read_meshio(p, suffix)
    except LieshapeError:
        raise
    except Exception as exc:  # any reader failure becomes one line naming the file
        raise LieshapeError(f"{p}: cannot read {suffix[1:].upper()} file ({_first_line(exc)})") from None
    if len(V) == 0 or len(F) == 0:
        raise LieshapeError(f"{p}: empty mesh ({len(V)} vertices, {len(F)} elements)")
    return V, F


def _suffix(p: Path) -> str:
    suffix = p.suffix.lower()
    if suffix not in MESH_FORMATS:
        raise LieshapeError(f"{p}: unsupported mesh format {p.suffix!r} (use one of {', '.join(MESH_FORMATS)})")
    return suffix


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def _read_obj(p: Path) -> tuple[np.ndarray, np.ndarray]:
    """OBJ 'v' and 'f' records in file order; polygons fan-triangulated; negative (relative) indices resolved."""
    text = p.read_text(errors="replace").replace("\\\n", " ")
    fast = _read_obj_fast(text)
    if fast is not None:
        return fast
    verts: list[list[str]] = []
    faces: list[list[int]] = []
    for lineno, line in enumerate(text.splitlines(), 1):
        line = line.lstrip()
        if not line or line[0] not in "vf":
            continue
        parts = line.split()
        tag = parts[0]
        if tag == "v":
            if len(parts) < 4:
                raise LieshapeError(f"{p}: line {lineno}: vertex needs 3 coordinates")
            verts.append(parts[1:4])
        elif tag == "f":
            try:
                ids = [int(t.split("/", 1)[0]) for t in parts[1:]]
            except ValueError:
                raise LieshapeError(f"{p}: line {lineno}: bad face {line.strip()!r}") from None
            if len(ids) < 3:
                raise LieshapeError(f"{p}: line {lineno}: face with fewer than 3 vertices")
            nv = len(verts)
            ids = [i - 1 if i > 0 else (nv + i if i < 0 else -1) for i in ids]
            faces.extend([ids[0], ids[k], ids[k + 1]] for k in range(1, len(ids) - 1))
    try:
        V = np.array(verts, dtype=np.float64).reshape(-1, 3)
    except ValueError as exc:
        raise LieshapeError(f"{p}: bad vertex coordinates ({_first_line(exc)})") from None
    return V, np.array(faces, dtype=np.int64).reshape(-1, 3)


def _read_obj_fast(text: str) -> tuple[np.ndarray, np.ndarray] | None:
    """Plain 'v x y z' / 'f a b c' files (the common case) parsed in bulk; None when the general parser is needed."""
    if re.search(r"^[ \t]+[vf][ \t]|^[vf]\t", text, re.MULTILINE):
        return None
    lines = text.splitlines()
    vt = [line[2:] for line in lines if line.startswith("v ")]
    ft = [line[2:] for line in lines if line.startswith("f ")]
    faces = " ".join(ft)
    if "/" in faces:
        faces = re.sub(r"/\S*", "", faces)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            V = np.fromstring(" ".join(vt), dtype=np.float64, sep=" ")
            F = np.fromstring(faces, dtype=np.int64, sep=" ")
        except (ValueError, DeprecationWarning):
            return None
    if V.size != 3 * len(vt) or F.size != 3 * len(ft) or (F.size and F.min() < 1):
        return None
    return V.reshape(-1, 3), F.reshape(-1, 3) - 1


def _read_off(p: Path) -> tuple[np.ndarray, np.ndarray]:
    """OFF (also COFF / NOFF / STOFF variants: extra per-vertex and per-face values ignored); polygons
    fan-triangulated in file order."""
    lines = [line.split("#", 1)[0].strip() for line in p.read_text(errors="replace").splitlines()]
    lines = [line for line in lines if line]
    if not lines or not re.fullmatch(r"(ST)?C?N?OFF", lines[0].split()[0]):
        raise LieshapeError(f"{p}: not an OFF file (no OFF header)")
    head = lines[0].split()[1:]
    rest = lines[1:]
    if not head:
        head, rest = (rest[0].split(), rest[1:]) if rest else ([], [])
    try:
        nv, nf = int(head[0]), int(head[1])
    except (IndexError, ValueError):
        raise LieshapeError(f"{p}: bad OFF counts line") from None
    if len(rest) < nv + nf:
        raise LieshapeError(f"{p}: OFF file ends early ({len(rest)} lines for {nv} vertices and {nf} faces)")
    vlines, flines = rest[:nv], rest[nv : nv + nf]
    coords = [line.split()[:3] for line in vlines]
    if any(len(c) < 3 for c in coords):
        raise LieshapeError(f"{p}: OFF vertex with fewer than 3 coordinates")
    V = np.array(coords, dtype=np.float64).reshape(-1, 3)
    rows = [line.split() for line in flines]
    if all(len(r) == 4 and r[0] == "3" for r in rows):
        return V, np.array(rows, dtype=np.int64).reshape(-1, 4)[:, 1:]
    faces: list[list[int]] = []
    for r in rows:
        k = int(r[0])
        ids = [int(t) for t in r[1 : k + 1]]
        if k < 3 or len(ids) < k:
            raise LieshapeError(f"{p}: bad OFF face {' '.join(r)!r}")
        faces.extend([ids[0], ids[j], ids[j + 1]] for j in range(1, k - 1))
    return V, np.array(faces, dtype=np.int64).reshape(-1, 3)


def _require(module: str, p: Path) -> ModuleType:
    """Import trimesh / meshio, or a one-line LieshapeError saying which package the format needs."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise LieshapeError(f"{p}: {p.suffix} files need the {module!r} package (pip install {module})") from None


def _read_trimesh(p: Path, suffix: str) -> tuple[np.ndarray, np.ndarray]:
    trimesh = _require("trimesh", p)

    kwargs = {"fix_texture": False} if suffix == ".ply" else {}
    loaded = trimesh.load(str(p), file_type=suffix[1:], process=False, maintain_order=True, **kwargs)
    if isinstance(loaded, trimesh.Scene):
        parts = []
        instances = loaded.graph.geometry_nodes
        for name, geom in loaded.geometry.items():  # file (mesh) order; each instance with its node transform
            if not isinstance(geom, trimesh.Trimesh):
                continue
            for node in instances.get(name, []):
                transform, _ = loaded.graph[node]
                v = np.asarray(geom.vertices, dtype=np.float64)
                if not np.array_equal(transform, np.eye(4)):
                    v = v @ transform[:3, :3].T + transform[:3, 3]
                parts.append((v, np.asarray(geom.faces, dtype=np.int64)))
        offsets = np.cumsum([0] + [len(v) for v, _ in parts])
        V = np.concatenate([v for v, _ in parts]) if parts else np.zeros((0, 3))
        F = np.concatenate([f + o for (_, f), o in zip(parts, offsets, strict=False)]) if parts else np.zeros((0, 3))
    elif isinstance(loaded, trimesh.Trimesh):
        V, F = np.asarray(loaded.vertices, dtype=np.float64), np.asarray(loaded.faces, dtype=np.int64)
    else:
        raise LieshapeError(f"{p}: no triangles in file (got {type(loaded).__name__})")
    F = F.astype(np.int64).reshape(-1, 3)
    if suffix == ".stl":
        V, F = _merge_corners(V, F)
    return V, F


def _merge_corners(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Merge exactly equal vertices, numbered in order of first appearance in ``F``."""
    corners = V[F.ravel()]
    uniq, first, inverse = np.unique(corners, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return uniq[order], rank[inverse.ravel()].reshape(-1, 3).astype(np.int64)


def _read_meshio(p: Path, suffix: str) -> tuple[np.ndarray, np.ndarray]:
    meshio = _require("meshio", p)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = getattr(meshio, _MESHIO_FORMATS[suffix]).read(str(p))  # not meshio.read: it sys.exit()s on errors
    V = np.asarray(m.points, dtype=np.float64)
    if V.ndim == 2 and V.shape[1] == 2:
        V = np.column_stack([V, np.zeros(len(V))])
    for kind in ("tetra", "triangle"):
        blocks = [np.asarray(c.data, dtype=np.int64) for c in m.cells if c.type == kind]
        if blocks:
            return V, np.concatenate(blocks)
    types = sorted({c.type for c in m.cells}) or ["none"]
    raise LieshapeError(f"{p}: no tetrahedra or triangles (cell types: {', '.join(types)})")


# --------------------------------------------------------------------------------------------------- writing


def write_mesh(path: StrPath, V: ArrayLike, F: ArrayLike) -> None:
    """Write a mesh, format from the extension, atomically (temp file + rename), keeping vertex and element order.

    Triangles go to any format; tetrahedra only to the volume formats (``VOLUME_FORMATS``). See the module
    docstring for the precision each format keeps. Indices out of range are refused; other problems (degenerate,
    misoriented elements, NaN) are written as they are, so that such meshes can be saved and inspected.

    Example::

        write_mesh("out/bunny.vtu", V, T)
    """
    p = Path(path)
    suffix = _suffix(p)
    V, F = _check_arrays(V, F, str(path))
    tet = F.shape[1] == 4
    bad = np.flatnonzero(((F < 0) | (F >= len(V))).any(axis=1))
    if bad.size:  # any other problem is written as is, for inspection; read_mesh will report it
        raise MeshValidationError(str(path), [(f"elements index vertices out of range [0, {len(V)})", bad, len(F))])
    if suffix == ".ply" and len(V) >= 2**31:
        raise LieshapeError(f"{p}: too many vertices for PLY (32-bit indices)")
    if tet and suffix in SURFACE_FORMATS:
        raise LieshapeError(f"{p}: {suffix} holds triangles, got tetrahedra (use one of {', '.join(VOLUME_FORMATS)})")
    if suffix in (".node", ".ele"):
        if not tet:
            raise LieshapeError(f"{p}: TetGen .node/.ele holds tetrahedra, got triangles")
        _write_tetgen(p, V, F)
        return
    writer = {".obj": _write_obj, ".off": _write_off, ".ply": _write_ply}.get(suffix)
    if writer is None:
        writer = _write_trimesh if suffix in SURFACE_FORMATS else _write_meshio
        _require("trimesh" if suffix in SURFACE_FORMATS else "meshio", p)
    atomic_write(p, lambda tmp: writer(tmp, V, F, suffix))


def _rows(V: np.ndarray, prefix: str = "") -> str:
    return "".join(f"{prefix}{x!r} {y!r} {z!r}\n" for x, y, z in V.tolist())


def _write_obj(tmp: str, V: np.ndarray, F: np.ndarray, suffix: str) -> None:
    faces = "".join(f"f {a} {b} {c}\n" for a, b, c in (F + 1).tolist())
    Path(tmp).write_text(_rows(V, "v ") + faces)


def _write_off(tmp: str, V: np.ndarray, F: np.ndarray, suffix: str) -> None:
    faces = "".join(f"3 {a} {b} {c}\n" for a, b, c in F.tolist())
    Path(tmp).write_text(f"OFF\n{len(V)} {len(F)} 0\n" + _rows(V) + faces)


def _write_ply(tmp: str, V: np.ndarray, F: np.ndarray, suffix: str) -> None:
    header = (
        "ply\nformat binary_little_endian 1.0\ncomment written by lieshape\n"
        f"element vertex {len(V)}\nproperty double x\nproperty double y\nproperty double z\n"
        f"element face {len(F)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    faces = np.zeros(len(F), dtype=[("n", "u1"), ("i", "<i4", (3,))])
    faces["n"] = 3
    faces["i"] = F
    with open(tmp, "wb") as fh:
        fh.write(header.encode("ascii"))
        fh.write(V.astype("<f8").tobytes())
        fh.write(faces.tobytes())


def _write_trimesh(tmp: str, V: np.ndarray, F: np.ndarray, suffix: str) -> None:
    import trimesh

    mesh = trimesh.Trimesh(vertices=V, faces=F, process=False, validate=False)
    if suffix == ".gltf":
        from trimesh.exchange.gltf import export_gltf

        files = export_gltf(trimesh.Scene(mesh), embed_buffers=True)
        data = files["model.gltf"]
    else:
        data = mesh.export(file_type=suffix[1:])
    Path(tmp).write_bytes(data if isinstance(data, bytes) else data.encode())


def _write_meshio(tmp: str, V: np.ndarray, F: np.ndarray, suffix: str) -> None:
    import meshio

    mesh = meshio.Mesh(V, [("tetra" if F.shape[1] == 4 else "triangle", F)])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        getattr(meshio, _MESHIO_FORMATS[suffix]).write(str(tmp), mesh)


def _write_tetgen(p: Path, V: np.ndarray, F: np.ndarray) -> None:
    def nodes(tmp: str) -> None:
        body = "".join(f"{i} {x!r} {y!r} {z!r}\n" for i, (x, y, z) in enumerate(V.tolist()))
        Path(tmp).write_text(f"# written by lieshape\n{len(V)} 3 0 0\n" + body)

    def eles(tmp: str) -> None:
        body = "".join(f"{i} {a} {b} {c} {d}\n" for i, (a, b, c, d) in enumerate(F.tolist()))
        Path(tmp).write_text(f"# written by lieshape\n{len(F)} 4 0\n" + body)

    atomic_write(p.with_suffix(".node"), nodes)
    atomic_write(p.with_suffix(".ele"), eles)
