"""A mesh sequence as one glTF 2.0 binary (``.glb``): frame 0 is the mesh, every later frame a morph target, and one
animation of the morph weights shows frame k at time ``times[k]``. Plays in Blender (shape keys + action) and
three.js (``GLTFLoader`` + ``AnimationMixer``); passes the Khronos glTF validator (``tests/gltf_validate.mjs``).

Layout of the file: one scene, one node, one mesh with one triangle primitive (POSITION, NORMAL, indices) and K - 1
morph targets (POSITION and NORMAL deltas from frame 0), named ``frame_0001`` ... in ``mesh.extras.targetNames`` (the
names Blender and three.js use); one animation whose sampler (LINEAR by default, or STEP) sets the weights to the
one-hot vector of frame k at ``times[k]``. LINEAR weights between two one-hot keys blend the two frames linearly, so
the animation passes through every frame exactly. All data are float32 (uint16/uint32 indices) in the one binary
chunk, streamed to the file array by array. glTF is +Y up, in metres: frames are given with their own up axis
(``up``, default ``+z``, lieshape's convention) and written turned by ``io.up_axis.rotation(up, "+y")`` (z up:
(x, y, z) -> (x, z, -y)), so that Blender's importer, which turns y up back to z up, shows them as they were;
``read_glb(path, up=...)`` turns them back.

The weights animation is dense (K x (K - 1) floats): fine for hundreds of frames (500 frames: 1 MB), quadratic beyond.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from ..errors import LieshapeError
from .arrays import StrPath, atomic_write, check_output_file, check_times
from .up_axis import rotate

__all__ = ["GlbFrames", "read_glb", "read_glb_frames", "surface_frames", "write_glb"]

_FLOAT, _UINT16, _UINT32 = 5126, 5123, 5125
_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963
_GLB_MAGIC, _CHUNK_JSON, _CHUNK_BIN = 0x46546C67, 0x4E4F534A, 0x004E4942
_MAX_GLB = 2**32 - 1
INTERPOLATIONS = ("LINEAR", "STEP")


def check_glb_path(path: StrPath, option: str = "--glb") -> Path:
    """``path`` as a Path when a ``.glb`` can be written there (suffix ``.glb``, not a folder, in a folder that
    exists or can be made and is writable); else LieshapeError, before any work is done."""
    p = Path(path)
    if p.suffix.lower() != ".glb":
        raise LieshapeError(f"{p}: a glTF binary file must end in .glb")
    return check_output_file(p, option, "glTF binary")


def uniform_times(count: int, fps: float = 24.0) -> np.ndarray:
    """``k / fps`` for k = 0 .. count - 1."""
    if not (np.isfinite(fps) and fps > 0):
        raise LieshapeError(f"fps must be a positive number, got {fps!r}")
    return np.arange(count, dtype=float) / float(fps)


def write_glb(
    path: StrPath,
    frames: Sequence[ArrayLike],
    F: ArrayLike,
    times: ArrayLike | None = None,
    *,
    fps: float | None = None,
    name: str = "lieshape",
    normals: bool = True,
    interpolation: str = "LINEAR",
    up: str = "+z",
) -> Path:
    """Write the vertex arrays ``frames`` (each (n, 3), same n) with faces F as one animated ``.glb``, atomically.

    Parameters
    ----------
    path : output file, must end in ``.glb``.
    frames : sequence of (n, 3) float arrays; frame 0 is the base mesh, frames 1.. become morph targets.
    F : (m, 3) int triangles, or (m, 4) int tetrahedra: then the boundary surface is written (``boundary_faces``),
        with only the vertices it uses, in increasing order of their index.
    times : seconds at which frame k is shown, finite, >= 0 and strictly increasing (also in float32); default
        ``k / fps``.
    fps : frames per second when ``times`` is None (default 24); giving both is an error.
    name : name of the scene's node, mesh and animation.
    normals : write per-vertex normals (area weighted) for the base, and their deltas for each morph target.
    interpolation : ``"LINEAR"`` (blend neighbouring frames) or ``"STEP"`` (hold each frame) weights sampler.
    up : the frames' up axis (``io.up_axis``); they are written turned to glTF's +Y up.

    A single frame gives a still mesh (no morph targets, no animation). Returns the path.

    Examples
    --------
    >>> import tempfile, numpy as np
    >>> from lieshape import shapes
    >>> V, F = shapes.bar(segments=(4, 1, 1))
    >>> frames = [shapes.twist(V, a) for a in np.linspace(0, np.pi, 5)]
    >>> path = write_glb(tempfile.mkdtemp() + "/twist.glb", frames, F, fps=10)
    >>> back = read_glb(path)
    >>> len(back.frames), round(float(back.times[-1]), 6), bool(np.allclose(back.frames[2], frames[2], atol=1e-6))
    (5, 0.4, True)
    """
    p = check_glb_path(path)
    if interpolation not in INTERPOLATIONS:
        raise LieshapeError(f"interpolation must be one of {', '.join(INTERPOLATIONS)}, got {interpolation!r}")
    X, tris = surface_frames(frames, F)
    X = [rotate(Xk, up, "+y") for Xk in X]
    K = len(X)
    if times is None:
        t = uniform_times(K, 24.0 if fps is None else fps)
    elif fps is not None:
        raise LieshapeError("give times or fps, not both")
    else:
        t = _check_times(times, K)
    t32 = t.astype(np.float32)
    if K > 1 and not (np.diff(t32) > 0).all():
        raise LieshapeError("times must be strictly increasing also in float32 (times too close together)")

    pieces: list[tuple[np.ndarray, int | None]] = []  # (array, bufferView target) in file order
    accessors: list[dict] = []

    def add(arr: np.ndarray, kind: str, *, target: int | None = None, minmax: bool = False) -> int:
        comp = {np.dtype(np.float32): _FLOAT, np.dtype(np.uint16): _UINT16, np.dtype(np.uint32): _UINT32}
        acc = {"bufferView": len(pieces), "componentType": comp[arr.dtype], "count": len(arr), "type": kind}
        if minmax:
            a = arr.reshape(len(arr), -1)
            acc["min"], acc["max"] = [float(v) for v in a.min(axis=0)], [float(v) for v in a.max(axis=0)]
        pieces.append((np.ascontiguousarray(arr), target))
        accessors.append(acc)
        return len(accessors) - 1

    base = X[0].astype(np.float32)
    n_base = _vertex_normals(base, tris) if normals else None
    attributes = {"POSITION": add(base, "VEC3", target=_ARRAY_BUFFER, minmax=True)}
    if n_base is not None:
        attributes["NORMAL"] = add(n_base, "VEC3", target=_ARRAY_BUFFER)
    index_type = np.uint16 if len(base) <= 65535 else np.uint32
    indices = add(tris.astype(index_type).ravel(), "SCALAR", target=_ELEMENT_ARRAY_BUFFER)
    targets = []
    for k in range(1, K):
        Xk = X[k].astype(np.float32)
        # deltas in float32 so that base + delta reproduces float32(frame k) up to one rounding
        tk = {"POSITION": add(Xk - base, "VEC3", target=_ARRAY_BUFFER, minmax=True)}
        if n_base is not None:
            tk["NORMAL"] = add(_vertex_normals(Xk, tris) - n_base, "VEC3", target=_ARRAY_BUFFER)
        targets.append(tk)

    import pygltflib as g

    primitive = g.Primitive(attributes=g.Attributes(**attributes), indices=indices, material=0, mode=g.TRIANGLES)
    mesh = g.Mesh(name=name, primitives=[primitive])
    material = g.Material(
        name=f"{name}-grey",
        doubleSided=True,
        pbrMetallicRoughness=g.PbrMetallicRoughness(
            baseColorFactor=[0.8, 0.8, 0.8, 1.0], metallicFactor=0.0, roughnessFactor=0.6
        ),
    )
    doc = g.GLTF2(
        asset=g.Asset(version="2.0", generator=_generator()),
        scene=0,
        scenes=[g.Scene(name=name, nodes=[0])],
        nodes=[g.Node(name=name, mesh=0)],
        meshes=[mesh],
        materials=[material],
    )
    if targets:
        primitive.targets = [g.Attributes(**tk) for tk in targets]
        mesh.weights = [0.0] * len(targets)
        mesh.extras = {"targetNames": [f"frame_{k:04d}" for k in range(1, K)]}
        weights = np.zeros((K, K - 1), dtype=np.float32)  # frame 0: all zero; frame k: target k - 1 at weight 1
        weights[np.arange(1, K), np.arange(K - 1)] = 1.0
        time_acc = add(t32, "SCALAR", minmax=True)
        weight_acc = add(weights.ravel(), "SCALAR")
        sampler = g.AnimationSampler(input=time_acc, output=weight_acc, interpolation=interpolation)
        channel = g.AnimationChannel(sampler=0, target=g.AnimationChannelTarget(node=0, path="weights"))
        doc.animations = [g.Animation(name=name, samplers=[sampler], channels=[channel])]

    offset = 0
    for arr, target in pieces:
        doc.bufferViews.append(g.BufferView(buffer=0, byteOffset=offset, byteLength=arr.nbytes, target=target))
        offset += arr.nbytes + (-arr.nbytes % 4)
    doc.buffers = [g.Buffer(byteLength=offset)]
    doc.accessors = [g.Accessor(**acc) for acc in accessors]

    text = _document_json(doc)
    text += b" " * (-len(text) % 4)
    total = 12 + 8 + len(text) + 8 + offset
    if total > _MAX_GLB:
        raise LieshapeError(
            f"{p}: {total / 2**30:.1f} GiB is over the 4 GiB limit of a .glb: write fewer frames or a coarser mesh"
        )

    def write(tmp: str) -> None:
        with open(tmp, "wb") as fh:
            fh.write(struct.pack("<III", _GLB_MAGIC, 2, total))
            fh.write(struct.pack("<II", len(text), _CHUNK_JSON))
            fh.write(text)
            fh.write(struct.pack("<II", offset, _CHUNK_BIN))
            for arr, _ in pieces:
                fh.write(arr.astype(arr.dtype.newbyteorder("<"), copy=False).tobytes())
                fh.write(b"\0" * (-arr.nbytes % 4))

    atomic_write(p, write)
    return p


class GlbFrames(NamedTuple):
    """What ``read_glb`` finds: the frames (base + each morph target's POSITION deltas, float64), the triangles,
    and the animation's key times (None when there is no weights animation)."""

    frames: list[np.ndarray]
    faces: np.ndarray
    times: np.ndarray | None


def read_glb(path: StrPath, up: str = "+z") -> GlbFrames:
    """Read back a ``.glb`` as written by ``write_glb`` (first mesh, first primitive; morph targets in order).

    Frame k > 0 is the base plus target k - 1's POSITION deltas, summed in float32 as a viewer would, then turned
    from glTF's +Y up to ``up`` (``"+y"``: the file's coordinates as they are).
    """
    import pygltflib

    p = Path(path)
    if not p.is_file():
        raise LieshapeError(f"{p}: no such file")
    try:
        gltf = pygltflib.GLTF2.load_binary(p)
    except Exception as exc:  # noqa: BLE001 - pygltflib raises anything on a broken file
        raise LieshapeError(f"{p}: not a readable .glb ({type(exc).__name__}: {exc})") from None
    blob = gltf.binary_blob() if gltf is not None else None
    if not blob or not gltf.meshes or not gltf.meshes[0].primitives:
        raise LieshapeError(f"{p}: no mesh with binary data in this .glb")
    prim = gltf.meshes[0].primitives[0]

    def accessor(i: int) -> np.ndarray:
        acc = gltf.accessors[i]
        if acc.sparse is not None or acc.bufferView is None:
            raise LieshapeError(f"{p}: accessor {i}: sparse or empty accessors are not supported")
        dtype = {_FLOAT: "<f4", _UINT16: "<u2", _UINT32: "<u4", 5121: "u1"}.get(acc.componentType)
        width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}.get(acc.type)
        if dtype is None or width is None:
            raise LieshapeError(f"{p}: accessor {i}: unsupported component type / type {acc.componentType} {acc.type}")
        view = gltf.bufferViews[acc.bufferView]
        start = (view.byteOffset or 0) + (acc.byteOffset or 0)
        size = np.dtype(dtype).itemsize * width
        stride = view.byteStride or size
        end = start + stride * (acc.count - 1) + size if acc.count else start
        if end > len(blob):
            raise LieshapeError(f"{p}: accessor {i} runs past the end of the binary chunk")
        raw = np.frombuffer(blob, dtype=np.uint8, count=end - start, offset=start) if acc.count else np.zeros(0, "u1")
        rows = np.lib.stride_tricks.as_strided(raw, shape=(acc.count, size), strides=(stride, 1)) if acc.count else raw
        return np.ascontiguousarray(rows).view(dtype).reshape(acc.count, width) if acc.count else np.zeros((0, width))

    if prim.attributes.POSITION is None:
        raise LieshapeError(f"{p}: the mesh has no POSITION attribute")
    base = accessor(prim.attributes.POSITION).astype(np.float32)
    faces = (
        accessor(prim.indices).reshape(-1, 3).astype(np.int64)
        if prim.indices is not None
        else np.arange(len(base)).reshape(-1, 3)
    )
    frames = [base.astype(float)]
    for k, target in enumerate(prim.targets or []):
        pos = target.get("POSITION") if isinstance(target, dict) else getattr(target, "POSITION", None)
        if pos is None:
            raise LieshapeError(f"{p}: morph target {k} has no POSITION deltas")
        frames.append((base + accessor(pos).astype(np.float32)).astype(float))
    frames = [rotate(Xk, "+y", up) for Xk in frames]
    times = None
    for anim in gltf.animations or []:
        for ch in anim.channels:
            if ch.target.path == "weights":
                times = accessor(anim.samplers[ch.sampler].input).ravel().astype(float)
                break
        if times is not None:
            break
    return GlbFrames(frames, faces, times)


