"""``batch transfer`` on a Dask client: the task graph, progress, failures and resume.

Tasks (Dask schedules them, moves their results between workers and reruns those of a worker that died):

- ``setup-<target>``: the transfer object of one target (the correspondence, the weights, the factorisation), built
  once on one worker; Dask hands the result to each worker that runs that target's blocks (pickled without the
  factor, which each worker rebuilds once on its first solve: ``linalg.cholesky.SparseSolver``);
- ``poses-<block>``: the source poses of one block, read once for all targets; a pose that cannot be read or has
  the wrong vertex count becomes a NaN frame and a failure named by the pose;
- ``chunk-<target>-<block>``: the block carried onto the target (thesis ch. 4: every pose's deformation given to
  the target reference), written by the worker straight into its own zarr chunk.

The client writes a block's digest into the store after its chunk task returns (``store``), never before, and only
for a block without failures, so a rerun recomputes exactly the blocks that are missing, torn or incomplete.
"""

from __future__ import annotations

import os
import sys
import time
import uuid
from collections.abc import Callable, Iterator
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import LieshapeError
from ..io.progress import counter
from .manifest import DeformJob, InterpolateJob, Pair, Pose, Target, TransferJob, load_stack
from .store import blocks, digest, open_store, target_arrays, verified_blocks, write_block

TIMES = ("kernel", "setup", "write")  # what a chunk task times (``compute_block``)


@dataclass
class Summary:
    """What a run did: frames written and skipped (already complete), failures, seconds in the transfer kernel,
    in rebuilding factorisations and in writing (each summed over workers) and wall-clock seconds of the run."""

    frames: int = 0
    skipped: int = 0
    failures: list[dict] = field(default_factory=list)
    kernel_seconds: float = 0.0
    setup_seconds: float = 0.0  # factorisations rebuilt on the workers (the setup tasks themselves not counted)
    write_seconds: float = 0.0  # chunks converted, written and hashed
    wall_seconds: float = 0.0
    workers: dict[str, dict[str, float]] = field(default_factory=dict)  # per worker: frames and each of TIMES


# ------------------------------------------------------------------------------------------- worker tasks


def _read_reference(path: str, repair: bool) -> tuple[np.ndarray, np.ndarray]:
    from ..io.meshes import read_mesh

    return read_mesh(path, repair=repair)


def build_transfer(method: str, align: bool, source, VQ0, FQ, target: Target):
    """The transfer object of one target (runs on a worker); ``source`` is (P0, faces)."""
    from ..transfer import make_transfer, marker_correspondence, read_markers

    VP0, FP = source
    correspondence = None
    if target.markers is not None:
        options: dict[str, Any] = {"weights": target.weights, "neighbours": target.neighbours}
        markers = read_markers(target.markers)
        options |= {"cache_dir": target.weights_cache, "name": target.markers}
        correspondence = marker_correspondence(VP0, FP, VQ0, FQ, markers, **options)
    elif not (FP.shape == FQ.shape and np.array_equal(FP, FQ)):
        raise LieshapeError(f"{target.reference}: connectivity differs from the source's: give the target markers")
    return make_transfer(method, VP0, FP, VQ0, FQ, correspondence=correspondence, align=align)


def build_interpolation(method: str, reconstruct: str, pair: Pair, repair: bool):
    """The path object of one pair (runs on a worker): the per-pair work of ch. 5 (encoding, tangents, unwrapping,
    the reconstruction's factorisation) done once for all its t."""
    from ..io.meshes import read_mesh
    from ..meshes.methods import interpolation
    from ..meshes.spline import MeshSpline

    V0, F = read_mesh(pair.start, repair=repair)
    meshes = [V0]
    for path in pair.keys[1:] or (pair.end,):
        Vk, Fk = read_mesh(path, repair=repair)
        if Fk.shape != F.shape or not np.array_equal(Fk, F):
            raise LieshapeError(f"{path}: connectivity differs from {pair.start}'s")
        meshes.append(Vk)
    if not pair.keys:
        return interpolation(V0, meshes[1], F, method, reconstruct)
    times = np.linspace(0.0, 1.0, len(meshes)) if pair.times is None else np.asarray(pair.times, dtype=float)
    return MeshSpline(meshes, F, (times - times[0]) / (times[-1] - times[0]), reconstruct=reconstruct)


