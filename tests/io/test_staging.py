"""Output transactions: all outputs or none, old-or-new-complete through the rename phase, signals held there."""

from __future__ import annotations

import os
import signal
from pathlib import Path

import pytest

from lieshape.errors import LieshapeError
from lieshape.io import staging
from lieshape.io.arrays import atomic_write, save_array
from lieshape.io.staging import check_file, check_folder, make_folder, transaction


def _write(path, text: str) -> None:
    atomic_write(path, lambda tmp: Path(tmp).write_text(text))


def _tree(root: Path) -> dict[str, str | None]:
    """Every path under root (hidden ones too) with its text (None for folders)."""
    return {str(p.relative_to(root)): (None if p.is_dir() else p.read_text()) for p in sorted(root.rglob("*"))}


def _old_outputs(tmp_path: Path) -> dict[str, str | None]:
    (tmp_path / "seq").mkdir()
    for i in range(3):
        (tmp_path / "seq" / f"frame_{i:04d}.obj").write_text(f"old {i}")
    (tmp_path / "seq" / "frames.json").write_text("old listing")
    (tmp_path / "a.txt").write_text("old a")
    return _tree(tmp_path)


def _new_outputs(tmp_path: Path) -> None:
    """Inside a transaction: a.txt, b.txt (new), and seq replaced by a folder of one frame."""
    _write(tmp_path / "a.txt", "new a")
    _write(tmp_path / "b.txt", "new b")
    tx = staging._ACTIVE.get()
    assert tx is not None
    d = tx.folder(tmp_path / "seq")
    _write(d / "frame_0000.obj", "new 0")  # inside the staging folder: there at once
    assert (d / "frame_0000.obj").read_text() == "new 0"
    _write(d / "frames.json", "new listing")


NEW = {"a.txt": "new a", "b.txt": "new b", "seq": None, "seq/frame_0000.obj": "new 0", "seq/frames.json": "new listing"}


def test_outputs_appear_only_at_the_end_and_together(tmp_path):
    old = _old_outputs(tmp_path)
    with transaction():
        _new_outputs(tmp_path)
        visible = {k: v for k, v in _tree(tmp_path).items() if not k.startswith(".")}
        assert visible == old  # nothing in place before the commit
    assert _tree(tmp_path) == NEW  # all in place, no staging name left


def test_an_error_leaves_every_target_as_it_was(tmp_path):
    old = _old_outputs(tmp_path)
    with pytest.raises(RuntimeError), transaction():
        _new_outputs(tmp_path)
        make_folder(tmp_path / "made" / "deeper")
        _write(tmp_path / "made" / "deeper" / "c.txt", "c")
        raise RuntimeError("late failure")
    assert _tree(tmp_path) == old  # and the folders made for outputs are gone


@pytest.mark.parametrize("fail_at", [0, 1, 2])
def test_a_failed_rename_undoes_the_renames_before_it(tmp_path, monkeypatch, fail_at):
    """Each rename of the commit in turn fails: every target is as it was, and nothing hidden is left."""
    old = _old_outputs(tmp_path)
    calls = []
    real_replace, real_rename = os.replace, os.rename

    def failing(real):
        def f(src, dst, *a, **k):
            if not str(dst).startswith(f"{tmp_path}{os.sep}."):  # a rename onto a target
                calls.append(dst)
                if len(calls) == fail_at + 1:
                    raise OSError(28, "No space left on device", str(dst))
            return real(src, dst, *a, **k)

        return f

    with pytest.raises(OSError):
        with transaction() as tx:
            _new_outputs(tmp_path)
            monkeypatch.setattr(staging.os, "replace", failing(real_replace))
            monkeypatch.setattr(staging.os, "rename", failing(real_rename))
            assert len(tx.staged) == 3
    monkeypatch.undo()
    assert len(calls) > fail_at
    assert _tree(tmp_path) == old


