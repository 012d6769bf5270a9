"""A mesh sequence as one USD stage (``.usd``, ``.usda``, ``.usdc``): a point cache, or blend shapes.

Point cache (default): one ``UsdGeom.Mesh`` at ``/lieshape/mesh`` with the face topology (``faceVertexCounts``,
``faceVertexIndices``; tetrahedra: their boundary triangles, as in glTF) and ``points`` (and ``extent``) sampled at
one time code per frame. This is what studios exchange for baked deformation: Blender, Houdini and Maya read it as
an animated mesh, and it scales to long sequences (one array per frame, not one shape per frame per key).

Blend shapes (``blendshapes=True``): the mesh under a ``UsdSkel.Root`` holds frame 0 as its points, every later
frame is a ``UsdSkel.BlendShape`` (offsets from frame 0, named ``shape_names`` or ``frame_0001`` ...), bound
through a joint-less ``UsdSkel.Skeleton`` whose ``UsdSkel.Animation`` sets the weights to the one-hot vector of
frame k at its time code: named shapes for facial-rig style use (one per transferred pose), played back exactly.

Time: ``times`` are seconds. Evenly spaced times ``t0 + k dt`` give ``timeCodesPerSecond = framesPerSecond =
1 / dt`` and time codes ``t / dt`` (frame numbers); other times give 24 codes per second and codes ``24 t``.
Stage metadata: ``upAxis`` (USD knows Y and Z: frames with up axis +y or +z are written as they are, any other up
axis is turned to +z by ``io.up_axis.rotation``), ``metersPerUnit`` (default 1), ``defaultPrim`` ``/lieshape``.
The file is written to a temporary file beside ``path`` (same suffix, so the same USD format) and renamed.
``pxr`` (the ``usd-core`` package) is imported here only, when a stage is written or read.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from ..errors import LieshapeError
from .arrays import StrPath, atomic_write, check_output_file, check_times
from .gltf import surface_frames
from .up_axis import parse_up, rotate

__all__ = ["USD_SUFFIXES", "UsdFrames", "check_usd_path", "read_usd", "usd_time_codes", "write_usd"]

USD_SUFFIXES = (".usd", ".usda", ".usdc")
DEFAULT_FPS = 24.0
ROOT, MESH, SKELETON, ANIMATION = "/lieshape", "/lieshape/mesh", "/lieshape/skeleton", "/lieshape/skeleton/weights"


def check_usd_path(path: StrPath, option: str = "--usd") -> Path:
    """``path`` as a Path when a USD stage can be written there (suffix ``.usd``/``.usda``/``.usdc``, not a folder,
    in a folder that exists or can be made and is writable); else LieshapeError, before any work is done."""
    p = check_output_file(path, option, "USD stage")
    if p.suffix.lower() not in USD_SUFFIXES:
        raise LieshapeError(f"{p}: {option} writes a USD stage: the file name must end in {', '.join(USD_SUFFIXES)}")
    return p


def usd_time_codes(times: ArrayLike) -> tuple[np.ndarray, float]:
    """``(codes, codes_per_second)`` for frames shown at ``times`` seconds (finite, strictly increasing).

    >>> usd_time_codes([0, 0.5, 1.0])
    (array([0., 1., 2.]), 2.0)
    >>> usd_time_codes(np.arange(3) / 24)[1]
    24.0
    >>> usd_time_codes([0, 0.25, 1.0])
    (array([ 0.,  6., 24.]), 24.0)
    """
    t = check_times(times)
    fps = DEFAULT_FPS
    if len(t) > 1:
        dt = np.diff(t)
        if np.allclose(dt, dt[0], rtol=1e-6, atol=0.0):
            fps = round(1.0 / float(dt.mean()), 9)  # k / 24 s: 24 codes a second, not 23.999999999999996
    codes = t * fps
    near = np.abs(codes - np.round(codes)) < 1e-6 * np.maximum(1.0, np.abs(codes))
    codes[near] = np.round(codes[near])
    return codes, fps


def _names(names: Sequence[str] | None, count: int) -> list[str]:
    """``count`` distinct valid USD identifiers: the given names made valid, or ``frame_0001`` ..."""
    if names is None:
        return [f"frame_{k:04d}" for k in range(1, count + 1)]
    if len(names) != count:
        raise LieshapeError(f"shape_names: {len(names)} names for {count} shapes")
    out: list[str] = []
    for name in names:
        base = re.sub(r"\W", "_", str(name)) or "shape"
        base = "_" + base if base[0].isdigit() else base
        unique, k = base, 1
        while unique in out:
            unique, k = f"{base}_{k}", k + 1
        out.append(unique)
    return out


def write_usd(
    path: StrPath,
    frames: Sequence[ArrayLike],
    F: ArrayLike,
    times: ArrayLike | None = None,
    *,
    up: str = "+z",
    meters_per_unit: float = 1.0,
    blendshapes: bool = False,
    shape_names: Sequence[str] | None = None,
) -> Path:
    """Write the vertex arrays ``frames`` (each (n, 3)) with faces F (triangles, or tetrahedra: their boundary) as
    one USD stage at ``path``, atomically: a point cache, or with ``blendshapes`` UsdSkel blend shapes and their
    weight animation (``shape_names``: one name per frame after the first). ``times``: seconds per frame (default
    ``k / 24``); ``up``: the frames' up axis. Returns the path.

    >>> import tempfile
    >>> from lieshape import shapes
    >>> V, F = shapes.bar(segments=(4, 1, 1))
    >>> frames = [shapes.twist(V, a) for a in np.linspace(0, np.pi, 5)]
    >>> back = read_usd(write_usd(tempfile.mkdtemp() + "/twist.usda", frames, F, times=np.arange(5) / 10))
    >>> back.up_axis, back.codes_per_second, back.codes.tolist(), bool(np.allclose(back.frames[3], frames[3], 0, 1e-6))
    ('Z', 10.0, [0.0, 1.0, 2.0, 3.0, 4.0], True)
    """
    p = check_usd_path(path, "write_usd")
    up = parse_up(up)
    if not (np.isfinite(meters_per_unit) and meters_per_unit > 0):
        raise LieshapeError(f"meters_per_unit must be a positive number, got {meters_per_unit!r}")
    X, tris = surface_frames(frames, F)
    stage_up = "+y" if up[1] == "y" else "+z"
    X = [rotate(Xk, up, stage_up) for Xk in X]
    K = len(X)
    codes, fps = usd_time_codes(np.arange(K) / DEFAULT_FPS if times is None else times)
    if len(codes) != K:
        raise LieshapeError(f"times: {len(codes)} times for {K} frames")
    names = _names(shape_names, K - 1) if blendshapes else []

    from pxr import Gf, Sdf, Usd, UsdGeom, UsdSkel, Vt

    stage = Usd.Stage.CreateInMemory()
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.y if stage_up == "+y" else UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, float(meters_per_unit))
    stage.SetTimeCodesPerSecond(fps)
    stage.SetFramesPerSecond(fps)
    stage.SetStartTimeCode(float(codes[0]))
    stage.SetEndTimeCode(float(codes[-1]))
    root = (UsdSkel.Root if blendshapes else UsdGeom.Xform).Define(stage, ROOT)
    stage.SetDefaultPrim(root.GetPrim())
    mesh = UsdGeom.Mesh.Define(stage, MESH)
    mesh.CreateFaceVertexCountsAttr(Vt.IntArray.FromNumpy(np.full(len(tris), 3, dtype=np.int32)))
    mesh.CreateFaceVertexIndicesAttr(Vt.IntArray.FromNumpy(tris.astype(np.int32).ravel()))
    mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
    mesh.CreateDoubleSidedAttr(True)
    points, extent = mesh.CreatePointsAttr(), mesh.CreateExtentAttr()

    def box(Xk: np.ndarray) -> object:
        lo, hi = Xk.min(axis=0), Xk.max(axis=0)
        return Vt.Vec3fArray([Gf.Vec3f(*map(float, lo)), Gf.Vec3f(*map(float, hi))])

    base = X[0].astype(np.float32)
    if not blendshapes:
        for Xk, code in zip(X, codes, strict=True):
            X32 = Xk.astype(np.float32)
            points.Set(Vt.Vec3fArray.FromNumpy(X32), Usd.TimeCode(float(code)))
            extent.Set(box(X32), Usd.TimeCode(float(code)))
    else:
        points.Set(Vt.Vec3fArray.FromNumpy(base))
        extent.Set(box(np.concatenate([Xk.astype(np.float32) for Xk in X])))
        skeleton = UsdSkel.Skeleton.Define(stage, SKELETON)
        skeleton.CreateJointsAttr(Vt.TokenArray([]))
        anim = UsdSkel.Animation.Define(stage, ANIMATION)
        anim.CreateJointsAttr(Vt.TokenArray([]))
        anim.CreateBlendShapesAttr(Vt.TokenArray(names))
        weights = anim.CreateBlendShapeWeightsAttr()
        for k, code in enumerate(codes):
            w = np.zeros(K - 1, dtype=np.float32)
            if k > 0:
                w[k - 1] = 1.0
            weights.Set(Vt.FloatArray.FromNumpy(w), Usd.TimeCode(float(code)))
        UsdSkel.BindingAPI.Apply(skeleton.GetPrim()).CreateAnimationSourceRel().SetTargets([Sdf.Path(ANIMATION)])
        binding = UsdSkel.BindingAPI.Apply(mesh.GetPrim())
        binding.CreateSkeletonRel().SetTargets([Sdf.Path(SKELETON)])
        binding.CreateBlendShapesAttr(Vt.TokenArray(names))
        targets = []
        for name, Xk in zip(names, X[1:], strict=True):
            shape = UsdSkel.BlendShape.Define(stage, f"{MESH}/{name}")
            shape.CreateOffsetsAttr(Vt.Vec3fArray.FromNumpy(Xk.astype(np.float32) - base))
            targets.append(shape.GetPath())
        binding.CreateBlendShapeTargetsRel().SetTargets(targets)

    def write(tmp: str) -> None:
        if not stage.GetRootLayer().Export(tmp):
            raise LieshapeError(f"{p}: USD could not write the stage")

    atomic_write(p, write)
    return p


class UsdFrames(NamedTuple):
    """What ``read_usd`` finds: the frames (float64, in the stage's own up axis unless turned), the triangles, the
    time codes and codes per second, the stage's up axis (``"Y"`` or ``"Z"``) and metres per unit, and the blend
    shape names (empty for a point cache)."""

    frames: list[np.ndarray]
    faces: np.ndarray
    codes: np.ndarray
    codes_per_second: float
    up_axis: str
    meters_per_unit: float
    shape_names: list[str]


def read_usd(path: StrPath, up: str | None = None) -> UsdFrames:
    """Read back a stage written by ``write_usd``: the point cache's samples, or frame 0 plus each blend shape's
    offsets (the weight animation is one-hot). ``up``: turn the frames from the stage's up axis to this one."""
    p = Path(path)
    if not p.is_file():
        raise LieshapeError(f"{p}: no such file")
    from pxr import Usd, UsdGeom, UsdSkel

    stage = Usd.Stage.Open(str(p))
    mesh = UsdGeom.Mesh.Get(stage, MESH) if stage is not None else None
    if mesh is None or not mesh:
        raise LieshapeError(f"{p}: no mesh at {MESH}")
    counts = np.asarray(mesh.GetFaceVertexCountsAttr().Get())
    if not (counts == 3).all():
        raise LieshapeError(f"{p}: only triangles are read")
    faces = np.asarray(mesh.GetFaceVertexIndicesAttr().Get(), dtype=np.int64).reshape(-1, 3)
    points = mesh.GetPointsAttr()
    stage_up = "+y" if UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.y else "+z"
    binding = UsdSkel.BindingAPI(mesh.GetPrim())
    names = list(binding.GetBlendShapesAttr().Get() or []) if binding.GetBlendShapesAttr() else []
    if names:
        base = np.asarray(points.Get(), dtype=np.float32)
        shapes = [UsdSkel.BlendShape.Get(stage, t) for t in binding.GetBlendShapeTargetsRel().GetTargets()]
        frames = [base] + [base + np.asarray(s.GetOffsetsAttr().Get(), dtype=np.float32) for s in shapes]
        anim = UsdSkel.Animation.Get(stage, ANIMATION)
        codes = np.asarray(anim.GetBlendShapeWeightsAttr().GetTimeSamples(), dtype=float)
    else:
        codes = np.asarray(points.GetTimeSamples(), dtype=float)
        frames = [np.asarray(points.Get(Usd.TimeCode(float(c))), dtype=np.float32) for c in codes]
    out = [f.astype(float) for f in frames]
    if up is not None:
        out = [rotate(f, stage_up, up) for f in out]
    return UsdFrames(
        out,
        faces,
        codes,
        float(stage.GetTimeCodesPerSecond()),
        "Y" if stage_up == "+y" else "Z",
        float(UsdGeom.GetStageMetersPerUnit(stage)),
        [str(n) for n in names],
    )
