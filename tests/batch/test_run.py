"""``lieshape batch transfer`` on a LocalCluster on loopback (2 workers x 1 thread, or 1): the store equals the
serial library calls to 1e-12, bad items are reported by name while the rest completes, a worker killed mid-run
costs only its tasks, and an interrupted run resumes to the same store."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import zarr

from lieshape import shapes
from lieshape.batch.manifest import load_stack, read_manifest
from lieshape.batch.run import dask_client, run_deform, run_interpolate, run_transfer
from lieshape.cli.main import main
from lieshape.errors import LieshapeError
from lieshape.io.data import data_dir
from lieshape.io.meshes import read_mesh, write_mesh
from lieshape.transfer import make_transfer, marker_correspondence, read_markers

pytestmark = pytest.mark.xdist_group("batch")  # one worker runs them: the clusters are shared by the module


@pytest.fixture(scope="module", params=[2, 1], ids=["2-workers", "1-worker"])
def client(request):
    with dask_client(None, request.param, 1) as c:
        yield c


def bar_job(folder: Path, n_poses=12, segments=(8, 2, 2), block=4, method="lie", files=2) -> Path:
    """A bar's poses (a stack and ``files`` OBJ files) onto two registered targets; returns the manifest."""
    V, F = shapes.bar(segments=segments)
    write_mesh(folder / "ref.obj", V, F)
    write_mesh(folder / "big.obj", 1.5 * V + 1.0, F)
    write_mesh(folder / "odd.obj", V * np.array([1.0, 0.5, 2.0]), F)
    angles = np.linspace(0.0, 3.0, n_poses)
    np.save(folder / "poses.npy", np.stack([shapes.twist(shapes.bend(V, a / 3), a) for a in angles[files:]]))
    for i in range(files):
        write_mesh(folder / f"pose{i}.obj", shapes.twist(V, angles[i]), F)
    poses = [f"pose{i}.obj" for i in range(files)] + ["poses.npy"]
    data = {"method": method, "block": block, "source": {"reference": "ref.obj", "poses": poses}}
    data["targets"] = [{"name": "big", "reference": "big.obj"}, {"name": "odd", "reference": "odd.obj"}]
    (folder / "job.json").write_text(json.dumps(data))
    return folder / "job.json"


def cylinder_job(folder: Path) -> Path:
    """A coarse cylinder's bends onto a finer cylinder (another connectivity) through markers, Sumner's method."""
    Vc, Fc = shapes.cylinder(rings=10, sectors=8)
    Vf, Ff = shapes.cylinder(rings=20, sectors=16)
    write_mesh(folder / "coarse.obj", Vc, Fc)
    write_mesh(folder / "fine.obj", Vf, Ff)
    pairs = [[r * 8 + s, 2 * r * 16 + 2 * s] for r in (0, 5, 10) for s in (0, 4)]
    (folder / "markers.json").write_text(json.dumps({"pairs": pairs}))
    np.save(folder / "bends.npy", np.stack([shapes.bend(Vc, a) for a in np.linspace(0.2, 1.5, 6)]))
    data = {"method": "sumner", "block": 4, "source": {"reference": "coarse.obj", "poses": "bends.npy"}}
    data["targets"] = [{"name": "fine", "reference": "fine.obj", "markers": "markers.json"}]
    (folder / "job.json").write_text(json.dumps(data))
    return folder / "job.json"


def serial(manifest: Path) -> dict[str, np.ndarray]:
    """Every target's frames by the library, one call per pose."""
    job = read_manifest(manifest)
    VP0, FP = read_mesh(job.source_reference, repair=job.repair)
    poses = [np.asarray(load_stack(p.path)[p.index]) if p.index is not None else read_mesh(p.path)[0]
             for p in job.poses]  # fmt: skip
    out = {}
    for t in job.targets:
        VQ0, FQ = read_mesh(t.reference, repair=job.repair)
        C = None
        if t.markers:
            C = marker_correspondence(VP0, FP, VQ0, FQ, read_markers(t.markers), weights=t.weights, name=t.markers)
        tr = make_transfer(job.method, VP0, FP, VQ0, FQ, correspondence=C)
        out[t.name] = np.stack([tr(P) for P in poses])
    return out


