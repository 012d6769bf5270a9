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


def load_array(path: StrPath, allow_null: bool = False) -> np.ndarray:
    """Load a non-empty float array from .npy or .json; LieshapeError naming the file on any problem (an empty or
    truncated .npy, a JSON file past the bounds of :func:`lieshape.io.json_files.parse_json`, ragged lists,
    anything but numbers in lists, no values at all). ``allow_null``: JSON ``null`` is read as NaN (what
    :func:`save_array` writes for NaN), else refused."""
    from .json_files import parse_json

    p = Path(path)
    if p.suffix.lower() not in SUFFIXES:
        raise LieshapeError(f"{p}: unsupported file type {p.suffix!r} (use .npy or .json)")
    if not p.is_file():
        raise LieshapeError(f"{p}: no such file")
    if p.suffix.lower() == ".npy":
        arr = load_npy(p)
    else:
        try:
            text = p.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError):
            raise LieshapeError(f"{p}: cannot read (not a UTF-8 text file)") from None
        data = parse_json(text, str(p))
        _check_numbers(data, str(p), allow_null)
        try:
            arr = np.asarray(data, dtype=float)
        except (TypeError, ValueError):
            raise LieshapeError(f"{p}: expected numbers in nested lists of equal lengths") from None
    if arr.dtype.kind not in "fiu":
        raise LieshapeError(f"{p}: expected numbers, got dtype {arr.dtype}")
    if arr.size == 0:
        raise LieshapeError(f"{p}: no values (shape {arr.shape})")
    return arr.astype(float)


def _check_numbers(data: Any, name: str, allow_null: bool) -> None:
    """Refuse anything in a JSON array but numbers (and null when ``allow_null``): true, "1", {} are no numbers."""
    stack = [data]
    while stack:
        v = stack.pop()
        if isinstance(v, list):
            stack.extend(v)
        elif v is None and allow_null:
            continue
        elif isinstance(v, bool) or not isinstance(v, int | float):
            raise LieshapeError(f"{name}: expected numbers in nested lists, got {json.dumps(v)[:40]}")


def load_npy(path: StrPath, mmap: bool = False) -> np.ndarray:
    """The array of the .npy file ``path`` (memory-mapped when ``mmap``), no pickles; a LieshapeError naming the
    file when it is empty, truncated or not a .npy file (numpy raises EOFError, ValueError or OSError then)."""
    p = Path(path)
    try:
        arr = np.load(p, allow_pickle=False, mmap_mode="r" if mmap else None)
    except (OSError, ValueError, EOFError, TypeError) as exc:
        raise LieshapeError(f"{p}: cannot read the array ({_reason(exc)})") from None
    if not isinstance(arr, np.ndarray):  # an .npz given where a .npy is meant
        arr.close()
        raise LieshapeError(f"{p}: an .npz archive, not a .npy array")
    return arr


def load_npz(path: StrPath) -> dict[str, np.ndarray]:
    """The arrays of the .npz archive ``path`` by name, read whole, no pickles; a LieshapeError naming the file
    when it is empty, truncated or not an archive (numpy raises EOFError, BadZipFile, ValueError then)."""
    import zipfile

    p = Path(path)
    try:
        with np.load(p, allow_pickle=False) as z:
            if not isinstance(z, np.lib.npyio.NpzFile):
                raise ValueError("a .npy array, not an .npz archive")
            return {name: z[name] for name in z.files}
    except (OSError, ValueError, EOFError, TypeError, zipfile.BadZipFile, AttributeError) as exc:
        raise LieshapeError(f"{p}: cannot read the archive ({_reason(exc)})") from None


def _reason(exc: BaseException) -> str:
    text = str(exc).splitlines()[0] if str(exc) else ""
    if isinstance(exc, EOFError) or "EOF" in text:
        return "empty or truncated file"
    if "read all data" in text or "cannot reshape" in text:
        return f"truncated file: {text[:80]}"
    return text[:100] or type(exc).__name__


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
