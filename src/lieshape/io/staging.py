"""Output transactions: all outputs of one command are written, or none is.

Every writer of the package ends in :func:`place` (``io.arrays.atomic_write`` calls it) after writing its file
under a temporary name beside the target. Outside a transaction ``place`` renames the file into place at once.
Inside one (``with transaction(): ...``, opened by the command line around each command) it only records the
pair, and the transaction puts every recorded output in place at the end (:meth:`Transaction.commit`), or, when
anything fails or a signal arrives before that, removes them all and leaves the targets as they were
(:meth:`Transaction.rollback`). A folder that is replaced as a whole (a sequence of frames) is made complete in a
staging folder beside it (:meth:`Transaction.folder`; files written inside it go there at once) and swapped in by
the commit: the old folder moved aside, the new one renamed in, the old one removed.

The rename phase is all or nothing: a target that exists is first moved aside (files: hard-linked aside, so a file
is never missing), and a failed rename undoes the ones before it. SIGINT and SIGTERM are held back during the
commit and the rollback and taken after them, so a signal leaves either the old outputs or the new ones, complete.
Staging names are hidden (``.NAME.XXXX``) and removed by the rollback.

:func:`check_file` and :func:`check_folder` refuse an output path before any work: a folder where a file is meant
or the reverse, a parent that is a file or not writable, a wrong suffix.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import tempfile
import threading
from collections.abc import Iterator, Sequence
from contextvars import ContextVar
from pathlib import Path

from ..errors import LieshapeError

__all__ = ["Transaction", "check_file", "check_folder", "make_folder", "place", "scratch", "transaction"]

_ACTIVE: ContextVar[Transaction | None] = ContextVar("lieshape_output_transaction", default=None)


def _inside(path: Path, folder: Path) -> bool:
    return path == folder or folder in path.parents


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        with contextlib.suppress(FileNotFoundError):
            path.unlink()


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """Hold SIGINT and SIGTERM back while the block runs: they are recorded and raised again after it, for the
    handlers that were there (main thread only, where Python runs signal handlers)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    held: list[int] = []

    def hold(signum: int, frame: object) -> None:
        if signum not in held:
            held.append(signum)

    old = {s: signal.signal(s, hold) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, handler in old.items():
            signal.signal(s, signal.SIG_DFL if handler is None else handler)
        for signum in held:
            signal.raise_signal(signum)


class Transaction:
    """The outputs of one command: staged files and folders, put in place together by :meth:`commit`."""

    def __init__(self) -> None:
        self.staged: list[tuple[Path, Path]] = []  # (staged, target), in the order they were written
        self.staging: list[Path] = []  # staging folders: what is written inside one is placed at once
        self.made: list[Path] = []  # folders made for the outputs, removed again by a rollback

    def add(self, staged: Path, target: Path) -> None:
        """Record ``staged`` to become ``target`` at the commit (a later write of the same target wins)."""
        for old, tgt in list(self.staged):
            if tgt == target:
                self.staged.remove((old, tgt))
                _remove(old)
        self.staged.append((staged, target))

    def folder(self, target: Path) -> Path:
        """A new, empty staging folder beside ``target`` that replaces ``target`` as a whole at the commit (a link
        to a folder: the folder it links to)."""
        target = Path(target)
        if target.is_symlink() and target.is_dir():
            target = target.resolve()
        make_folder(target.parent)
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=target.parent))
        self.staging.append(tmp)
        self.add(tmp, target)
        return tmp

    def in_staging(self, path: Path) -> bool:
        return any(_inside(path, d) for d in self.staging)

    def public_name(self, path: Path) -> Path:
        """``path`` with a staging folder in it replaced by the folder it becomes (for messages)."""
        for staged, target in self.staged:
            if staged in self.staging and _inside(path, staged):
                return target / path.relative_to(staged)
        return path

    def commit(self) -> None:
        """Rename every staged output onto its target; on any failure undo the renames done and re-raise."""
        with signals_held():
            done: list[tuple[Path, Path, Path | None]] = []
            try:
                for staged, target in self.staged:
                    done.append((staged, target, _swap(staged, target)))
            except BaseException:
                for staged, target, aside in reversed(done):
                    with contextlib.suppress(OSError):
                        os.rename(target, staged)  # the new output back to its staging name (removed next)
                        if aside is not None:
                            os.rename(aside, target)
                raise
            self.staged, self.staging, self.made = [], [], []
            for _, _, aside in done:
                if aside is not None:
                    with contextlib.suppress(OSError):  # the new outputs are in place: the old copy is garbage
                        _remove(aside)

    def rollback(self) -> None:
        """Remove every staged output and the folders made for them; the targets stay as they were."""
        with signals_held():
            for staged, _ in self.staged:
                _remove(staged)
            for d in self.staging:
                _remove(d)
            for d in reversed(self.made):
                with contextlib.suppress(OSError):
                    d.rmdir()  # only when empty
            self.staged, self.staging, self.made = [], [], []