class Posed:
    """A handle deformer of one rest mesh and handle set (thesis Alg. 1, ``lie`` / ``lie-refined``; or libigl's
    ARAP on the same handles), called with one handles file's motions: the deformed vertices."""

    def __init__(self, method: str, weights: str, V, F, elements):
        from ..deform.arap import ArapDeformer
        from ..deform.deformer import Deformer
        from ..deform.handles import handle_targets

        self.method, self.V, self.F, self.elements = method, V, F, elements
        self.deformer: ArapDeformer | Deformer
        if method == "arap":
            self.deformer = ArapDeformer(V, F, handle_targets(V, F, elements, [_still(e) for e in elements])[0])
        else:
            self.deformer = Deformer(V, F, elements, weights)

    def __call__(self, motions):
        from ..deform.handles import handle_targets

        if self.method == "arap":
            return self.deformer.update(handle_targets(self.V, self.F, self.elements, motions)[1])
        return self.deformer.update(motions, 1.0, refine=3 if self.method == "lie-refined" else 0)


def _still(_):
    from ..deform.handles import Motion

    return Motion(fixed=True)


def build_deformer(method: str, weights: str, rest, first: str) -> Posed:
    """The deformer of the rest mesh and the first handles file's handle set (runs on a worker)."""
    from ..deform.handles import read_mesh_handles

    V, F = rest
    return Posed(method, weights, V, F, [h.elements for h in read_mesh_handles(first, V, F)])


def load_handles(paths: list[str], rest, first: str):
    """The motions of every handles file of a block (None where one failed), their names, and the failures: a file
    that cannot be read, or whose handles are not the first file's."""
    from ..deform.handles import read_mesh_handles

    V, F = rest
    elements = [h.elements for h in read_mesh_handles(first, V, F)]
    out: list = []
    errors = []
    for path in paths:
        try:
            handles = read_mesh_handles(path, V, F)
            if len(handles) != len(elements) or any(
                not np.array_equal(h.elements, e) for h, e in zip(handles, elements, strict=False)
            ):
                raise LieshapeError(f"its handles' faces are not those of {first}")
            out.append([h.motion for h in handles])
        except Exception as exc:
            out.append(None)
            errors.append((path, _message(exc)))
    return out, list(paths), errors


def read_pose(pose: Pose, n: int, F: np.ndarray, rows: dict[tuple[str, int], np.ndarray] | None = None) -> np.ndarray:
    """One source pose (n, 3); LieshapeError when it cannot be read or does not fit the source reference.
    ``rows`` holds the stack rows already read (by path and row), so a block reads each stack once."""
    from ..io.meshes import read_mesh

    FS = F
    if pose.index is not None:
        found = (rows or {}).get((pose.path, pose.index))
        V = np.array(load_stack(pose.path)[pose.index] if found is None else found, dtype=np.float64)
    else:
        V, FS = read_mesh(pose.path)
    if V.shape != (n, 3):
        raise LieshapeError(f"{len(V)} vertices, the source reference has {n}")
    if FS.shape != F.shape or not np.array_equal(FS, F):
        raise LieshapeError("faces differ from the source reference's")
    if not np.isfinite(V).all():
        raise LieshapeError("non-finite vertex coordinates")
    return V


def _stack_rows(poses: list[Pose]) -> tuple[dict[tuple[str, int], np.ndarray], dict[str, str]]:
    """The stack rows of a block's poses, each stack opened once and read in one slice (its rows lo..hi: an .npz
    is decompressed once, a zarr stack reads each of its chunks once); and the stacks that could not be read."""
    wanted: dict[str, list[int]] = {}
    for pose in poses:
        if pose.index is not None:
            wanted.setdefault(pose.path, []).append(pose.index)
    rows: dict[tuple[str, int], np.ndarray] = {}
    errors = {}
    for path, index in wanted.items():
        lo, hi = min(index), max(index) + 1
        try:
            S = np.asarray(load_stack(path)[lo:hi])
        except Exception as exc:  # the stack's failure, reported for each of its poses
            errors[path] = _message(exc)
            continue
        rows.update({(path, i): S[i - lo] for i in index})
    return rows, errors


