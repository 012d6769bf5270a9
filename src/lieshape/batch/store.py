"""The zarr store of a batch job, and which of its chunks are complete.

Layout: ``targets/<name>/vertices`` (``paths/<name>/vertices`` for an interpolation): frames x vertices x 3, the
job's dtype, chunked by ``block`` frames, so one chunk holds one target's vertices for one block of source poses;
compressed by Blosc (LZ4 after a byte shuffle: on vertex coordinates about twice as fast as zarr's default zstd and
a little smaller, only the shuffled sign and exponent bytes compressing). Its attributes name the target, its
reference and markers, the method and the source pose of every frame (frame i is pose i). Next to it, ``complete``
(blocks x 32 bytes, one chunk a block) holds the SHA-256 of each block's data once that block is written: a worker
writes the data, the client writes the digest afterwards, so an interrupted run never leaves a block marked
complete whose data is not all there, and a torn or altered chunk fails the check on a rerun (workers check the
marked blocks; a failed one is recomputed). The root's attributes hold the job (a rerun must be the same job), the
failures of the last run, and ``runs``: one record per run (start, end, frames written and skipped, its failures,
how it ended), appended, never overwritten.
"""

from __future__ import annotations

import functools
import hashlib
import json
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import LieshapeError

DIGEST = 32  # bytes of SHA-256


def digest(X: np.ndarray, dtype: str) -> np.ndarray:
    """SHA-256 of the block's data as stored, (32,) uint8."""
    data = np.ascontiguousarray(X, dtype=dtype)  # hashed through its buffer: no copy of the block
    return np.frombuffer(hashlib.sha256(data.data).digest(), dtype=np.uint8)


def fingerprint(job: dict) -> str:
    return hashlib.sha256(json.dumps(job, sort_keys=True).encode()).hexdigest()


def open_store(path: str | Path, job: dict, kind: str):
    """The root group of a new store, or of an existing one written by the same job (LieshapeError otherwise)."""
    import zarr

    p = Path(path)
    meta: dict[str, Any] = {"kind": kind, "job": job, "fingerprint": fingerprint(job)}
    if p.exists():
        try:
            root = zarr.open_group(str(p), mode="r+")
            old: Any = root.attrs.get("lieshape_batch")
        except Exception:  # not a zarr group at all
            old = None
        if not old or old.get("fingerprint") != meta["fingerprint"]:
            raise LieshapeError(f"{p}: exists and was not written by this job; give a new store path")
        return root
    root = zarr.open_group(str(p), mode="w")
    root.attrs.update({"lieshape_batch": meta, "failures": []})
    return root


def blocks(n_frames: int, block: int) -> list[tuple[int, int]]:
    """(start, stop) of every block of frames."""
    return [(s, min(s + block, n_frames)) for s in range(0, n_frames, block)]


def target_arrays(root, name: str, n_frames: int, n_vertices: int, block: int, dtype: str, attrs: dict):
    """(vertices, complete) of a target (a path, for an interpolation), created when missing; ``name`` is the
    group's path in the store, ``targets/<target>`` or ``paths/<path>``."""
    from zarr.codecs import BloscCodec

    group = root
    for part in name.split("/"):  # each level its own group: zarr 3 has no implicit groups
        group = group.require_group(part)
    if "vertices" in group:
        return group["vertices"], group["complete"]
    n_blocks = len(blocks(n_frames, block))
    V = group.create_array(
        "vertices",
        shape=(n_frames, n_vertices, 3),
        chunks=(block, n_vertices, 3),
        dtype=dtype,
        fill_value=np.nan,
        compressors=[BloscCodec(cname="lz4", clevel=5, shuffle="shuffle")],
    )
    V.attrs.update(attrs)
    done = group.create_array("complete", shape=(n_blocks, DIGEST), chunks=(1, DIGEST), dtype="uint8", fill_value=0)
    return V, done


def verified_blocks(store: str, name: str, tag: str, block: int, rows: list[int], marks: np.ndarray) -> list[int]:
    """The blocks among ``rows`` whose data matches their digest ``marks`` (one row each): a worker's task on a
    rerun, so that the store is read where the job runs, in parallel, and not through the client."""
    V = _vertices(str(store), name, tag)
    return [b for b, mark in zip(rows, marks, strict=True) if matches(V[b * block : (b + 1) * block], V.dtype, mark)]


def matches(X: np.ndarray, dtype, mark: np.ndarray) -> bool:
    """Whether the frames X, stored as ``dtype``, are the block whose digest is ``mark`` (a block is complete)."""
    return bool(np.array_equal(digest(X, str(dtype)), mark))


@functools.lru_cache(maxsize=64)
def _vertices(store: str, name: str, tag: str):
    """The array, opened once per process, store, group and job (``tag``: the job's fingerprint, so a store made
    anew at the same path by another job is opened anew by a long-lived worker)."""
    import zarr

    return zarr.open_array(store, path=f"{name}/vertices", mode="r+")


def write_block(store: str, name: str, tag: str, start: int, X: np.ndarray) -> None:
    """Write frames start..start+len(X) of the group ``name`` (a worker's part: whole chunks, no other writer)."""
    _vertices(str(store), name, tag)[start : start + len(X)] = X
