"""Every command's outputs: bad paths refused before any work (one line, exit 2, nothing written), all outputs of a
command written together or none (errors, OSError, signals), SIGTERM and SIGINT on a real process."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from lieshape import shapes
from lieshape.cli.main import main
from lieshape.io.meshes import write_mesh

MISSING = "{d}/missing.obj"  # inputs that do not exist: an output error first shows the outputs are checked first
OK_DIR = "{d}/fresh_out"

# (command, argv with {out} for the output under test, kind: file / folder, a good suffix for a file)
COMMANDS = [
    ("affine interpolate -o", ["affine", "interpolate", "{d}/m.npy", "--t", "0.5", "-o", "{out}"], "file", ".npy"),
    ("affine tets -o", ["affine", "tets", "{d}/p.npy", "{d}/q.npy", "--t", "0.5", "-o", "{out}"], "file", ".json"),
    ("affine spline -o", ["affine", "spline", "{d}/k.npy", "--samples", "3", "-o", "{out}"], "file", ".npy"),
    ("affine compare -o", ["affine", "compare", "-o", "{out}"], "folder", None),
    ("interpolate -o", ["interpolate", MISSING, MISSING, "--t", "0.5", "-o", "{out}"], "folder", None),
    ("interpolate --glb", ["interpolate", MISSING, MISSING, "--t", "0.5", "-o", OK_DIR, "--glb", "{out}"], "file",
     ".glb"),
    ("interpolate --usd", ["interpolate", MISSING, MISSING, "--t", "0.5", "-o", OK_DIR, "--usd", "{out}"], "file",
     ".usda"),
    ("morph -o", ["morph", MISSING, MISSING, "--weights", "1", "-o", "{out}"], "folder", None),
    ("morph --preview", ["morph", MISSING, MISSING, "--weights", "1", "-o", OK_DIR, "--preview", "{out}"], "file",
     ".png"),
    ("deform -o", ["deform", MISSING, "--handles", "{d}/h.json", "-o", "{out}"], "file", ".obj"),
    ("deform --frames -o", ["deform", MISSING, "--handles", "{d}/h.json", "--frames", "2", "-o", "{out}"], "folder",
     None),
    ("deform --glb", ["deform", MISSING, "--handles", "{d}/h.json", "-o", "{d}/o.obj", "--glb", "{out}"], "file",
     ".glb"),
    ("deform --weights-cache", ["deform", MISSING, "--handles", "{d}/h.json", "-o", "{d}/o.obj", "--weights-cache",
                                "{out}"], "folder", None),
    ("transfer -o", ["transfer", "--source-ref", MISSING, "--source", MISSING, "--target-ref", MISSING, "-o",
                     "{out}"], "folder", None),
    ("transfer --weights-cache", ["transfer", "--source-ref", MISSING, "--source", MISSING, "--target-ref",
                                  MISSING, "-o", OK_DIR, "--weights-cache", "{out}"], "folder", None),
    ("transfer --usd", ["transfer", "--source-ref", MISSING, "--source", MISSING, "--target-ref", MISSING, "-o",
                        OK_DIR, "--usd", "{out}"], "file", ".usd"),
    ("render -o", ["render", MISSING, "-o", "{out}"], "file", ".png"),
    ("compare -o", ["compare", "deform", "--quick", "-o", "{out}"], "folder", None),
    ("batch -o", ["batch", "transfer", "--manifest", "{d}/job.json", "-o", "{out}"], "folder", None),
]  # fmt: skip

# (bad kind, the output path for a file output, for a folder output, words of the message)
BAD = {
    "a folder where a file is meant": ("{d}/folder{suffix}", None, "this is a folder"),
    "a file where a folder is meant": (None, "{d}/file.txt", "this is a file"),
    "under a regular file": ("{d}/file.txt/x{suffix}", "{d}/file.txt/out", "is not a folder"),
    "deeper under a regular file": ("{d}/file.txt/a/b/x{suffix}", "{d}/file.txt/a/out", "is not a folder"),
    "a wrong suffix": ("{d}/x.wrong", None, ""),
}


def _cases():
    for command, argv, kind, suffix in COMMANDS:
        for bad, (as_file, as_folder, words) in BAD.items():
            out = as_file if kind == "file" else as_folder
            if out is not None:
                yield pytest.param(argv, out.format(d="{d}", suffix=suffix or ""), words, id=f"{command}: {bad}")


def _tree(root: Path) -> dict[str, bytes | None]:
    return {str(p.relative_to(root)): (None if p.is_dir() else p.read_bytes()) for p in sorted(root.rglob("*"))}


@pytest.fixture
def places(tmp_path):
    (tmp_path / "file.txt").write_text("a regular file")
    for suffix in (".npy", ".json", ".glb", ".usda", ".usd", ".png", ".obj"):
        (tmp_path / f"folder{suffix}").mkdir()
    return tmp_path


@pytest.mark.parametrize(("argv", "out", "words"), list(_cases()))
def test_a_bad_output_path_is_one_line_before_any_work(places, capsys, argv, out, words):
    d = places
    before = _tree(d)
    out = out.format(d=d)
    assert main([a.format(d=d, out=out) for a in argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"lieshape: error: {out}: ") and err.count("\n") == 1, err
    assert words in err
    assert _tree(d) == before  # nothing written, no folder made


@pytest.mark.parametrize(("argv", "kind", "suffix"), [pytest.param(a, k, s, id=c) for c, a, k, s in COMMANDS])
def test_an_output_in_a_folder_that_is_not_writable(places, capsys, monkeypatch, argv, kind, suffix):
    d = places
    (d / "locked").mkdir()
    (d / "locked").chmod(0o555)
    if os.geteuid() == 0:  # root may write anywhere: the folder says it is not writable
        from lieshape.io import staging

        real = staging.os.access
        monkeypatch.setattr(staging.os, "access", lambda p, mode: Path(p) != d / "locked" and real(p, mode))
    out = str(d / "locked" / f"x{suffix or ''}")
    try:
        assert main([a.format(d=d, out=out) for a in argv]) == 2
    finally:
        (d / "locked").chmod(0o755)
    err = capsys.readouterr().err
    assert err.startswith(f"lieshape: error: {out}: ") and "not writable" in err and err.count("\n") == 1


def test_two_outputs_on_one_path_or_a_file_inside_the_replaced_folder(places, capsys):
    d = places
    base = ["interpolate", str(d / "missing.obj"), str(d / "missing.obj"), "--t", "0.5", "-o", str(d / "seq")]
    assert main(base + ["--glb", str(d / "seq" / "x.glb")]) == 2
    assert "which -o replaces as a whole" in capsys.readouterr().err
    assert main(base + ["--preview", str(d / "p.png"), "--glb", str(d / "p.png")]) == 2
    assert "must end in .glb" in capsys.readouterr().err
    args = ["deform", str(d / "m.obj"), "--handles", "h.json", "-o", str(d / "o.glb"), "--glb", str(d / "o.glb")]
    assert main(args) == 2
    assert "given to both -o and --glb" in capsys.readouterr().err


# ------------------------------------------------------------------------------------------- real runs


@pytest.fixture
def bar(tmp_path):
    """A small bar, its twist, and handles turning one end: inputs of deform / interpolate / transfer."""
    V, F = shapes.bar(segments=(8, 2, 2))
    write_mesh(tmp_path / "a.obj", V, F)
    write_mesh(tmp_path / "b.obj", shapes.twist(V, np.pi / 2), F)
    z = V[F].mean(axis=1)[:, 2]
    handles = {"handles": [{"faces": np.flatnonzero(z < z.min() + 0.3).tolist(), "fixed": True},
                           {"faces": np.flatnonzero(z > z.max() - 0.3).tolist(),
                            "rotate": {"axis": [0, 0, 1], "angle_deg": 90}}]}  # fmt: skip
    (tmp_path / "h.json").write_text(json.dumps(handles))
    return tmp_path


def _no_space(path):
    def fail(*args, **kwargs):
        raise OSError(28, "No space left on device", str(path))

    return fail


def test_deform_a_failing_glb_leaves_no_mesh(bar, capsys, monkeypatch):
    """``deform -o o.obj --glb x.glb`` with the disk full while the glTF is written: o.obj is not written (and an
    o.obj there already is kept), one line names the file, exit 2."""
    d = bar
    (d / "o.obj").write_text("old result")
    before = _tree(d)
    from lieshape.io import gltf

    monkeypatch.setattr(gltf, "write_glb", _no_space(d / "x.glb"))
    args = ["deform", str(d / "a.obj"), "--handles", str(d / "h.json"), "--weights", "biharmonic"]
    assert main(args + ["-o", str(d / "o.obj"), "--glb", str(d / "x.glb"), "--up", "+z"]) == 2
    assert capsys.readouterr().err == f"lieshape: error: {d / 'x.glb'}: no space left on device\n"
    assert _tree(d) == before


def test_interpolate_a_failing_usd_leaves_the_old_folder_and_no_glb(bar, capsys, monkeypatch):
    d = bar
    base = ["interpolate", str(d / "a.obj"), str(d / "b.obj"), "--up", "+z", "-o", str(d / "seq")]
    assert main(base + ["--frames", "8"]) == 0
    capsys.readouterr()
    before = _tree(d)
    from lieshape.io import usd

    monkeypatch.setattr(usd, "write_usd", _no_space(d / "x.usda"))
    assert main(base + ["--frames", "3", "--glb", str(d / "x.glb"), "--usd", str(d / "x.usda")]) == 2
    assert capsys.readouterr().err == f"lieshape: error: {d / 'x.usda'}: no space left on device\n"
    assert _tree(d) == before  # 8 old frames, no x.glb, nothing hidden


def test_an_oserror_in_a_writer_is_one_line(bar, capsys, monkeypatch):
    d = bar
    from lieshape.io import meshes

    monkeypatch.setattr(meshes, "_write_obj", lambda tmp, *a: (_ for _ in ()).throw(PermissionError(13, "Permission "
                        "denied", tmp)))  # fmt: skip
    before = _tree(d)
    assert main(["interpolate", str(d / "a.obj"), str(d / "b.obj"), "--t", "0.5", "-o", str(d / "seq")]) == 2
    err = capsys.readouterr().err  # the frame's name in the output folder, not its staging name
    assert err == f"lieshape: error: {d / 'seq' / 'frame_0000.obj'}: permission denied\n"
    assert _tree(d) == before


def test_deform_frames_rewrite_and_all_outputs_together(bar, capsys):
    d = bar
    base = ["deform", str(d / "a.obj"), "--handles", str(d / "h.json"), "--weights", "biharmonic", "--up", "+z"]
    assert main(base + ["--frames", "8", "-o", str(d / "seq")]) == 0
    assert main(base + ["--frames", "3", "-o", str(d / "seq"), "--glb", str(d / "x.glb")]) == 0
    assert sorted(p.name for p in (d / "seq").iterdir()) == [f"frame_000{i}.obj" for i in range(3)] + ["frames.json"]
    assert (d / "x.glb").is_file()
    assert not [p for p in d.iterdir() if p.name.startswith(".")]


def test_transfer_frames_are_named_after_their_source_poses(bar):
    d = bar
    (d / "poses").mkdir()
    V, F = shapes.bar(segments=(8, 2, 2))
    for name in ("walk-01", "walk-02", "walk-10"):
        write_mesh(d / "poses" / f"{name}.obj", shapes.bend(V, 0.1 * int(name[-2:])), F)
    args = ["transfer", "--source-ref", str(d / "a.obj"), "--source", str(d / "poses"), "--target-ref"]
    assert main(args + [str(d / "a.obj"), "-o", str(d / "out")]) == 0
    listing = json.loads((d / "out" / "frames.json").read_text())["frames"]
    assert [e["file"] for e in listing] == ["walk-01.obj", "walk-02.obj", "walk-10.obj"]
    assert [Path(e["source"]).name for e in listing] == ["walk-01.obj", "walk-02.obj", "walk-10.obj"]


def _old_sequence(d, capsys):
    base = ["interpolate", str(d / "a.obj"), str(d / "b.obj"), "--up", "+z", "-o", str(d / "seq")]
    assert main(base + ["--frames", "8"]) == 0
    capsys.readouterr()
    return base, _tree(d)


def test_a_failed_rename_in_the_commit_leaves_the_old_outputs(bar, capsys, monkeypatch):
    """The new frames folder is swapped in, then the rename of the --glb fails: the new folder is taken back and
    the old one put back, one line, exit 2; and the same when the folder's own rename fails."""
    d = bar
    base, before = _old_sequence(d, capsys)
    from lieshape.io import staging

    real_replace, real_rename = os.replace, os.rename

    def replace(src, dst):
        if Path(dst) == d / "x.glb":
            raise OSError(5, "Input/output error", str(dst))
        return real_replace(src, dst)

    monkeypatch.setattr(staging.os, "replace", replace)
    assert main(base + ["--frames", "3", "--glb", str(d / "x.glb")]) == 2
    assert capsys.readouterr().err == f"lieshape: error: {d / 'x.glb'}: input/output error\n"
    assert _tree(d) == before

    def rename(src, dst):
        if Path(dst) == d / "seq" and ".old." not in Path(src).name:
            raise OSError(5, "Input/output error", str(dst))
        return real_rename(src, dst)

    monkeypatch.setattr(staging.os, "rename", rename)
    assert main(base + ["--frames", "3", "--glb", str(d / "x.glb")]) == 2
    assert capsys.readouterr().err == f"lieshape: error: {d / 'seq'}: input/output error\n"
    assert _tree(d) == before