def stored(store: Path) -> dict[str, np.ndarray]:
    root = zarr.open_group(str(store), mode="r")
    return {name: root[f"targets/{name}/vertices"][:] for name in root["targets"].group_keys()}


def assert_equals_serial(store: Path, manifest: Path) -> None:
    want, got = serial(manifest), stored(store)
    assert sorted(got) == sorted(want)
    for name in want:
        assert got[name].shape == want[name].shape
        assert np.abs(got[name] - want[name]).max() <= 1e-12


@pytest.mark.parametrize("make", [bar_job, cylinder_job], ids=["bar", "cylinders"])
def test_store_equals_serial_calls(client, tmp_path, make):
    manifest = make(tmp_path)
    summary = run_transfer(read_manifest(manifest), str(tmp_path / "out.zarr"), client, progress=False)
    assert not summary.failures and summary.frames == sum(len(x) for x in serial(manifest).values())
    assert_equals_serial(tmp_path / "out.zarr", manifest)
    root = zarr.open_group(str(tmp_path / "out.zarr"), mode="r")
    V = root[f"targets/{next(iter(root['targets'].group_keys()))}/vertices"]
    assert V.chunks[0] == 4 and V.attrs["source_poses"] == [p.name for p in read_manifest(manifest).poses]
    assert V.compressors  # compressed
    from distributed import get_task_stream

    with get_task_stream(client) as stream:
        again = run_transfer(read_manifest(manifest), str(tmp_path / "out.zarr"), client, progress=False)
    assert again.frames == 0 and again.skipped == summary.frames  # every block verified, nothing recomputed
    workers = set(client.scheduler_info()["workers"])
    checks = [t for t in stream.data if t["key"].startswith("verify-")]
    assert checks and {t["worker"] for t in checks} <= workers  # the marked blocks are checked by worker tasks


def test_bad_items_are_named_and_the_rest_completes(client, tmp_path):
    manifest = bar_job(tmp_path, n_poses=10, files=3)
    (tmp_path / "pose1.obj").write_text("this is not a mesh\n")
    V, F = shapes.bar(segments=(4, 1, 1))
    write_mesh(tmp_path / "pose2.obj", V, F)  # wrong vertex count
    summary = run_transfer(read_manifest(manifest), str(tmp_path / "out.zarr"), client, progress=False)
    bad = sorted({Path(f["item"]).name for f in summary.failures})
    assert bad == ["pose1.obj", "pose2.obj"]
    assert any("vertices" in f["error"] for f in summary.failures if f["item"].endswith("pose2.obj"))
    root = zarr.open_group(str(tmp_path / "out.zarr"), mode="r")
    assert len(root.attrs["failures"]) == len(summary.failures) == 4  # two poses, two targets
    want, got = serial_without(manifest, {1, 2}), stored(tmp_path / "out.zarr")
    for name in want:
        assert np.isnan(got[name][[1, 2]]).all()
        keep = [i for i in range(10) if i not in (1, 2)]
        assert np.abs(got[name][keep] - want[name][keep]).max() <= 1e-12
    assert not root["targets/big/complete"][0].any() and root["targets/big/complete"][1].any()  # failed block open
    V, F = shapes.bar(segments=(8, 2, 2))
    write_mesh(tmp_path / "pose2.obj", V, F)  # mended: the rerun computes the open block, pose1 fails again
    again = run_transfer(read_manifest(manifest), str(tmp_path / "out.zarr"), client, progress=False)
    assert sorted({Path(f["item"]).name for f in again.failures}) == ["pose1.obj"] and again.frames == 2 * 4
    root = zarr.open_group(str(tmp_path / "out.zarr"), mode="r")
    runs = root.attrs["runs"]  # each run's record kept: the first run's failures are not overwritten
    assert [len(r["failures"]) for r in runs] == [4, 2] and [r["outcome"] for r in runs] == ["failed items"] * 2
    assert runs[1]["skipped"] == 2 * 6 and root.attrs["failures"] == runs[1]["failures"]


