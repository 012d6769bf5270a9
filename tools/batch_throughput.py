"""Throughput of ``lieshape batch transfer`` with 1 and 2 workers: the horse gallop onto the camel (shared markers).

    python tools/batch_throughput.py OUT_FOLDER [REPEATS] [WORKERS...]

The 48 gallop poses go into one .npy stack, listed REPEATS times (default 42: 2,016 transfers); the marker weights
are cached in OUT_FOLDER first, so every run's setup is the correspondence read from the cache and one
factorisation. Prints, per worker count: transfers, wall seconds of the run (setup included, cluster start not),
poses per second, and the fraction of worker time spent outside the transfer kernel (reading, scheduling, writing,
setup), then the stored bytes per frame.
"""

from __future__ import annotations

import json
import shutil
import sys
import time
from pathlib import Path

import numpy as np


def main() -> None:
    from lieshape.batch.manifest import read_manifest
    from lieshape.batch.run import dask_client, run_transfer
    from lieshape.io.data import data_dir
    from lieshape.io.meshes import read_mesh
    from lieshape.io.sequences import read_sequence
    from lieshape.transfer import marker_correspondence, read_markers

    out = Path(sys.argv[1])
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 42
    workers = [int(w) for w in sys.argv[3:]] or [1, 2]
    out.mkdir(parents=True, exist_ok=True)
    d = data_dir() / "sumner"
    rest = d / "horse-gallop/horse-gallop-rest.obj"
    _, poses, _ = read_sequence(sorted((d / "horse-gallop").glob("00*.obj")), progress=False)
    np.save(out / "gallop.npy", poses)
    VP0, FP = read_mesh(rest)
    VQ0, FQ = read_mesh(d / "camel_ref.obj", repair=True)
    t0 = time.perf_counter()
    marker_correspondence(VP0, FP, VQ0, FQ, read_markers(d / "horse_camel.cons"), weights="biharmonic",
                          cache_dir=out / "weights", name=str(d / "horse_camel.cons"))  # fmt: skip
    print(f"marker weights (cached for the runs): {time.perf_counter() - t0:.1f} s")
    for dtype in ("float64", "float32"):
        job = {"method": "lie", "block": 16, "dtype": dtype, "repair": True}
        job["source"] = {"reference": str(rest), "poses": ["gallop.npy"] * repeats}
        job["targets"] = [{"name": "camel", "reference": str(d / "camel_ref.obj"),
                           "markers": str(d / "horse_camel.cons"), "weights_cache": "weights"}]  # fmt: skip
        (out / f"job-{dtype}.json").write_text(json.dumps(job))
    for w in workers:
        shutil.rmtree(out / "out.zarr", ignore_errors=True)
        with dask_client(None, w, 1) as client:
            s = run_transfer(read_manifest(out / "job-float64.json"), str(out / "out.zarr"), client, progress=False)
        outside = 1.0 - s.kernel_seconds / (w * s.wall_seconds)
        print(f"{w} worker(s): {s.frames} transfers in {s.wall_seconds:.1f} s: {s.frames / s.wall_seconds:.1f} poses/s,"
              f" kernel {s.kernel_seconds / s.frames * 1e3:.1f} ms a transfer, {outside:.0%} of worker time outside"
              f" the kernel")  # fmt: skip
    for dtype in ("float64", "float32"):
        shutil.rmtree(out / "small.zarr", ignore_errors=True)
        small = json.loads((out / f"job-{dtype}.json").read_text())
        small["source"]["poses"] = ["gallop.npy"]
        (out / "small.json").write_text(json.dumps(small))
        with dask_client(None, 1, 1) as client:
            s = run_transfer(read_manifest(out / "small.json"), str(out / "small.zarr"), client, progress=False)
        stored = sum(f.stat().st_size for f in (out / "small.zarr").rglob("*") if f.is_file())
        print(f"{dtype}: {stored / s.frames / 1e3:.0f} kB a frame stored ({len(VQ0) * 3 * np.dtype(dtype).itemsize / 1e3:.0f}"
              f" kB raw)")  # fmt: skip


if __name__ == "__main__":
    main()