def load_block(poses: list[Pose], source) -> tuple[list, list[str], list[tuple[str, str]]]:
    """The block's poses ((n, 3) arrays, None where one failed), their names, and the failures as (pose name,
    message); ``source`` is the source reference (P0, faces) the poses must fit."""
    n, F = len(source[0]), source[1]
    rows, stack_errors = _stack_rows(poses)
    P: list = []
    errors = []
    for pose in poses:
        try:
            if pose.path in stack_errors:
                raise LieshapeError(stack_errors[pose.path])
            P.append(read_pose(pose, n, F, rows))
        except Exception as exc:  # any unreadable file is the pose's failure, not the block's
            P.append(None)
            errors.append((pose.name, _message(exc)))
    return P, [p.name for p in poses], errors


def apply(obj, x):
    """One frame: a transfer of pose x, a path at t = x."""
    return obj(x)


def factor_solvers(obj, depth: int = 4) -> None:
    """Build the factorisations that ``obj`` (a setup object, just unpickled on this worker) holds, so that a chunk
    task's kernel time excludes them: ``linalg.cholesky.SparseSolver`` rebuilds its factor on first use."""
    from ..linalg.cholesky import SparseSolver

    if isinstance(obj, SparseSolver):
        obj.factor  # noqa: B018  (the property builds it)
    elif depth > 0 and hasattr(obj, "__dict__"):
        for value in vars(obj).values():
            factor_solvers(value, depth - 1)


def compute_block(obj, loaded, call, store: str, name: str, tag: str, start: int, n_vertices: int, dtype: str):
    """One output chunk: ``call(obj, x)`` for every input x of the block (NaN frames for failed inputs), written
    into the store; returns (digest, failures, timings: seconds in ``call`` ("kernel"), rebuilding ``obj``'s
    factorisations on this worker ("setup", once a worker), converting, writing and hashing ("write"), and the
    worker's address)."""
    import numba

    numba.set_num_threads(1)  # one worker per core, one thread each: the parallel kernels stay on this thread
    t0 = time.perf_counter()
    factor_solvers(obj)
    setup = time.perf_counter() - t0
    inputs, names, read_errors = loaded
    X = np.full((len(inputs), n_vertices, 3), np.nan)
    errors = list(read_errors)
    kernel = 0.0
    for i, x in enumerate(inputs):
        if x is None:
            continue
        t0 = time.perf_counter()
        try:
            X[i] = call(obj, x)
        except Exception as exc:  # a numerical failure of one frame
            errors.append((names[i], _message(exc)))
        kernel += time.perf_counter() - t0
    t0 = time.perf_counter()
    stored = X.astype(dtype, copy=False)
    write_block(store, name, tag, start, stored)
    mark = digest(stored, dtype)
    return mark, errors, {"kernel": kernel, "setup": setup, "write": time.perf_counter() - t0, "worker": _worker()}


def _worker() -> str:
    """This worker's address (empty outside a Dask worker)."""
    try:
        from distributed import get_worker

        return str(get_worker().address)
    except ValueError:  # not in a worker
        return ""


def _message(exc: BaseException) -> str:
    text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    return text


# ------------------------------------------------------------------------------------------- the client


def _dashboard(client) -> str | None:
    """The dashboard's address when the scheduler serves one."""
    try:
        import bokeh  # noqa: F401  (the dashboard is served only with it)

        return client.dashboard_link if "dashboard" in client.scheduler_info().get("services", {}) else None
    except Exception:  # no bokeh, or an unusual scheduler: no link
        return None


