"""One progress API for long work: named stages, and counted loops with a rate and an ETA.

The library never prints progress: it calls :func:`stage` when a long step starts ("marker weights", "matching
faces"), wraps its loops in :func:`progress` (or :func:`counter` when the count is updated by hand), and
:func:`status` for iterations of unknown number. All of these go to the reporter installed by :func:`reporting`
(a context manager, per thread / task: a context variable), and do nothing when none is. The command line installs
:class:`TqdmReporter` (tqdm bars on stderr) when stderr is a terminal, ``--progress always`` or
``LIESHAPE_PROGRESS=always`` ask for it, and not with ``--quiet`` / ``--progress never``. A library user passes
any object with the methods of :class:`Reporter` (e.g. one that updates a busy indicator)::

    with reporting(TqdmReporter()):
        Deformer(V, F, handles)          # "handle weights (bbw, 2 handles)", "factorising", ...
"""

from __future__ import annotations

import os
import sys
import threading
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from typing import IO, TypeVar

T = TypeVar("T")

MODES = ("auto", "always", "never")
ENV = "LIESHAPE_PROGRESS"  # auto | always | never, when --progress / --quiet are not given


class Reporter:
    """Receives progress; this base class ignores it. ``stage(name)``: a long step starts (the previous one ends);
    ``counter(total, desc, unit)``: a context yielding ``update(n)`` for ``total`` counted items (None: unknown);
    ``note(text)``: a line for the user (a warning) that must not break a bar; ``close()``: the work is over."""

    def stage(self, name: str) -> None:
        """A long step named ``name`` starts."""

    def note(self, text: str) -> None:
        """Say ``text`` (one line) on stderr."""
        print(text, file=sys.stderr)

    @contextmanager
    def counter(self, total: int | None, desc: str, unit: str) -> Iterator[Callable[..., None]]:
        """Yield ``update(n=1, text="")`` for counted items."""
        yield lambda n=1, text="": None

    def close(self) -> None:
        """The work is over: end the last stage."""


class TqdmReporter(Reporter):
    """Stages as lines ``name: elapsed`` (kept, the running one refreshed every second) and counters as tqdm bars
    with rate and ETA, on ``file`` (default stderr)."""

    def __init__(self, file: IO[str] | None = None):
        from tqdm import tqdm

        self._tqdm, self.file = tqdm, file if file is not None else sys.stderr
        self._bar = None
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._ticker: threading.Thread | None = None

    def stage(self, name: str) -> None:
        with self._lock:
            self._end_stage()
            bar = self._tqdm(total=None, desc=name, bar_format="{desc}: {elapsed}", file=self.file, leave=True)
            bar.refresh()
            self._bar = bar
        if self._ticker is None:
            self._ticker = threading.Thread(target=self._tick, name="lieshape-progress", daemon=True)
            self._ticker.start()

    def note(self, text: str) -> None:
        with self._lock:
            self._tqdm.write(text, file=self.file)

    def _tick(self) -> None:
        while not self._stop.wait(1.0):
            with self._lock:
                if self._bar is not None:
                    self._bar.refresh()

    def _end_stage(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    @contextmanager
    def counter(self, total: int | None, desc: str, unit: str) -> Iterator[Callable[..., None]]:
        with self._lock:
            self._end_stage()
        bar = self._tqdm(total=total, desc=desc, unit=unit, file=self.file, leave=True, mininterval=0.2)

        def update(n: int = 1, text: str = "") -> None:
            if text:
                bar.set_postfix_str(text, refresh=False)
            bar.update(n)

        try:
            yield update
        finally:
            bar.close()

    def close(self) -> None:
        self._stop.set()
        with self._lock:
            self._end_stage()


_SILENT = Reporter()
_current: ContextVar[Reporter] = ContextVar("lieshape_progress", default=_SILENT)


def wanted(mode: str | None = None, file: IO[str] | None = None) -> bool:
    """Whether progress is shown: ``mode`` always / never, or auto (None: ``$LIESHAPE_PROGRESS``, else auto):
    when ``file`` (default stderr) is a terminal."""
    mode = mode or os.environ.get(ENV, "auto").strip().lower() or "auto"
    if mode not in MODES:
        from ..errors import LieshapeError

        raise LieshapeError(f"{ENV}={mode!r}: expected one of {', '.join(MODES)}")
    if mode != "auto":
        return mode == "always"
    f = file if file is not None else sys.stderr
    try:
        return bool(f.isatty())
    except (AttributeError, ValueError):  # closed or not a file
        return False


@contextmanager
def reporting(reporter: Reporter | None) -> Iterator[Reporter]:
    """Send the progress of the work inside the block to ``reporter`` (None: nowhere)."""
    reporter = reporter if reporter is not None else _SILENT
    token = _current.set(reporter)
    try:
        yield reporter
    finally:
        _current.reset(token)
        reporter.close()


def reporter() -> Reporter:
    """The reporter installed now (a silent one when none is)."""
    return _current.get()


def stage(name: str) -> None:
    """Report that a long step named ``name`` starts."""
    _current.get().stage(name)


@contextmanager
def counter(total: int | None, desc: str, unit: str = "it") -> Iterator[Callable[..., None]]:
    """A counted loop reported by hand: yields ``update(n=1, text="")``."""
    with _current.get().counter(total, desc, unit) as update:
        yield update


def progress(
    items: Iterable[T], *, total: int | None = None, desc: str = "", unit: str = "it", show: bool | None = None
) -> Iterable[T]:
    """``items``, each counted by the installed reporter (a bar with ETA when ``total`` or ``len(items)`` is known).
    ``show=False``: not reported; ``show=True``: reported by a tqdm bar on stderr even when no reporter is installed
    (a caller's explicit request)."""
    if show is False:
        return items
    if total is None:
        try:
            total = len(items)  # type: ignore[arg-type]
        except TypeError:
            total = None
    rep = _current.get()
    if rep is _SILENT and show:
        rep = TqdmReporter()
    if rep is _SILENT:
        return items
    return _counted(items, rep, total, desc, unit)


def _counted(items: Iterable[T], rep: Reporter, total: int | None, desc: str, unit: str) -> Iterator[T]:
    with rep.counter(total, desc, unit) as update:
        for item in items:
            yield item
            update(1)


@contextmanager
def status(desc: str, *, unit: str = "it", show: bool | None = None) -> Iterator[Callable[[str], None]]:
    """For iterations of unknown number: yields ``tick(text)``, which advances a counter shown with ``text`` beside
    it by the installed reporter (``show=True``: by a tqdm one on stderr even when none is; ``show=False``: not).

    >>> with status("solving", show=False) as tick:
    ...     tick("iteration 1")
    """
    rep = _current.get()
    if show is False:
        rep = _SILENT
    elif rep is _SILENT and show:
        rep = TqdmReporter()
    with rep.counter(None, desc, unit) as update:

        def tick(text: str = "") -> None:
            update(1, text)

        yield tick