def serial_without(manifest: Path, bad: set[int]) -> dict[str, np.ndarray]:
    job = read_manifest(manifest)
    VP0, FP = read_mesh(job.source_reference, repair=job.repair)
    poses = [VP0 if i in bad else (np.load(p.path)[p.index] if p.index is not None else read_mesh(p.path)[0])
             for i, p in enumerate(job.poses)]  # fmt: skip
    return {t.name: np.stack([make_transfer(job.method, VP0, FP, *read_mesh(t.reference))(P) for P in poses])
            for t in job.targets}  # fmt: skip


def test_command_line_reports_failures_and_fail_fast(tmp_path, capsys):
    manifest = bar_job(tmp_path, n_poses=8, files=2)
    (tmp_path / "pose1.obj").write_text("garbage\n")
    args = ["batch", "transfer", "--manifest", str(manifest), "--workers", "1"]
    assert main([*args, "-o", str(tmp_path / "a.zarr")]) == 2
    err = capsys.readouterr().err
    assert "lieshape: failed: " in err and "pose1.obj (in targets/big)" in err
    assert err.strip().splitlines()[-1].startswith("lieshape: error: 2 items failed")
    assert main([*args, "-o", str(tmp_path / "b.zarr"), "--fail-fast"]) == 2
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert last.startswith("lieshape: error: ") and "pose1.obj" in last and "--fail-fast" in last


def test_zarr_pose_stacks_and_a_store_as_the_next_jobs_input(client, tmp_path):
    """Poses from a zarr array (chunks that do not match the job's blocks), then one target's frames of that store
    as the source poses of a second job: both equal the serial calls."""
    manifest = bar_job(tmp_path, n_poses=9, files=0)
    S = np.load(tmp_path / "poses.npy")
    zarr.create_array(str(tmp_path / "poses.zarr"), shape=S.shape, chunks=(3, S.shape[1], 3), dtype="f8")[:] = S
    data = json.loads(manifest.read_text())
    data["source"]["poses"] = "poses.zarr"
    manifest.write_text(json.dumps(data))
    run_transfer(read_manifest(manifest), str(tmp_path / "a.zarr"), client, progress=False)
    assert_equals_serial(tmp_path / "a.zarr", manifest)
    data = {"source": {"reference": "big.obj", "poses": "a.zarr/targets/big/vertices"}, "block": 4}
    data["targets"] = [{"name": "odd", "reference": "odd.obj"}]
    (tmp_path / "next.json").write_text(json.dumps(data))
    summary = run_transfer(read_manifest(tmp_path / "next.json"), str(tmp_path / "b.zarr"), client, progress=False)
    assert summary.frames == 9 and not summary.failures
    assert_equals_serial(tmp_path / "b.zarr", tmp_path / "next.json")


def test_the_dashboard_link_is_printed_and_served_on_loopback(client, tmp_path, capsys):
    import urllib.request

    manifest = bar_job(tmp_path, n_poses=4)
    run_transfer(read_manifest(manifest), str(tmp_path / "out.zarr"), client)
    line = next(x for x in capsys.readouterr().err.splitlines() if "dashboard" in x)
    link = line.split(" at ", 1)[1]
    assert link.startswith("http://127.0.0.1:") and link.endswith("/status")
    with urllib.request.urlopen(link, timeout=30) as page:
        assert page.status == 200 and b"bokeh" in page.read().lower()


