"""``lieshape interpolate`` and ``lieshape morph``: sequences of meshes along geodesics of M^n (thesis ch. 5)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import LieshapeError
from ..io.frames import write_frames
from ..io.meshes import SURFACE_FORMATS, VOLUME_FORMATS, read_mesh

METHODS = ("lie", "lie-segmented", "lie-unwrap", "linear")
RECONSTRUCTIONS = ("poisson", "ls")


def register(sub) -> None:
    p = sub.add_parser("interpolate", help="interpolate / extrapolate two meshes of one connectivity (Alg. 5-6)")
    p.add_argument("source", help="source mesh (triangles or tetrahedra)")
    p.add_argument("target", help="target mesh, same connectivity")
    _times(p)
    p.add_argument("--method", choices=METHODS, default="lie-unwrap")
    p.add_argument("--reconstruct", choices=RECONSTRUCTIONS, default="poisson")
    _outputs(p)
    p.set_defaults(func=cmd_interpolate)

    p = sub.add_parser("morph", help="morph a base mesh towards weighted targets (Fig. 5.2, 5.5)")
    p.add_argument("base", help="base mesh")
    p.add_argument("targets", nargs="+", help="target meshes, same connectivity")
    p.add_argument("--weights", type=float, nargs="+", required=True, help="one weight per target")
    _times(p, default_frames=5)
    p.add_argument("--reconstruct", choices=RECONSTRUCTIONS, default="poisson")
    _outputs(p)
    p.set_defaults(func=cmd_morph)


def _times(p, default_frames=None) -> None:
    g = p.add_mutually_exclusive_group(required=default_frames is None)
    g.add_argument("--t", type=float, nargs="+", help="times (any real numbers; < 0 or > 1 extrapolates)")
    g.add_argument("--frames", type=int, help="N evenly spaced times over --range (default 0 1)")
    p.add_argument("--range", type=float, nargs=2, default=(0.0, 1.0), metavar=("A", "B"))
    p.set_defaults(default_frames=default_frames)


def _outputs(p) -> None:
    p.add_argument("-o", "--output", required=True, help="output folder: frame_0000.<ext> ..., frames.json")
    p.add_argument("--format", help="output extension (default: the input's), e.g. obj, ply, vtu")
    p.add_argument("--repair", action="store_true", help="repair fixable input problems instead of refusing")
    p.add_argument(
        "--glb",
        metavar="FILE.glb",
        help="also write all frames as one animated glTF binary (morph targets; tetrahedra: their boundary)",
    )


def times_of(args) -> list[float]:
    if args.t is not None:
        t = list(args.t)
    else:
        n = args.frames if args.frames is not None else args.default_frames
        if n is None or n < 1:
            raise LieshapeError("--frames must be at least 1")
        t = np.linspace(args.range[0], args.range[1], n).tolist() if n > 1 else [float(args.range[0])]
    if not np.isfinite(t).all():
        raise LieshapeError("times must be finite numbers")
    return [float(x) for x in t]


def output_extension(args, source: str, F: np.ndarray) -> str:
    ext = ("." + args.format.lstrip(".")) if args.format else Path(source).suffix.lower()
    if ext not in SURFACE_FORMATS + VOLUME_FORMATS:
        raise LieshapeError(f"unsupported output format {ext!r}")
    if F.shape[1] == 4 and ext not in VOLUME_FORMATS:
        raise LieshapeError(f"tetrahedra need a volume format ({', '.join(VOLUME_FORMATS)}), got {ext}")
    return ext


def _same_connectivity(path0, F0, path1, F1) -> None:
    if F0.shape != F1.shape or not np.array_equal(F0, F1):
        raise LieshapeError(f"{path1}: connectivity differs from {path0}'s (same elements in the same order needed)")


def cmd_interpolate(args) -> int:
    from ..meshes.interpolate import interpolation

    t = times_of(args)
    V0, F = read_mesh(args.source, repair=args.repair)
    V1, F1 = read_mesh(args.target, repair=args.repair)
    _same_connectivity(args.source, F, args.target, F1)
    if len(V0) != len(V1):
        raise LieshapeError(f"{args.target}: {len(V1)} vertices, {args.source} has {len(V0)}")
    ext = output_extension(args, args.source, F)
    path = interpolation(V0, V1, F, method=args.method, reconstruct=args.reconstruct)
    meta = {"source": args.source, "target": args.target, "method": args.method, "reconstruct": args.reconstruct}
    write_frames(args.output, ({"t": x} for x in t), lambda e: path(e["t"]), F, ext, meta=meta, desc="interpolate",
                 glb=args.glb)  # fmt: skip
    print(f"wrote {len(t)} frames to {args.output}")
    return 0


def cmd_morph(args) -> int:
    from ..meshes.interpolate import MeshMorph

    if len(args.weights) != len(args.targets):
        raise LieshapeError(f"--weights: {len(args.weights)} weights for {len(args.targets)} targets")
    t = times_of(args)
    V0, F = read_mesh(args.base, repair=args.repair)
    targets = []
    for path in args.targets:
        Vk, Fk = read_mesh(path, repair=args.repair)
        _same_connectivity(args.base, F, path, Fk)
        targets.append(Vk)
    ext = output_extension(args, args.base, F)
    morph = MeshMorph(V0, targets, F, args.weights, reconstruct=args.reconstruct)
    meta = {"base": args.base, "targets": args.targets, "weights": args.weights, "reconstruct": args.reconstruct}
    write_frames(args.output, ({"t": x} for x in t), lambda e: morph(e["t"]), F, ext, meta=meta, desc="morph",
                 glb=args.glb)  # fmt: skip
    print(f"wrote {len(t)} frames to {args.output}")
    return 0
