"""``lieshape deform``: pose a mesh with handles (thesis Alg. 1), or libigl's ARAP on the same handles."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import LieshapeError
from ..io.meshes import read_mesh, write_mesh
from ..io.progress import stage
from ..registry import DEFAULT_HANDLE_WEIGHTS, DEFORMATION, HANDLE_WEIGHTS
from .meshes import (
    add_exports,
    add_preview,
    check_exports,
    check_preview,
    check_sequence_memory,
    export_up,
    write_preview,
    write_sequence,
)
from .options import add_method_option, count, examples, real, say_up_notes
from .outputs import FILE, FOLDER, Out, export_outputs


def register(sub) -> None:
    p = sub.add_parser(
        "deform",
        help="deform a mesh by handles (fixed / rotated any angle / moved / 4x4 maps)",
        description="Pose MESH by the handles of H.json (thesis Alg. 1): each handle's faces follow its motion "
        "exactly, the rest is blended by per-face weights on the dual graph and reconstructed.",
        epilog=examples(
            "lieshape deform bar.obj --handles twist.json -o twisted.obj --preview twisted.png",
            "lieshape deform bar.obj --handles twist.json --frames 24 -o frames/ --weights-cache weights/",
        ),
    )
    p.add_argument("mesh", help="rest mesh (triangles or tetrahedra)")
    p.add_argument("--handles", required=True, help='H.json: {"handles": [{"faces": [...], ...}, ...]}')
    p.add_argument("-o", "--output", required=True, help="output mesh file, or folder with --frames")
    add_method_option(p, "--method", DEFORMATION, "lie")
    add_method_option(p, "--weights", HANDLE_WEIGHTS, DEFAULT_HANDLE_WEIGHTS, "handle weights")
    p.add_argument("--weights-cache", help="folder to cache weights per (mesh, handles)")
    p.add_argument(
        "--frames", type=count(1), help="write N frames at fractions 0..1 of the handle motion into a folder"
    )
    p.add_argument(
        "--iterations",
        type=count(1, 100000),
        default=None,
        help="ARAP iterations (arap, default 10) / refinement steps (lie-refined, default 3)",
    )
    p.add_argument("--data-driven", nargs="+", metavar="EXAMPLE", help="example poses of MESH (Alg. 2)")
    p.add_argument("--components", type=count(1, 100000), default=1, help="principal directions kept (--data-driven)")
    p.add_argument(
        "--blend", type=real(0.0, 1.0), default=1.0, help="0: Alg. 1 result, 1: its projection (--data-driven)"
    )
    p.add_argument("--repair", action="store_true", help="repair fixable input problems instead of refusing")
    add_exports(p, "also write an animated glTF binary: the --frames, or without --frames rest (0 s) and result (1 s)")
    add_preview(p, "rest and result side by side (--frames: up to 5 evenly chosen, rest first), handles coloured")
    p.set_defaults(func=cmd_deform, outputs=_outputs)


def _outputs(args) -> list[Out]:
    """``-o``: a mesh file, or a folder of frames with ``--frames``; and the exports."""
    from ..io.meshes import MESH_FORMATS

    if args.frames is not None:
        main = Out(args.output, "-o", "frames folder", FOLDER)
    else:
        main = Out(args.output, "-o", "mesh file", FILE, MESH_FORMATS)
    return [main, *export_outputs(args)]


def cmd_deform(args) -> int:
    from ..deform.deformer import Deformer
    from ..deform.handles import check_disjoint, handle_targets, read_mesh_handles

    check_exports(args)
    check_preview(args.preview)
    stage("reading the mesh")
    V, F = read_mesh(args.mesh, repair=args.repair)
    up = export_up(args, V, F)
    handles = read_mesh_handles(args.handles, V, F)
    check_disjoint(F, [h.elements for h in handles], args.handles)
    hel = [h.elements for h in handles]  # the handles, coloured in the preview
    if args.frames is not None and args.frames < 1:
        raise LieshapeError("--frames must be at least 1")
    check_sequence_memory(args, args.frames or 2, len(V))
    times = [1.0] if args.frames is None else list(np.linspace(0.0, 1.0, args.frames)) if args.frames > 1 else [1.0]
    if args.method == "arap":
        from ..deform.arap import ArapDeformer

        if any(h.motion.tangent is not None for h in handles):
            raise LieshapeError(f"{args.handles}: ARAP needs positions: 'tangent' handles are for --method lie")
        elements, motions = [h.elements for h in handles], [h.motion for h in handles]
        verts, _ = handle_targets(V, F, elements, motions)
        stage("setting up ARAP")
        arap = ArapDeformer(V, F, verts, iterations=args.iterations or 10)

        def frame(t):
            return arap.update(handle_targets(V, F, elements, motions, t)[1])
    else:
        deformer = Deformer(V, F, [h.elements for h in handles], args.weights, args.weights_cache)
        refine = 0 if args.method == "lie" else (3 if args.iterations is None else args.iterations)
        space = None
        if args.data_driven:
            from ..deform.data_driven import DeformationSpace

            if not 0.0 <= args.blend <= 1.0:
                raise LieshapeError("--blend must be in [0, 1]")
            examples = []
            for path in args.data_driven:
                Xj, Fj = read_mesh(path, repair=args.repair)
                if Fj.shape != F.shape or not np.array_equal(Fj, F):
                    raise LieshapeError(f"{path}: connectivity differs from {args.mesh}'s")
                examples.append(Xj)
            stage(f"learning from {len(examples)} examples")
            space = DeformationSpace.learn(V, F, examples, args.components)

        def frame(t):
            return deformer.update([h.motion for h in handles], t, refine=refine, space=space, blend=args.blend)

    if args.frames is None:
        out = Path(args.output)
        stage(f"deforming ({args.method})")
        result = frame(1.0)
        write_mesh(out, result, F)
        print(f"wrote {out}")
        if args.glb is not None:
            from ..io.gltf import write_glb

            write_glb(args.glb, [V, result], F, times=[0.0, 1.0], up=up)
            print(f"wrote {args.glb}")
        if args.usd is not None:
            from ..io.usd import write_usd

            write_usd(args.usd, [V, result], F, [0.0, 1.0], up=up, blendshapes=args.usd_blendshapes,
                      shape_names=[args.method] if args.usd_blendshapes else None)  # fmt: skip
            print(f"wrote {args.usd}")
        if args.preview is not None:
            stage(f"drawing {args.preview}")
            write_preview(args.preview, [[(V, F, "rest", hel), (result, F, args.method, hel)]], up=up)
        say_up_notes(args)
        return 0
    ext = Path(args.mesh).suffix.lower()
    meta = {"mesh": args.mesh, "handles": args.handles, "method": args.method}
    # the preview: up to 5 evenly chosen frames (t = 0 is the rest pose; drawn first when it is no frame)
    entries = [{"t": float(t)} for t in times]
    tap = write_sequence(args, entries, lambda e: frame(e["t"]), F, ext, up, meta=meta, desc="deform")
    print(f"wrote {len(times)} frames to {args.output}")
    if args.preview is not None:
        panels = [(X, F, "rest" if times[i] == 0 else f"{args.method} t = {times[i]:.2g}", hel) for i, X in tap.kept]
        if times[0] != 0:
            panels.insert(0, (V, F, "rest", hel))
        stage(f"drawing {args.preview}")
        write_preview(args.preview, [panels], up=up)
    say_up_notes(args)
    return 0