def test_a_store_of_another_job_is_refused(client, tmp_path):
    manifest = bar_job(tmp_path, n_poses=4)
    run_transfer(read_manifest(manifest), str(tmp_path / "out.zarr"), client, progress=False)
    data = json.loads(manifest.read_text())
    data["block"] = 2
    manifest.write_text(json.dumps(data))
    with pytest.raises(Exception, match="not written by this job"):
        run_transfer(read_manifest(manifest), str(tmp_path / "out.zarr"), client, progress=False)


def test_torn_and_unmarked_chunks_are_recomputed(client, tmp_path):
    manifest = bar_job(tmp_path, n_poses=12)
    store = tmp_path / "out.zarr"
    run_transfer(read_manifest(manifest), str(store), client, progress=False)
    root = zarr.open_group(str(store), mode="r+")
    root["targets/big/complete"][1] = 0  # as if the run stopped between the data and the marker
    V = root["targets/odd/vertices"]
    V[8:12] = V[8:12] + 1.0  # as if a chunk were torn: its data no longer matches its marker
    again = run_transfer(read_manifest(manifest), str(store), client, progress=False)
    assert again.frames == 8 and again.skipped == 16
    assert_equals_serial(store, manifest)


# ------------------------------------------------------------------------------------------- faults


def _marked(store: Path) -> int:
    try:
        root = zarr.open_group(str(store), mode="r")
        return sum(int(root[f"targets/{n}/complete"][:].any(axis=1).sum()) for n in root["targets"].group_keys())
    except Exception:  # not created yet
        return 0


def test_a_killed_worker_costs_only_its_tasks(tmp_path):
    """One worker's process ended by SIGKILL mid-run: Dask reruns its tasks (the nanny starts a new worker), and
    the store equals the serial run."""
    manifest = bar_job(tmp_path, n_poses=160, segments=(40, 6, 6), block=2, files=0)
    store = tmp_path / "out.zarr"
    with dask_client(None, 2, 1) as client:
        pids = list(client.run(os.getpid).values())
        result: dict = {}
        run = threading.Thread(
            target=lambda: result.update(s=run_transfer(read_manifest(manifest), str(store), client, progress=False))
        )
        run.start()
        deadline = time.monotonic() + 120  # a safety net: a loaded machine is slow
        while _marked(store) < 10 and time.monotonic() < deadline:
            time.sleep(0.02)
        total = 2 * 80
        assert run.is_alive() and _marked(store) < total  # mid-run
        os.kill(pids[0], signal.SIGKILL)
        run.join(timeout=120)
        assert not run.is_alive()
        assert os.getpid() not in pids and pids[0] not in client.run(os.getpid).values()
    assert not result["s"].failures
    assert _marked(store) == total
    assert_equals_serial(store, manifest)


def test_an_interrupted_run_resumes_to_the_same_store(tmp_path):
    """Ctrl-C (SIGINT) to ``lieshape batch transfer`` mid-run, then the same command again: the rerun skips the
    blocks the first run completed and the store equals the serial run."""
    manifest = bar_job(tmp_path, n_poses=160, segments=(40, 6, 6), block=2, files=0)
    store = tmp_path / "out.zarr"
    cmd = [sys.executable, "-m", "lieshape.cli.main", "batch", "transfer", "--manifest", str(manifest)]
    cmd += ["-o", str(store), "--workers", "2"]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    first = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120  # a safety net: a loaded machine is slow
    while _marked(store) < 10 and time.monotonic() < deadline and first.poll() is None:
        time.sleep(0.02)
    first.send_signal(signal.SIGINT)
    out, err = first.communicate(timeout=60)
    assert first.returncode == 130, err
    done = _marked(store)
    assert 10 <= done < 160
    second = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
    assert second.returncode == 0, second.stderr
    assert f"({2 * done} already complete)" in second.stdout
    assert_equals_serial(store, manifest)