@contextmanager
def dask_client(scheduler: str | None = None, workers: int | None = None, threads: int = 1) -> Iterator:
    """A Dask client: of the scheduler at ``scheduler`` (or ``DASK_SCHEDULER_ADDRESS``), else of a LocalCluster on
    loopback (``workers`` processes of ``threads`` threads), closed on exit."""
    import logging

    from distributed import Client, LocalCluster

    address = scheduler or os.environ.get("DASK_SCHEDULER_ADDRESS")
    if address:
        # a lost scheduler is our one line, not the comms' traces (silenced as the LocalCluster's silence_logs)
        names = ["distributed", "tornado.application", "asyncio"]
        names += [name for name in logging.root.manager.loggerDict if name.startswith("distributed.")]
        levels = {name: logging.getLogger(name).level for name in names}
        for name in names:
            logging.getLogger(name).setLevel(logging.CRITICAL)
        try:
            try:
                client = Client(address, timeout="20s")
            except (OSError, TimeoutError) as exc:
                raise LieshapeError(f"cannot reach the Dask scheduler at {address} ({_message(exc)})") from None
            try:
                yield client
            finally:
                client.close()
        finally:
            for name, level in levels.items():
                logging.getLogger(name).setLevel(level)
        return
    n = workers or max(1, (os.cpu_count() or 1) // threads)
    with (
        LocalCluster(
            n_workers=n,
            threads_per_worker=threads,
            host="127.0.0.1",
            dashboard_address="127.0.0.1:0",
            silence_logs=logging.CRITICAL,
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client


@dataclass
class Unit:
    """One output array of a job (one target of a transfer, one pair of an interpolation): its vertex count, its
    attributes, and the setup task that builds its object on a worker (``setup(*args)``)."""

    name: str
    n_vertices: int
    attrs: dict[str, Any]
    setup: Callable
    args: tuple


def _open(job, store: str, kind: str, client, reference: str):
    """The store opened for ``job``, the tag of its task keys, and the mesh ``reference`` read as a task: not
    scattered data, so a worker that dies holding it costs a re-read, never the job."""
    root = open_store(store, job.describe(), kind)
    tag = root.attrs["lieshape_batch"]["fingerprint"][:12]
    return root, tag, client.submit(_read_reference, reference, job.repair, key=f"reference-{tag}")


def run_transfer(job: TransferJob, store: str, client, *, fail_fast: bool = False, progress: bool = True) -> Summary:
    """Run ``job`` on ``client`` into the zarr store ``store`` (created, or resumed when it holds the same job)."""
    from ..io.meshes import read_mesh

    t_start = time.perf_counter()
    VP0, FP = read_mesh(job.source_reference, repair=job.repair)
    root, tag, source = _open(job, store, "transfer", client, job.source_reference)
    names = [p.name for p in job.poses]
    units, failures = [], []
    for target in job.targets:
        try:
            VQ0, FQ = read_mesh(target.reference, repair=job.repair)
        except LieshapeError as exc:
            failures.append({"item": f"targets/{target.name}", "error": _message(exc)})
            continue
        attrs: dict[str, Any] = {"target": target.name, "reference": target.reference, "markers": target.markers}
        attrs |= {"method": job.method, "source_reference": job.source_reference, "source_poses": names}
        args = (job.method, job.align, source, VQ0, FQ, target)
        units.append(Unit(f"targets/{target.name}", len(VQ0), attrs, build_transfer, args))

    def load(s: int, e: int):
        return client.submit(load_block, job.poses[s:e], source, key=f"poses-{s}-{tag}")

    summary = run_units(root, str(store), units, len(names), job.block, job.dtype, client, load, apply,
                        "batch transfer", fail_fast=fail_fast, progress=progress, failures=failures)  # fmt: skip
    summary.wall_seconds = time.perf_counter() - t_start
    return summary


def run_interpolate(
    job: InterpolateJob, store: str, client, *, fail_fast: bool = False, progress: bool = True
) -> Summary:
    """Run the interpolation ``job`` on ``client`` into the zarr store ``store`` (created, or resumed)."""
    from ..io.meshes import read_mesh

    t_start = time.perf_counter()
    root = open_store(store, job.describe(), "interpolate")
    units, failures = [], []
    for pair in job.pairs:
        try:
            n = len(read_mesh(pair.start, repair=job.repair)[0])
        except LieshapeError as exc:
            failures.append({"item": f"paths/{pair.name}", "error": _message(exc)})
            continue
        attrs: dict[str, Any] = {
            "path": pair.name,
            "from": pair.start,
            "to": pair.end,
            "method": job.method,
            "t": job.t,
        }
        if pair.keys:
            attrs |= {"method": "lie-spline", "keys": list(pair.keys), "times": pair.times and list(pair.times)}
        args = (job.method, job.reconstruct, pair, job.repair)
        units.append(Unit(f"paths/{pair.name}", n, attrs, build_interpolation, args))

    def load(s: int, e: int):
        return job.t[s:e], [f"t={t:g}" for t in job.t[s:e]], []

    summary = run_units(root, str(store), units, len(job.t), job.block, job.dtype, client, load, apply,
                        "batch interpolate", fail_fast=fail_fast, progress=progress, failures=failures)  # fmt: skip
    summary.wall_seconds = time.perf_counter() - t_start
    return summary


def run_deform(job: DeformJob, store: str, client, *, fail_fast: bool = False, progress: bool = True) -> Summary:
    """Run the deformation ``job`` on ``client`` into the zarr store ``store`` (created, or resumed)."""
    from ..io.meshes import read_mesh

    t_start = time.perf_counter()
    V, _ = read_mesh(job.mesh, repair=job.repair)
    root, tag, rest = _open(job, store, "deform", client, job.mesh)
    name = Path(job.mesh).stem
    attrs = {"mesh": job.mesh, "method": job.method, "weights": job.weights, "handles": job.handles}
    args = (job.method, job.weights, rest, job.handles[0])
    units = [Unit(f"poses/{name}", len(V), attrs, build_deformer, args)]

    def load(s: int, e: int):
        return client.submit(load_handles, job.handles[s:e], rest, job.handles[0], key=f"handles-{s}-{tag}")

    summary = run_units(root, str(store), units, len(job.handles), job.block, job.dtype, client, load, apply,
                        "batch deform", fail_fast=fail_fast, progress=progress)  # fmt: skip
    summary.wall_seconds = time.perf_counter() - t_start
    return summary


VERIFY = 64  # marked blocks checked per verification task on a rerun


def run_units(root, store: str, units: list[Unit], n_frames: int, block: int, dtype: str, client, load: Callable,
              call: Callable, label: str, *, fail_fast: bool = False, progress: bool = True,
              failures=()) -> Summary:  # fmt: skip
    """The tasks of a job: per unit its setup and one chunk task per block not yet verified complete (the marked
    blocks are checked by worker tasks); ``load(s, e)`` gives the inputs of frames s..e (a future shared by the
    units, or a value); ``call(obj, x)`` one frame. Each block's digest is written after its chunk task returned,
    per batch of results; the run's record (appended to ``runs``) and failures go into the root's attributes at
    the end, also when interrupted. A lost scheduler is a LieshapeError (the store resumes on a rerun)."""
    summary = Summary(failures=list(failures))
    record: dict[str, Any] = {"started": _now(), "ended": None, "outcome": "interrupted"}
    pending: list = []  # live views of the futures not yet done (never the futures: a used block is released)
    try:
        _run_units(root, store, units, n_frames, block, dtype, client, load, call, label, fail_fast, progress,
                   summary, pending)  # fmt: skip
        record["outcome"] = "failed items" if summary.failures else "complete"
    except LieshapeError as exc:
        record["outcome"] = f"stopped: {exc}"
        raise
    except Exception as exc:
        if client.status == "running":
            raise
        lost = LieshapeError(f"lost the Dask scheduler ({_message(exc)}): rerun to resume")
        record["outcome"] = f"stopped: {lost}"
        raise lost from None
    finally:
        if client.status == "running":
            client.cancel([f for view in pending for f in view if hasattr(f, "cancel")])
        record |= {"ended": _now(), "frames": summary.frames, "skipped": summary.skipped}
        record["failures"] = summary.failures
        root.attrs["failures"] = summary.failures
        root.attrs["runs"] = [*root.attrs.get("runs", []), record]
    return summary


def _run_units(root, store: str, units: list[Unit], n_frames: int, block: int, dtype: str, client, load: Callable,
               call: Callable, label: str, fail_fast: bool, progress: bool, summary: Summary,
               pending: list) -> None:  # fmt: skip
    from distributed import as_completed

    spans = blocks(n_frames, block)
    tag = root.attrs["lieshape_batch"]["fingerprint"][:12]
    run = uuid.uuid4().hex[:8]  # this run's tasks that read or write the store: never those of an earlier run
    keys = {unit.name: unit.name.replace("/", "-") for unit in units}
    link = _dashboard(client) if progress else None
    if link:
        print(f"{label}: Dask dashboard at {link}", file=sys.stderr, flush=True)
    arrays = {}
    checks = []
    for unit in units:
        _, done = target_arrays(root, unit.name, n_frames, unit.n_vertices, block, dtype, unit.attrs)
        arrays[unit.name] = done
        marks = done[:]
        marked = np.flatnonzero(marks.any(axis=1))
        for i in range(0, len(marked), VERIFY):
            group = marked[i : i + VERIFY]
            key = f"verify-{keys[unit.name]}-{i}-{run}"
            future = client.submit(verified_blocks, store, unit.name, tag, block, group.tolist(), marks[group], key=key)
            checks.append((unit.name, future))
    verified: dict[str, set[int]] = {unit.name: set() for unit in units}
    for name, good in zip([n for n, _ in checks], client.gather([f for _, f in checks]) if checks else [], strict=True):
        verified[name].update(good)
    todo: dict[str, tuple[Unit, list[int]]] = {}  # unit name -> (unit, blocks to compute)
    for unit in units:
        ok = verified[unit.name]
        summary.skipped += sum(e - s for b, (s, e) in enumerate(spans) if b in ok)
        missing = [b for b in range(len(spans)) if b not in ok]
        if missing:
            todo[unit.name] = (unit, missing)
    total = sum(spans[b][1] - spans[b][0] for _, missing in todo.values() for b in missing)
    stack = ExitStack()  # the frames counted with rate and ETA (io.progress), closed in the finally below
    update = stack.enter_context(counter(total, label, "frame")) if progress else None
    setups = {}
    for name, (unit, _) in todo.items():
        setups[name] = client.submit(unit.setup, *unit.args, key=f"setup-{keys[name]}-{tag}")
    users: dict[int, int] = {}
    for _, missing in todo.values():
        for b in missing:
            users[b] = users.get(b, 0) + 1
    loads = {b: load(*spans[b]) for b in sorted(users)}
    chunks = {}
    for b in sorted(users):  # block-major: a block's inputs are released once every unit has it
        for name, (unit, missing) in todo.items():
            if b in missing:
                args = (setups[name], loads[b], call, store, name, tag, spans[b][0])
                key = f"chunk-{keys[name]}-{b}-{run}"
                future = client.submit(compute_block, *args, unit.n_vertices, dtype, key=key)
                chunks[future] = (name, b)
    pending += [setups.values(), loads.values(), chunks.keys()]
    failed_units: set[str] = set()
    try:
        for batch in as_completed(list(chunks), with_results=True, raise_errors=False).batches():
            marks_of: dict[str, tuple[list[int], list[np.ndarray]]] = {}
            for future, result in batch:
                name, b = chunks.pop(future)
                s, e = spans[b]
                if future.status == "error":
                    if name not in failed_units:
                        failed_units.add(name)
                        summary.failures.append({"item": name, "error": _message(result[1])})
                elif future.status == "finished" or (future.status == "lost" and isinstance(result, tuple)):
                    # "lost": done and its result gathered, then the worker holding it died (the result is in hand)
                    mark, errors, times = result
                    summary.kernel_seconds += times["kernel"]
                    summary.setup_seconds += times["setup"]
                    summary.write_seconds += times["write"]
                    summary.frames += e - s
                    mine = summary.workers.setdefault(times["worker"], dict.fromkeys(("frames", *TIMES), 0.0))
                    mine["frames"] += e - s
                    for k in TIMES:
                        mine[k] += times[k]
                    if not errors:
                        rows, digests = marks_of.setdefault(name, ([], []))
                        rows.append(b)
                        digests.append(mark)
                    summary.failures += [{"item": item, "in": name, "error": msg} for item, msg in errors]
                else:  # cancelled: the client cancels every future when it loses the scheduler
                    raise LieshapeError(f"lost the Dask scheduler ({client.scheduler.address}): rerun to resume")
                users[b] -= 1
                if users[b] == 0:
                    del loads[b]
                if update is not None:
                    update(e - s)
            for name, (rows, digests) in marks_of.items():  # after the data: these blocks are complete
                arrays[name].oindex[np.array(rows), :] = np.stack(digests)
            if fail_fast and summary.failures:
                first = summary.failures[0]
                raise LieshapeError(f"{first['item']}: {first['error']} (--fail-fast: stopped)")
    finally:
        stack.close()


def _now() -> str:
    """UTC now, ISO 8601 to the second."""
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