def read_glb_frames(path: StrPath, up: str = "+z") -> list[np.ndarray]:
    """The frames of a ``.glb`` written by ``write_glb``: ``read_glb(path, up).frames``."""
    return read_glb(path, up).frames


def surface_frames(frames: Sequence[ArrayLike] | None, F: ArrayLike) -> tuple[list[np.ndarray], np.ndarray]:
    """The checked frames (float (n, 3) arrays, all finite, one shape) and triangles of a sequence for a
    surface-only format (glTF, USD): triangles as given; tetrahedra as their boundary, with only the vertices it
    uses, in increasing order of their index. LieshapeError naming the first problem."""
    if frames is None:
        raise LieshapeError("no frames to write")
    X = [np.asarray(f, dtype=float) for f in frames]
    if not X:
        raise LieshapeError("no frames to write")
    n = X[0].shape
    if len(n) != 2 or n[1] != 3 or n[0] == 0:
        raise LieshapeError(f"frame 0: expected an (n, 3) vertex array with n > 0, got shape {X[0].shape}")
    for k, Xk in enumerate(X):
        if Xk.shape != n:
            raise LieshapeError(f"frame {k}: shape {Xk.shape} differs from frame 0's {n}")
        if not np.isfinite(Xk).all():
            bad = np.flatnonzero(~np.isfinite(Xk).all(axis=1))
            raise LieshapeError(f"frame {k}: {len(bad)} vertices are not finite (NaN or inf), first {bad[0]}")
    F = np.asarray(F)
    if F.ndim != 2 or F.shape[1] not in (3, 4) or F.dtype.kind not in "iu" or len(F) == 0:
        raise LieshapeError(f"F must be an (m, 3) or (m, 4) integer array with m > 0, got shape {F.shape} {F.dtype}")
    if F.min() < 0 or F.max() >= n[0]:
        raise LieshapeError(f"F: vertex index out of range [0, {n[0]}) (min {F.min()}, max {F.max()})")
    if F.shape[1] == 3:
        return X, F.astype(np.int64)
    from ..shapes import boundary_faces

    B = boundary_faces(F)
    if len(B) == 0:
        raise LieshapeError("the tetrahedra have no boundary faces")
    used = np.unique(B)
    remap = np.full(n[0], -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return [Xk[used] for Xk in X], remap[B]


def _check_times(times: ArrayLike, K: int) -> np.ndarray:
    t = check_times(times, K)
    if t[0] < 0:
        raise LieshapeError(f"times must be >= 0 seconds (glTF), got {t[0]}")
    return t


def _vertex_normals(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Area-weighted unit vertex normals, float32; (0, 0, 1) where a vertex has none (unused, degenerate)."""
    V = V.astype(float)
    fn = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    N = np.stack([np.bincount(F.ravel(), np.repeat(fn[:, j], 3), minlength=len(V)) for j in range(3)], axis=1)
    length = np.linalg.norm(N, axis=1)
    ok = length > 1e-300
    N[ok] /= length[ok, None]
    N[~ok] = (0.0, 0.0, 1.0)
    N32 = N.astype(np.float32)
    return N32 / np.linalg.norm(N32, axis=1, keepdims=True)  # unit length in float32, as validators check


def _generator() -> str:
    try:
        from importlib.metadata import version

        return f"lieshape {version('lieshape')}"
    except Exception:  # noqa: BLE001 - not installed as a distribution
        return "lieshape"


def _document_json(doc: Any) -> bytes:
    """The JSON chunk of the pygltflib document ``doc`` (empty and None fields left out)."""
    return doc.gltf_to_json(separators=(",", ":"), indent=None).encode("utf-8")