def test_a_killed_scheduler_leaves_no_false_mark_and_a_rerun_completes(tmp_path):
    """An external scheduler and worker (``dask scheduler`` / ``dask worker`` on loopback, the job pointed at it by
    --scheduler); the scheduler killed by PID mid-run: the command stops in one line, every block marked complete
    holds its data (digest and values), and a rerun on a fresh LocalCluster completes the store to the serial run."""
    from lieshape.batch.store import digest

    manifest = bar_job(tmp_path, n_poses=80, segments=(40, 6, 6), block=2, files=0)
    store = tmp_path / "out.zarr"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    quiet = {"env": env, "stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    spec = tmp_path / "scheduler.json"
    scheduler = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                                  "--port", "0", "--no-dashboard", "--scheduler-file", str(spec)], **quiet)  # fmt: skip
    worker = None
    try:
        deadline = time.monotonic() + 60  # a safety net: a loaded machine is slow
        while not spec.is_file() and time.monotonic() < deadline:
            time.sleep(0.05)
        address = json.loads(spec.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        worker = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1",
                                   "--no-nanny", "--no-dashboard", "--host", "127.0.0.1"], **quiet)  # fmt: skip
        cmd = [sys.executable, "-m", "lieshape.cli.main", "batch", "transfer", "--manifest", str(manifest)]
        job = subprocess.Popen([*cmd, "-o", str(store), "--scheduler", address], env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)  # fmt: skip
        while _marked(store) < 10 and time.monotonic() < deadline + 60 and job.poll() is None:
            time.sleep(0.02)
        scheduler.kill()
        _, err = job.communicate(timeout=60)
    finally:
        for p in (worker, scheduler):
            if p is not None:
                p.kill()
                p.wait(timeout=30)
    assert job.returncode == 2, err
    assert err.strip().splitlines()[-1].startswith("lieshape: error: lost the Dask scheduler"), err
    assert "Traceback" not in err, err
    want = serial(manifest)
    root = zarr.open_group(str(store), mode="r")
    marked = 0
    for name in want:
        V, complete = root[f"targets/{name}/vertices"][:], root[f"targets/{name}/complete"][:]
        for b in np.flatnonzero(complete.any(axis=1)):
            assert np.array_equal(digest(V[2 * b : 2 * b + 2], "float64"), complete[b])
            assert np.abs(V[2 * b : 2 * b + 2] - want[name][2 * b : 2 * b + 2]).max() <= 1e-12
            marked += 1
    assert 10 <= marked < 80
    assert root.attrs["runs"][-1]["outcome"].startswith("stopped: lost the Dask scheduler")
    with dask_client(None, 2, 1) as client:
        again = run_transfer(read_manifest(manifest), str(store), client, progress=False)
    assert again.skipped == 2 * marked and again.frames == 160 - 2 * marked
    assert_equals_serial(store, manifest)
    runs = zarr.open_group(str(store), mode="r").attrs["runs"]
    assert len(runs) == 2 and runs[-1]["outcome"] == "complete" and runs[-1]["skipped"] == 2 * marked


# ------------------------------------------------------------------------------------------- real meshes

SUMNER = data_dir() / "sumner"


@pytest.mark.data("sumner/horse-gallop")
def test_gallop_onto_a_registered_copy_equals_serial(client, tmp_path):
    """The shared horse gallop (OBJ files) onto a scaled, moved copy of the horse. (The camel through the shared
    markers costs 10-30 s of weights and matching per run: checked by hand, see the README.)"""
    rest = SUMNER / "horse-gallop/horse-gallop-rest.obj"
    V, F = read_mesh(rest)
    write_mesh(tmp_path / "copy.obj", 1.3 * V + np.array([0.5, 0.0, -1.0]), F)
    poses = sorted((SUMNER / "horse-gallop").glob("00*.obj"))[:6]
    data = {"method": "lie", "block": 4, "source": {"reference": str(rest), "poses": [str(p) for p in poses]}}
    data["targets"] = [{"name": "copy", "reference": "copy.obj"}]
    manifest = tmp_path / "job.json"
    manifest.write_text(json.dumps(data))
    run_transfer(read_manifest(manifest), str(tmp_path / "out.zarr"), client, progress=False)
    assert_equals_serial(tmp_path / "out.zarr", manifest)