def _swap(staged: Path, target: Path) -> Path | None:
    """Put ``staged`` at ``target``; returns where the old target was moved (None: there was none)."""
    aside = None
    if target.is_dir() and not target.is_symlink():
        aside = Path(tempfile.mkdtemp(prefix=f".{target.name}.old.", dir=target.parent))
        os.rmdir(aside)
        os.rename(target, aside)
        try:
            os.rename(staged, target)
        except BaseException:
            os.rename(aside, target)
            raise
        return aside
    linked = False
    if target.exists() or target.is_symlink():
        fd, name = tempfile.mkstemp(prefix=f".{target.name}.old.", dir=target.parent)
        os.close(fd)
        aside = Path(name)
        try:
            os.unlink(aside)
            os.link(target, aside, follow_symlinks=False)  # the old file stays at target until it is replaced
            linked = True
        except OSError:
            aside.unlink(missing_ok=True)
            os.replace(target, aside)
    try:
        os.replace(staged, target)
    except BaseException:
        if linked:
            aside.unlink()  # type: ignore[union-attr]  # target was not touched
        elif aside is not None:
            os.replace(aside, target)
        raise
    return aside


@contextlib.contextmanager
def transaction() -> Iterator[Transaction]:
    """All outputs written in the block are put in place at its end, or none when it raises (signals included).
    Nested: the inner block joins the outer transaction."""
    outer = _ACTIVE.get()
    if outer is not None:
        yield outer
        return
    tx = Transaction()
    token = _ACTIVE.set(tx)
    try:
        yield tx
    except BaseException:
        _ACTIVE.reset(token)
        tx.rollback()
        raise
    _ACTIVE.reset(token)
    try:
        tx.commit()
    except BaseException:
        tx.rollback()
        raise


def place(tmp: str | os.PathLike[str], target: str | os.PathLike[str]) -> None:
    """Rename the finished file ``tmp`` onto ``target`` now, or at the commit of the transaction in progress."""
    tx, target = _ACTIVE.get(), Path(target)
    if tx is None or tx.in_staging(target):
        os.replace(tmp, target)
    else:
        tx.add(Path(tmp), target)


@contextlib.contextmanager
def scratch(prefix: str = ".lieshape.") -> Iterator[Path]:
    """A temporary folder for intermediate files that are read back at once (written there without waiting for
    the transaction's commit), removed at the end of the block."""
    with tempfile.TemporaryDirectory(prefix=prefix) as tmp:
        tx = _ACTIVE.get()
        if tx is not None:
            tx.staging.append(Path(tmp))
        try:
            yield Path(tmp)
        finally:
            if tx is not None and Path(tmp) in tx.staging:
                tx.staging.remove(Path(tmp))


def public_name(path: str | os.PathLike[str]) -> Path:
    """The name ``path`` will have once the transaction in progress is committed (for messages)."""
    tx = _ACTIVE.get()
    return Path(path) if tx is None else tx.public_name(Path(path))


def make_folder(path: str | os.PathLike[str]) -> Path:
    """``mkdir -p path``; the folders it makes are removed again when the transaction in progress rolls back."""
    p = Path(path)
    missing = []
    q = p
    while not q.exists() and q != q.parent:
        missing.append(q)
        q = q.parent
    p.mkdir(parents=True, exist_ok=True)
    tx = _ACTIVE.get()
    if tx is not None and not tx.in_staging(p):
        tx.made.extend(reversed(missing))
    return p


# --------------------------------------------------------------------------------------------------- checks


def _check_parent(p: Path, noun: str) -> None:
    parent = p.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise LieshapeError(f"{p}: cannot write the {noun}: {parent} is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise LieshapeError(f"{p}: cannot write the {noun}: {parent} is not writable")


def check_file(path: str | os.PathLike[str], option: str, noun: str, suffixes: Sequence[str] | None = None) -> Path:
    """``path`` as a Path when a file can be written there: the suffix one of ``suffixes`` (when given), not a
    folder, in a folder that exists or can be made, writable; else one LieshapeError naming the path, e.g.
    ``out: --glb needs a file name, this is a folder``."""
    p = Path(path)
    if p.is_dir():
        raise LieshapeError(f"{p}: {option} needs a file name, this is a folder")
    if suffixes is not None and p.suffix.lower() not in suffixes:
        raise LieshapeError(f"{p}: {option} writes a {noun}: the file name must end in {', '.join(suffixes)}")
    _check_parent(p, noun)
    if p.exists() and not os.access(p, os.W_OK):
        raise LieshapeError(f"{p}: cannot write the {noun}: permission denied")
    return p


def check_folder(path: str | os.PathLike[str], option: str, noun: str, *, replaced: bool = True) -> Path:
    """``path`` as a Path when a folder can be written there: not a file, in a folder that exists or can be made,
    writable (``replaced``: the folder is replaced as a whole, so its parent must be writable; else files are
    written into it, so it must be); else one LieshapeError naming the path."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise LieshapeError(f"{p}: {option} needs a folder, this is a file")
    _check_parent(p, noun)
    if p.is_dir() and not replaced and not os.access(p, os.W_OK | os.X_OK):
        raise LieshapeError(f"{p}: cannot write the {noun}: permission denied")
    return p
