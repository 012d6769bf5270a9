"""Progress bars for long work: tqdm on stderr when it is a terminal, nothing otherwise (and in CI)."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from typing import TypeVar

T = TypeVar("T")


def progress(
    items: Iterable[T], *, total: int | None = None, desc: str = "", unit: str = "it", show: bool | None = None
) -> Iterable[T]:
    """Wrap ``items`` in a tqdm bar on stderr (when ``show``, default: stderr is a terminal), else return them."""
    if show is None:
        show = sys.stderr.isatty()
    if not show:
        return items
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - progress bars are a nicety
        return items
    return tqdm(items, total=total, desc=desc, unit=unit, file=sys.stderr, leave=False)


@contextmanager
def status(desc: str, *, unit: str = "it", show: bool | None = None) -> Iterator[Callable[[str], None]]:
    """For iterations of unknown number: yields ``tick(text)``, which advances a tqdm counter on stderr and shows
    ``text`` beside it (when ``show``, default: stderr is a terminal; else ``tick`` does nothing).

    >>> with status("solving", show=False) as tick:
    ...     tick("iteration 1")
    """
    if show is None:
        show = sys.stderr.isatty()
    bar = None
    if show:
        try:
            from tqdm import tqdm

            bar = tqdm(total=None, desc=desc, unit=unit, file=sys.stderr, leave=False, mininterval=0)
        except ImportError:  # pragma: no cover - progress bars are a nicety
            bar = None

    def tick(text: str = "") -> None:
        if bar is not None:
            bar.set_postfix_str(text, refresh=False)
            bar.update(1)

    try:
        yield tick
    finally:
        if bar is not None:
            bar.close()