# ------------------------------------------------------------------------------------------- interpolate


def interpolate_job(folder: Path, method="lie-winding") -> Path:
    """A bar twisted by 3 pi (a pair) and a sequence of three bends: every path at six t, one past the end."""
    V, F = shapes.bar(segments=(8, 2, 2))
    write_mesh(folder / "a.obj", V, F)
    write_mesh(folder / "b.obj", shapes.twist(V, 3 * np.pi), F)
    (folder / "seq").mkdir()
    for k, a in enumerate((0.0, 0.8, 1.6)):
        write_mesh(folder / "seq" / f"f{k}.obj", shapes.bend(V, a), F)
    data = {"method": method, "t": [0.0, 0.2, 0.5, 0.7, 1.0, 1.25], "block": 4}
    data["pairs"] = [{"name": "twist", "from": "a.obj", "to": "b.obj"}]
    data["sequences"] = [{"name": "bends", "meshes": "seq"}]
    (folder / "job.json").write_text(json.dumps(data))
    return folder / "job.json"


@pytest.mark.parametrize("method", ["lie-winding", "lie"])
def test_interpolate_equals_serial_calls(client, tmp_path, method):
    manifest = interpolate_job(tmp_path, method)
    store = tmp_path / "out.zarr"
    summary = run_interpolate(read_manifest(manifest, "interpolate"), str(store), client, progress=False)
    assert not summary.failures and summary.frames == 3 * 6
    root = zarr.open_group(str(store), mode="r")
    assert sorted(root["paths"].group_keys()) == ["bends-0000", "bends-0001", "twist"]
    assert_interpolation_equals_serial(store, manifest)


def assert_interpolation_equals_serial(store: Path, manifest: Path) -> None:
    from lieshape.meshes.methods import interpolation

    job = read_manifest(manifest, "interpolate")
    root = zarr.open_group(str(store), mode="r")
    for pair in job.pairs:
        V0, F = read_mesh(pair.start)
        path = interpolation(V0, read_mesh(pair.end)[0], F, job.method)
        want = np.stack([path(t) for t in job.t])
        got = root[f"paths/{pair.name}/vertices"]
        assert got.attrs["t"] == job.t and np.abs(got[:] - want).max() <= 1e-12


