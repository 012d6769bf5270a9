"""``lieshape transfer``: carry a source's poses onto a target (thesis ch. 4, Alg. 3-4), or pose transfer."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from ..errors import LieshapeError
from ..io.frames import stem_names
from ..io.meshes import read_mesh
from ..io.progress import stage
from ..io.sequences import pose_paths, read_sequence
from ..registry import CORRESPONDENCE, HANDLE_WEIGHTS, TRANSFER
from .meshes import _outputs, check_exports, check_preview, export_up, output_extension, write_preview, write_sequence
from .options import add_method_option, count, examples, say_up_notes
from .outputs import sequence_outputs


def register(sub) -> None:
    p = sub.add_parser(
        "transfer",
        help="transfer source poses onto a target reference (registered, or different meshes via markers)",
        description="Deformation transfer (thesis Alg. 3-4): every source pose P1 of the source reference P0 gives "
        "the target reference Q0 the same deformation. Registered meshes (one connectivity) need nothing else; "
        "different meshes need marker pairs. --pose-transfer moves the difference between the references onto "
        "each pose instead (sec. 4.3.1, registered meshes). Each result is named after its source pose "
        "(OUT/STEM.<ext>, STEM-2 ... for a name seen before) and listed with it in OUT/frames.json.",
        epilog=examples(
            "lieshape transfer --source-ref horse-gallop/horse-gallop-rest.obj --source horse-gallop/ \\\n"
            "--target-ref camel_ref.obj --markers horse_camel.cons --repair -o camel-gallop/ --glb camel.glb",
            "lieshape transfer --source-ref horse_ref.obj --source horse-01.obj --target-ref camel_ref.obj \\\n"
            "--markers horse_camel.cons --correspondence closest-point --repair -o camel-poses/",
            "lieshape transfer --source-ref P0.obj --source P1.obj P2.obj --target-ref Q0.obj -o out/",
        ),
    )
    p.add_argument("--source-ref", required=True, metavar="P0", help="source reference mesh")
    p.add_argument(
        "--source",
        required=True,
        nargs="+",
        metavar="P1",
        help="source poses: files, folders or globs (in order); a folder's listing leaves out the source reference "
        "and files named as rest / reference meshes",
    )
    p.add_argument("--target-ref", required=True, metavar="Q0", help="target reference mesh")
    p.add_argument("--markers", metavar="M.cons|M.json", help="marker pairs when the meshes differ (Alg. 4)")
    p.add_argument(
        "--allow-many-markers",
        action="store_true",
        help="accept markers that pair one vertex with several (refused by default: most often a typo)",
    )
    add_method_option(p, "--method", TRANSFER, "lie")
    p.add_argument("--pose-transfer", action="store_true", help="pose transfer (registered meshes)")
    add_method_option(p, "--correspondence", CORRESPONDENCE, "weights", "with markers: the dense correspondence")
    add_method_option(p, "--weights", HANDLE_WEIGHTS, "biharmonic", "--correspondence weights: marker weights")
    p.add_argument(
        "--neighbours",
        type=count(1, 1000),
        default=None,
        help="--correspondence weights: source faces per target face in weight space (default 1, the thesis' "
        "nearest; K > 1: K nearest, averaged)",
    )
    p.add_argument(
        "--align",
        action="store_true",
        help="with markers: carry the deformation through the rotation that best maps source markers onto target's",
    )
    p.add_argument("--weights-cache", help="folder to cache the correspondence (marker weights, matching, "
                   "closest-point pairs) per (meshes, markers)")  # fmt: skip
    _outputs(p)
    p.set_defaults(func=cmd_transfer, outputs=sequence_outputs)


def cmd_transfer(args) -> int:
    from ..transfer import dense_correspondence, make_transfer, read_markers

    check_exports(args)
    check_preview(args.preview)
    stage("reading the references")
    VP0, FP = read_mesh(args.source_ref, repair=args.repair)
    VQ0, FQ = read_mesh(args.target_ref, repair=args.repair)
    up = export_up(args, VQ0, FQ)
    paths, skipped = pose_paths(args.source, args.source_ref)
    left_out = [f"{p} ({'the source reference' if _same(p, args.source_ref) else 'named as a rest mesh'})"
                for p in skipped]  # fmt: skip
    _, poses, FS = read_sequence(paths)
    if FS.shape != FP.shape or not np.array_equal(FS, FP):
        raise LieshapeError(f"{paths[0]}: faces differ from the source reference {args.source_ref}'s")
    if poses.shape[1] != len(VP0):
        raise LieshapeError(f"{paths[0]}: {poses.shape[1]} vertices, the source reference has {len(VP0)}")
    correspondence = None
    if args.neighbours is not None and args.correspondence != "weights":
        raise LieshapeError(f"--neighbours is for --correspondence weights, not {args.correspondence}")
    if args.markers:
        if args.pose_transfer:
            raise LieshapeError("--pose-transfer needs registered meshes: leave out --markers")
        markers = read_markers(args.markers, allow_many=args.allow_many_markers)
        correspondence = dense_correspondence(
            args.correspondence,
            VP0,
            FP,
            VQ0,
            FQ,
            markers,
            weights=args.weights,
            neighbours=args.neighbours or 1,
            cache_dir=args.weights_cache,
            name=args.markers,
        )
    elif not (FP.shape == FQ.shape and np.array_equal(FP, FQ)):
        raise LieshapeError(
            f"{args.target_ref}: connectivity differs from {args.source_ref}'s: give marker pairs with --markers"
        )
    ext = output_extension(args, args.target_ref, FQ)
    t0 = time.perf_counter()
    stage(f"setting up the {args.method} transfer ({len(FQ)} target elements)")
    tr = make_transfer(
        args.method, VP0, FP, VQ0, FQ, correspondence=correspondence, pose=args.pose_transfer, align=args.align
    )
    setup = time.perf_counter() - t0
    meta = {
        "source_ref": args.source_ref,
        "target_ref": args.target_ref,
        "markers": args.markers,
        "correspondence": args.correspondence if args.markers else None,
        "method": args.method,
        "pose_transfer": args.pose_transfer,
        "align": args.align,
        "setup_seconds": round(setup, 4),
    }
    entries = [{"source": str(p), "index": i} for i, p in enumerate(paths)]
    tap = write_sequence(args, entries, lambda e: tr(poses[e["index"]]), FQ, ext, up, meta=meta, desc="transfer",
                         rest=VQ0, k=4, names=stem_names(paths))  # fmt: skip
    print(f"wrote {len(paths)} transferred poses to {args.output}")
    if args.preview is not None:  # source poses above, their transfers below
        stage(f"drawing {args.preview}")
        write_preview(
            args.preview,
            [
                [(poses[i], FP, f"source {i}: {paths[i].name[-24:]}") for i, _ in tap.kept],
                [(X, FQ, f"result {i}") for i, X in tap.kept],
            ],
            up=up,
        )
    for text in left_out:
        print(f"lieshape: note: --source: left out {text}; name the file on its own to use it as a pose",
              file=sys.stderr)  # fmt: skip
    say_up_notes(args)
    return 0


def _same(a, b) -> bool:
    try:
        return Path(a).samefile(b)
    except OSError:
        return False