def test_a_signal_in_the_commit_leaves_the_new_outputs_complete(bar, capsys, monkeypatch):
    """SIGTERM while the outputs are renamed into place: the renames finish, then the signal ends the command."""
    d = bar
    base, _ = _old_sequence(d, capsys)
    from lieshape.io import staging

    real, sent = os.rename, []

    def rename(src, dst):
        if not sent:
            sent.append(dst)
            os.kill(os.getpid(), signal.SIGTERM)
        return real(src, dst)

    monkeypatch.setattr(staging.os, "rename", rename)
    assert main(base + ["--frames", "3", "--glb", str(d / "x.glb")]) == 143
    assert sent and capsys.readouterr().err.endswith("lieshape: terminated\n")
    listing = json.loads((d / "seq" / "frames.json").read_text())["frames"]
    assert sorted(p.name for p in (d / "seq").iterdir()) == [e["file"] for e in listing] + ["frames.json"]
    assert len(listing) == 3 and (d / "x.glb").is_file()
    assert not [p for p in d.iterdir() if p.name.startswith(".")]


# ------------------------------------------------------------------------------------------- signals


@pytest.mark.parametrize(
    ("sig", "code", "line"), [(signal.SIGTERM, 143, "terminated"), (signal.SIGINT, 130, "interrupted")]
)
def test_a_signal_mid_run_leaves_the_old_folder_and_nothing_hidden(bar, sig, code, line):
    """A real process: ``interpolate --frames 4000`` over a folder of 8 frames, the signal sent once it is writing
    frames (its staging folder exists): one line, the exit code, the old 8 frames intact, no staging name left."""
    d = bar
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[2] / "src")}
    base = [sys.executable, "-m", "lieshape.cli.main", "interpolate", str(d / "a.obj"), str(d / "b.obj"),
            "--method", "linear", "-o", str(d / "seq")]  # fmt: skip
    subprocess.run(base + ["--frames", "8"], env=env, check=True, capture_output=True)
    before = _tree(d)
    proc = subprocess.Popen(base + ["--frames", "4000"], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while not any(p.name.startswith(".seq.") and any(p.iterdir()) for p in d.iterdir() if p.is_dir()):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline
        time.sleep(0.005)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == code, err
    assert err.decode().splitlines()[-1] == f"lieshape: {line}"
    assert "Traceback" not in err.decode()
    assert _tree(d) == before