def test_interpolate_names_a_bad_pair_and_resumes(tmp_path, capsys):
    manifest = interpolate_job(tmp_path)
    V, F = shapes.bar(segments=(4, 1, 1))
    write_mesh(tmp_path / "seq" / "f2.obj", V, F)  # another connectivity: bends-0001 fails, the rest completes
    args = ["batch", "interpolate", "--manifest", str(manifest), "-o", str(tmp_path / "o.zarr"), "--workers", "1"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "lieshape: failed: paths/bends-0001: " in err and "connectivity differs" in err
    V, F = shapes.bar(segments=(8, 2, 2))
    write_mesh(tmp_path / "seq" / "f2.obj", shapes.bend(V, 1.6), F)  # repaired: the rerun computes only that path
    assert main(args) == 0
    assert "wrote 6 interpolated frames" in capsys.readouterr().out
    assert_interpolation_equals_serial(tmp_path / "o.zarr", manifest)


# ------------------------------------------------------------------------------------------- deform


def deform_job(folder: Path, method="lie", n=5) -> Path:
    """A bar with both ends as handles: the bottom fixed, the top turned by a growing angle, one file a pose."""
    V, F = shapes.bar(segments=(12, 3, 3))
    write_mesh(folder / "bar.obj", V, F)
    z = V[F].mean(axis=1)[:, 2]
    bottom, top = np.flatnonzero(z < 0.02).tolist(), np.flatnonzero(z > z.max() - 0.02).tolist()
    (folder / "poses").mkdir()
    for k in range(n):
        turn = {"faces": top, "rotate": {"axis": [0, 0, 1], "angle_deg": 30 * k}, "translate": [0.1 * k, 0, 0]}
        (folder / "poses" / f"p{k}.json").write_text(json.dumps({"handles": [{"faces": bottom, "fixed": True}, turn]}))
    data = {"method": method, "weights": "biharmonic", "mesh": "bar.obj", "handles": "poses/p*.json", "block": 2}
    (folder / "job.json").write_text(json.dumps(data))
    return folder / "job.json"


@pytest.mark.parametrize("method", ["lie", "lie-refined", "arap"])
def test_deform_equals_serial_calls(client, tmp_path, method):
    from lieshape.batch.run import Posed
    from lieshape.deform.handles import read_mesh_handles as _handles

    manifest = deform_job(tmp_path, method)
    summary = run_deform(read_manifest(manifest, "deform"), str(tmp_path / "o.zarr"), client, progress=False)
    assert not summary.failures and summary.frames == 5
    job = read_manifest(manifest, "deform")
    V, F = read_mesh(job.mesh)
    posed = Posed(method, job.weights, V, F, [h.elements for h in _handles(job.handles[0], V, F)])
    want = np.stack([posed([h.motion for h in _handles(p, V, F)]) for p in job.handles])
    got = zarr.open_group(str(tmp_path / "o.zarr"), mode="r")["poses/bar/vertices"][:]
    assert np.abs(got - want).max() <= 1e-12


def test_deform_names_a_bad_handles_file(tmp_path, capsys):
    manifest = deform_job(tmp_path, n=4)
    (tmp_path / "poses" / "p2.json").write_text(json.dumps({"handles": [{"faces": [0], "fixed": True}]}))
    args = ["batch", "deform", "--manifest", str(manifest), "-o", str(tmp_path / "o.zarr"), "--workers", "1"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "p2.json (in poses/bar): its handles' faces are not those of" in err
    got = zarr.open_group(str(tmp_path / "o.zarr"), mode="r")["poses/bar/vertices"][:]
    assert np.isnan(got[2]).all() and np.isfinite(got[[0, 1, 3]]).all()


def test_interpolate_spline_sequence_equals_the_serial_spline(client, tmp_path):
    from lieshape.meshes.spline import MeshSpline

    V, F = shapes.bar(segments=(8, 2, 2))
    (tmp_path / "seq").mkdir()
    angles = (0.0, 0.8, 1.2, 2.5)
    for k, a in enumerate(angles):
        write_mesh(tmp_path / "seq" / f"f{k}.obj", shapes.twist(V, a), F)
    times = [0.0, 1.0, 1.5, 4.0]
    data = {"t": [0.0, 0.1, 0.3, 0.7, 1.0, 1.1], "block": 4}
    data["sequences"] = [{"name": "keys", "meshes": "seq", "spline": True, "times": times}]
    (tmp_path / "job.json").write_text(json.dumps(data))
    job = read_manifest(tmp_path / "job.json", "interpolate")
    store = tmp_path / "out.zarr"
    summary = run_interpolate(job, str(store), client, progress=False)
    assert not summary.failures and summary.frames == 6
    got = zarr.open_group(str(store), mode="r")["paths/keys/vertices"]
    keys = [read_mesh(tmp_path / "seq" / f"f{k}.obj")[0] for k in range(len(angles))]
    spline = MeshSpline(keys, F, times)
    want = np.stack([spline(4.0 * t) for t in data["t"]])
    assert got.attrs["method"] == "lie-spline" and np.abs(got[:] - want).max() <= 1e-12
    bad = dict(data, method="linear")
    (tmp_path / "bad.json").write_text(json.dumps(bad))
    with pytest.raises(LieshapeError, match="lie-spline"):
        read_manifest(tmp_path / "bad.json", "interpolate")
