"""Reading and writing arrays (.npy, .json nested lists) with one-line errors and atomic writes."""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeAlias

import numpy as np
from numpy.typing import ArrayLike

from ..errors import LieshapeError
from .staging import check_file, make_folder, place, public_name

SUFFIXES = (".npy", ".json")

#: A file name: what ``Path()`` takes.
StrPath: TypeAlias = str | os.PathLike[str]


def load_array(path: StrPath) -> np.ndarray:
    """Load a float array from .npy or .json; LieshapeError naming the file on any problem."""
    p = Path(path)
    if p.suffix.lower() not in SUFFIXES:
        raise LieshapeError(f"{p}: unsupported file type {p.suffix!r} (use .npy or .json)")
    if not p.is_file():
        raise LieshapeError(f"{p}: no such file")
    try:
        if p.suffix.lower() == ".npy":
            arr = np.load(p, allow_pickle=False)
        else:
            arr = np.asarray(json.loads(p.read_text()), dtype=float)
    except (OSError, ValueError, TypeError, json.JSONDecodeError) as exc:
        raise LieshapeError(
            f"{p}: cannot read ({str(exc).splitlines()[0] if str(exc) else type(exc).__name__})"
        ) from None
    if arr.dtype.kind not in "fiu":
        raise LieshapeError(f"{p}: expected numbers, got dtype {arr.dtype}")
    return arr.astype(float)


def atomic_write(path: StrPath, write: Callable[[str], object]) -> None:
    """Call ``write(tmp_path)`` on a temporary file beside ``path``, then rename it into place (at the end of the
    output transaction in progress, if any: ``io.staging``)."""
    p = Path(path)
    make_folder(p.parent)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=p.suffix, dir=p.parent)
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; outputs get the usual permissions
        place(tmp, p)
    except OSError as exc:  # name the output, not its temporary file
        Path(tmp).unlink(missing_ok=True)
        if exc.strerror is not None and (exc.filename is None or os.fspath(exc.filename) == tmp):
            exc.filename = str(public_name(p))
        raise
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def check_output_file(path: StrPath, option: str, noun: str) -> Path:
    """``path`` as a Path when a file can be written there (not a folder, in a folder that exists or can be made,
    writable); else LieshapeError, e.g. ``FILE: --usd needs a file name, this is a folder`` or ``FILE: cannot
    write the USD stage: permission denied`` (``option`` and ``noun`` name what is written)."""
    return check_file(path, option, noun)


def check_times(times: ArrayLike, count: int | None = None) -> np.ndarray:
    """The frame times of an animation as a float array: numbers, finite, strictly increasing, at least one (and
    ``count`` of them when given); else LieshapeError. Shared by the glTF and USD writers.

    >>> check_times([0, 0.5, 1]).tolist()
    [0.0, 0.5, 1.0]
    """
    try:
        t = np.asarray(times, dtype=float).ravel()
    except (TypeError, ValueError):
        raise LieshapeError("times: expected numbers") from None
    if count is not None and len(t) != count:
        raise LieshapeError(f"times: {len(t)} times for {count} frames")
    if len(t) == 0:
        raise LieshapeError("times: at least one is needed")
    if not np.isfinite(t).all():
        raise LieshapeError("times must be finite")
    if len(t) > 1 and not (np.diff(t) > 0).all():
        raise LieshapeError("times must be strictly increasing")
    return t


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def save_array(path: StrPath, arr: ArrayLike) -> None:
    """Write .npy or .json (NaN written as null in JSON), atomically."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in SUFFIXES:
        raise LieshapeError(f"{p}: unsupported output type {p.suffix!r} (use .npy or .json)")
    a = np.asarray(arr, dtype=float)
    if suffix == ".npy":

        def write(tmp: str) -> None:
            with open(tmp, "wb") as fh:
                np.save(fh, a)

    else:

        def write(tmp: str) -> None:
            obj = np.where(np.isfinite(a), a, np.nan).tolist()
            text = json.dumps(_nan_to_none(obj))
            Path(tmp).write_text(text)

    atomic_write(p, write)


def _nan_to_none(obj: Any) -> Any:
    if isinstance(obj, list):
        return [_nan_to_none(o) for o in obj]
    return None if obj != obj else obj