def test_a_signal_in_the_rename_phase_is_taken_after_it(tmp_path, monkeypatch):
    """SIGTERM sent while the outputs are renamed into place: the renames finish (the new outputs complete), then
    the signal's handler runs."""
    _old_outputs(tmp_path)

    class Stop(Exception):
        pass

    def handler(signum, frame):
        raise Stop()

    previous = signal.signal(signal.SIGTERM, handler)
    real = os.rename
    sent = []

    def rename(src, dst):
        if not sent:
            sent.append(dst)
            os.kill(os.getpid(), signal.SIGTERM)  # pending: held back until the commit is done
        return real(src, dst)

    try:
        with pytest.raises(Stop), transaction():
            _new_outputs(tmp_path)
            monkeypatch.setattr(staging.os, "rename", rename)
    finally:
        signal.signal(signal.SIGTERM, previous)
    assert sent  # the signal did arrive inside the rename phase
    assert _tree(tmp_path) == NEW


def test_outside_a_transaction_files_are_placed_at_once(tmp_path):
    save_array(tmp_path / "x.json", [1.0, 2.0])
    assert (tmp_path / "x.json").read_text() == "[1.0, 2.0]"
    assert _tree(tmp_path) == {"x.json": "[1.0, 2.0]"}


def test_a_later_write_of_the_same_target_wins(tmp_path):
    with transaction():
        _write(tmp_path / "a.txt", "first")
        _write(tmp_path / "a.txt", "second")
    assert _tree(tmp_path) == {"a.txt": "second"}


def test_nested_transactions_join_the_outer_one(tmp_path):
    with pytest.raises(RuntimeError), transaction():
        with transaction():
            _write(tmp_path / "a.txt", "inner")
        assert not (tmp_path / "a.txt").exists()
        raise RuntimeError
    assert _tree(tmp_path) == {}


def test_scratch_files_are_there_at_once_and_removed(tmp_path):
    with transaction():
        with staging.scratch() as tmp:
            _write(tmp / "shot.txt", "x")
            assert (tmp / "shot.txt").read_text() == "x"
        assert not tmp.exists()


@pytest.fixture
def places(tmp_path):
    (tmp_path / "file.txt").write_text("a file")
    (tmp_path / "dir.usda").mkdir()
    return tmp_path


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("dir.usda", "--usd needs a file name, this is a folder"),
        ("file.txt/x.usda", "file.txt is not a folder"),
        ("file.txt/deeper/x.usda", "file.txt is not a folder"),
        ("x.abc", "the file name must end in .usda"),
    ],
)
def test_check_file_refuses(places, name, message):
    with pytest.raises(LieshapeError, match=message) as info:
        check_file(places / name, "--usd", "USD stage", (".usda",))
    assert str(info.value).startswith(str(places / name))


@pytest.mark.parametrize(
    ("name", "message"),
    [("file.txt", "-o needs a folder, this is a file"), ("file.txt/out", "file.txt is not a folder")],
)
def test_check_folder_refuses(places, name, message):
    with pytest.raises(LieshapeError, match=message) as info:
        check_folder(places / name, "-o", "frames folder")
    assert str(info.value).startswith(str(places / name))


def test_checks_refuse_a_folder_that_is_not_writable(places, monkeypatch):
    locked = places / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    if os.geteuid() == 0:  # root may write anywhere: the folder says it is not writable
        real = staging.os.access
        monkeypatch.setattr(staging.os, "access", lambda p, mode: Path(p) != locked and real(p, mode))
    try:
        with pytest.raises(LieshapeError, match="not writable"):
            check_file(locked / "x.glb", "--glb", "glTF binary")
        with pytest.raises(LieshapeError, match="not writable"):
            check_folder(locked / "out", "-o", "frames folder")
        with pytest.raises(LieshapeError, match="permission denied"):
            check_folder(locked, "--weights-cache", "weights cache", replaced=False)
    finally:
        locked.chmod(0o755)


def test_checks_accept_new_and_existing_paths(places):
    assert check_file(places / "new" / "deeper" / "x.usda", "--usd", "USD stage", (".usda",))
    assert check_folder(places / "dir.usda", "-o", "frames folder")
    assert check_folder(places / "new" / "out", "-o", "frames folder")
