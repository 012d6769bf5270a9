"""``lieshape batch transfer|interpolate|deform``: many transfers, in-betweens or handle poses on Dask distributed,
into a zarr store."""

from __future__ import annotations

import sys
from collections.abc import Callable

from .options import count
from .outputs import INTO, export_outputs, one


def register(sub) -> None:
    p = sub.add_parser(
        "batch",
        help="batch jobs on Dask distributed (a LocalCluster on loopback, or a scheduler): results in a zarr store",
        description="Batch jobs on Dask distributed, resumable (a rerun skips verified chunks) and fault-tolerant "
        "(Dask reruns the tasks of a worker that died). Without --scheduler (or DASK_SCHEDULER_ADDRESS) a "
        "LocalCluster on this machine, on loopback only, runs the job and is closed at the end.",
    )
    jobs = p.add_subparsers(dest="job", required=True, parser_class=type(p))
    _job(
        jobs,
        "transfer",
        "carry every source pose onto every target (thesis ch. 4)",
        "Every pose of the manifest's source onto every target; the store holds one array per target "
        "(targets/NAME/vertices: poses x vertices x 3), chunked by target x block of frames, with the source pose of "
        "every frame and the failures in its metadata. Bad items are reported by name; the rest completes.",
    )
    _job(
        jobs,
        "interpolate",
        "in-between every pair, and every consecutive pair of each sequence (thesis ch. 5)",
        "Every pair of the manifest (and each sequence's consecutive meshes) at every t; the store holds one array "
        "per path (paths/NAME/vertices: t x vertices x 3), chunked by path x block of frames.",
    )
    _job(
        jobs,
        "deform",
        "one mesh and handle set, one frame per handles file (thesis ch. 3, Alg. 1; or ARAP)",
        "Every handles file of the manifest (the same handles, each with its own motions) applied to the rest mesh; "
        "the store holds poses/MESH/vertices (files x vertices x 3), chunked by block of frames.",
    )
    _export(jobs)


def _export(jobs) -> None:
    from .options import add_up_option, examples, real

    e = jobs.add_parser(
        "export",
        help="one target's (path's, mesh's) frames of a store as a USD point cache",
        description="Write every frame of one array of a batch store (a transfer's target, an interpolation's "
        "path, a deformation's mesh) as one USD stage: a point cache (time-sampled points of one UsdGeom.Mesh, "
        "the faces of its mesh), upAxis and metersPerUnit set. Every block is checked complete first.",
        epilog=examples("lieshape batch export camels.zarr --target camel --usd camel.usdc --fps 30"),
    )
    e.add_argument("store", metavar="STORE.zarr", help="a store written by lieshape batch")
    e.add_argument("--target", required=True, metavar="NAME", help="the array: a target, path or mesh name")
    e.add_argument("--usd", required=True, metavar="FILE.usd", help="the stage to write (.usd, .usda, .usdc)")
    e.add_argument(
        "--usd-blendshapes",
        action="store_true",
        help="UsdSkel blend shapes (one per frame after the first, named by its source pose) instead",
    )
    e.add_argument(
        "--fps",
        type=real(0.0, 1e6, open_low=True),
        default=24.0,
        help="frames per second (default 24): frame k at k / fps s",
    )
    add_up_option(e)
    e.set_defaults(func=cmd_export, outputs=export_outputs)  # --usd checked before the store is read


def cmd_export(args) -> int:
    from ..batch.export import export_usd
    from .options import resolve_up, say_up_notes

    path = export_usd(args.store, args.target, args.usd, up=lambda V, F: resolve_up(args, V, F), fps=args.fps,
                      blendshapes=args.usd_blendshapes)  # fmt: skip
    say_up_notes(args)
    print(f"wrote {path}")
    return 0


def _job(jobs, name: str, help: str, description: str) -> None:
    from .options import examples

    example = f"lieshape batch {name} --manifest {name}.yaml -o {name}.zarr --workers 4"
    t = jobs.add_parser(name, help=help, description=description, epilog=examples(example))
    t.add_argument("--manifest", required=True, metavar="JOB.json|JOB.yaml", help="the job (see README)")
    t.add_argument("-o", "--output", required=True, metavar="STORE.zarr", help="zarr store (resumed if it exists)")
    t.add_argument("--scheduler", metavar="tcp://HOST:8786", help="a running Dask scheduler (default: LocalCluster)")
    t.add_argument("--workers", type=count(1, 4096), help="LocalCluster worker processes (default: one a core)")
    t.add_argument("--threads-per-worker", type=count(1, 4096), default=1, help="LocalCluster threads per worker")
    t.add_argument("--fail-fast", action="store_true", help="stop at the first failed item")
    t.set_defaults(func=cmd_batch, outputs=one("-o", "zarr store", INTO), staged=False)  # resumed in place


def cmd_batch(args) -> int:
    from ..batch.export import write_outputs
    from ..batch.manifest import read_manifest
    from ..batch.run import Summary, dask_client, run_deform, run_interpolate, run_transfer
    from ..errors import LieshapeError

    job = read_manifest(args.manifest, args.job)
    runs: dict[str, Callable[..., Summary]] = {"interpolate": run_interpolate, "deform": run_deform}
    run = runs.get(args.job, run_transfer)
    with dask_client(args.scheduler, args.workers, args.threads_per_worker) as client:
        summary = run(job, args.output, client, fail_fast=args.fail_fast)
    written, failed = write_outputs(job.outputs, args.output)
    summary.failures += failed
    for path in written:
        print(f"wrote {path}")
    for f in summary.failures:
        where = f" (in {f['in']})" if "in" in f else ""
        print(f"lieshape: failed: {f['item']}{where}: {f['error']}", file=sys.stderr)
    what = {"interpolate": "interpolated frames", "deform": "deformed frames"}.get(args.job, "transferred poses")
    print(
        f"wrote {summary.frames} {what} to {args.output} ({summary.skipped} already complete), "
        f"{summary.wall_seconds:.1f} s"
    )
    if summary.failures:
        raise LieshapeError(f"{len(summary.failures)} items failed (listed above and in {args.output}'s attributes)")
    return 0
