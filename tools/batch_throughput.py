"""Throughput of ``lieshape batch transfer`` with 1 and 2 workers: the horse gallop onto the camel (shared markers).

    python tools/batch_throughput.py OUT_FOLDER [--repeats 42] [--poses 48] [--workers 1 2] [--block 16]
                                                [--dtype float64]

The first ``--poses`` gallop poses go into one .npy stack, listed ``--repeats`` times (default 48 x 42: 2,016
transfers). The marker weights and the matching are cached in OUT_FOLDER first, so a run's setup is the
correspondence read from the cache, the transfer's setup and one factorisation per worker. Per worker count it
prints the wall time and poses per second, then what the time went to, from Dask's task stream and the chunk
tasks' own timings:

- setup: the setup task (correspondence from the cache, the transfer object, its factorisation) and each worker's
  rebuild of the factorisation after unpickling; done once per target, not per pose;
- steady state, per worker, from its first chunk task to its last: the transfer kernel, reading (the pose block
  tasks), writing (converting, zarr compression and write, SHA-256), and the rest (scheduling gaps, data moved
  between workers, (de)serialisation, idle); overhead = (reading + writing + rest) / steady-state time.

Then the stored bytes per frame in float64 and float32.
"""

from __future__ import annotations

import argparse
import json
import shutil
import time
from pathlib import Path

import numpy as np


def main() -> None:
    from distributed import get_task_stream

    from lieshape.batch.manifest import read_manifest
    from lieshape.batch.run import dask_client, run_transfer
    from lieshape.io.data import data_dir
    from lieshape.io.meshes import read_mesh
    from lieshape.io.sequences import read_sequence
    from lieshape.transfer import marker_correspondence, read_markers

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--repeats", type=int, default=42)
    ap.add_argument("--poses", type=int, default=48)
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--block", type=int, default=16)
    ap.add_argument("--dtype", default="float64", choices=("float64", "float32"))
    args = ap.parse_args()
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    d = data_dir().resolve() / "sumner"
    rest = d / "horse-gallop/horse-gallop-rest.obj"
    _, poses, _ = read_sequence(sorted((d / "horse-gallop").glob("00*.obj"))[: args.poses], progress=False)
    np.save(out / "gallop.npy", poses)
    VP0, FP = read_mesh(rest)
    VQ0, FQ = read_mesh(d / "camel_ref.obj", repair=True)
    t0 = time.perf_counter()
    marker_correspondence(VP0, FP, VQ0, FQ, read_markers(d / "horse_camel.cons"), weights="biharmonic",
                          cache_dir=out / "weights", name=str(d / "horse_camel.cons"))  # fmt: skip
    print(f"marker weights and matching (cached for the runs): {time.perf_counter() - t0:.1f} s")

    def manifest(dtype: str, repeats: int) -> Path:
        job = {"method": "lie", "block": args.block, "dtype": dtype, "repair": True}
        job["source"] = {"reference": str(rest), "poses": ["gallop.npy"] * repeats}
        job["targets"] = [{"name": "camel", "reference": str(d / "camel_ref.obj"),
                           "markers": str(d / "horse_camel.cons"), "weights_cache": "weights"}]  # fmt: skip
        path = out / f"job-{dtype}-{repeats}.json"
        path.write_text(json.dumps(job))
        return path

    for w in args.workers:
        shutil.rmtree(out / "out.zarr", ignore_errors=True)
        with dask_client(None, w, 1) as client, get_task_stream(client) as stream:
            s = run_transfer(read_manifest(manifest(args.dtype, args.repeats)), str(out / "out.zarr"), client,
                             progress=False)  # fmt: skip
        print(f"{w} worker(s): {s.frames} transfers in {s.wall_seconds:.1f} s: {s.frames / s.wall_seconds:.1f} "
              f"poses/s, kernel {s.kernel_seconds / s.frames * 1e3:.1f} ms a transfer")  # fmt: skip
        report(stream.data, s)
    for dtype in ("float64", "float32"):
        shutil.rmtree(out / "small.zarr", ignore_errors=True)
        with dask_client(None, 1, 1) as client:
            s = run_transfer(read_manifest(manifest(dtype, 1)), str(out / "small.zarr"), client, progress=False)
        stored = sum(f.stat().st_size for f in (out / "small.zarr").rglob("*") if f.is_file())
        print(f"{dtype}: {stored / s.frames / 1e3:.0f} kB a frame stored "
              f"({len(VQ0) * 3 * np.dtype(dtype).itemsize / 1e3:.0f} kB raw)")  # fmt: skip


def report(tasks: list[dict], s) -> None:
    """Setup, then per worker the steady state's kernel / reading / writing / rest, from the task stream."""
    compute: dict[str, list[tuple[str, float, float]]] = {}
    for t in tasks:
        for ss in t.get("startstops", ()):
            if ss["action"] == "compute":
                compute.setdefault(t["worker"], []).append((t["key"].split("-", 1)[0], ss["start"], ss["stop"]))
    setup_task = sum(b - a for spans in compute.values() for kind, a, b in spans if kind == "setup")
    rebuild = sum(w["setup"] for w in s.workers.values())
    print(f"  setup: {setup_task + rebuild:.1f} s worker time (setup task {setup_task:.1f} s, factorisations "
          f"rebuilt on the workers {rebuild:.1f} s)")  # fmt: skip
    total_kernel = total_steady = 0.0
    for worker, spans in sorted(compute.items()):
        chunks = [(a, b) for kind, a, b in spans if kind == "chunk"]
        mine = s.workers.get(worker)
        if not chunks or mine is None:
            continue
        lo, hi = min(a for a, _ in chunks), max(b for _, b in chunks)
        steady = hi - lo - mine["setup"]
        reading = sum(min(b, hi) - max(a, lo) for kind, a, b in spans if kind == "poses" and b > lo and a < hi)
        rest = steady - mine["kernel"] - mine["write"] - reading
        total_kernel += mine["kernel"]
        total_steady += steady
        print(f"  {worker}: {mine['frames']:.0f} transfers, steady state {steady:.1f} s: kernel {mine['kernel']:.1f} s,"
              f" reading {reading:.2f} s, writing {mine['write']:.2f} s, rest {rest:.2f} s: overhead "
              f"{1 - mine['kernel'] / steady:.1%}")  # fmt: skip
    if total_steady:
        print(f"  all workers: {1 - total_kernel / total_steady:.1%} of steady-state worker time outside the kernel")


if __name__ == "__main__":
    main()
