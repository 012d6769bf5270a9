"""Reading JSON input with bounds, and the typed fields of lieshape's JSON files, with the command line's one-line
errors. Every JSON file a command reads (maps, handles, markers, manifests, ...) goes through :func:`parse_json`:

- nesting at most :data:`MAX_DEPTH` deep (checked before parsing: a 100k-deep file is one error, not a
  RecursionError);
- integers of at most :data:`MAX_INT_DIGITS` digits and magnitude at most :data:`MAX_INT` (2**53: every such
  integer is exact in float64; an id of 2**70 is refused, not an OverflowError);
- every number finite (``NaN``, ``Infinity`` and overflowing literals such as ``1e999`` are refused).

The field helpers (:func:`index_list`, :func:`boolean`, :func:`real`, :func:`reals`) take a parsed value and
refuse anything but the type asked for: a face index 12.7 is not truncated to 12, ``"fixed": "no"`` is not true.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import LieshapeError

MAX_DEPTH = 64  #: deepest nesting of arrays / objects accepted (lieshape's files need 4)
MAX_INT = 2**53  #: largest integer magnitude accepted (exact in float64)
MAX_INT_DIGITS = 16  #: longest integer literal accepted (2**53 has 16 digits)

_STRING = re.compile(r'"(?:[^"\\]|\\.)*"', re.DOTALL)
_OPEN = ord("["), ord("{")
_CLOSE = ord("]"), ord("}")


def nesting_depth(text: str) -> int:
    """The deepest nesting of ``[`` / ``{`` in JSON ``text`` (brackets inside strings not counted), without
    recursion.

    >>> nesting_depth('{"a": [[1, 2], "[[["]}')
    3
    """
    code = np.frombuffer(_STRING.sub('""', text).encode("utf-8", "replace"), dtype=np.uint8)
    step = np.isin(code, _OPEN).astype(np.int64) - np.isin(code, _CLOSE).astype(np.int64)
    return int(np.cumsum(step).max(initial=0))


def _int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_INT_DIGITS or abs(int(text)) > MAX_INT:
        shown = text if len(text) <= 24 else f"{text[:12]}...({len(text)} digits)"
        raise _Bad(f"integer {shown} out of range (at most 2**53 in magnitude)")
    return int(text)


def _float(text: str) -> float:
    x = float(text)
    if not np.isfinite(x):
        raise _Bad(f"number {text[:24]} overflows (not a finite float64)")
    return x


def _constant(text: str) -> float:
    raise _Bad(f"{text} is not a number: every number must be finite")


class _Bad(ValueError):
    """A bound broken while parsing (turned into a LieshapeError naming the file)."""


def parse_json(text: str, source: str = "JSON") -> Any:
    """``text`` parsed with the bounds of the module docstring; a LieshapeError starting with ``source`` else.

    >>> parse_json('{"faces": [1, 2]}')
    {'faces': [1, 2]}
    >>> parse_json('[NaN]', 'm.json')
    Traceback (most recent call last):
    ...
    lieshape.errors.LieshapeError: m.json: NaN is not a number: every number must be finite
    """
    depth = nesting_depth(text)
    if depth > MAX_DEPTH:
        raise LieshapeError(f"{source}: JSON nested {depth} deep (at most {MAX_DEPTH} accepted)")
    try:
        return json.loads(text, parse_int=_int, parse_float=_float, parse_constant=_constant)
    except _Bad as exc:
        raise LieshapeError(f"{source}: {exc}") from None
    except json.JSONDecodeError as exc:
        raise LieshapeError(f"{source}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    except (ValueError, RecursionError) as exc:  # any other limit of the decoder: still one line
        raise LieshapeError(f"{source}: not valid JSON ({str(exc).splitlines()[0][:80]})") from None


def read_json(path: str | os.PathLike[str], what: str = "file") -> Any:
    """The parsed content of the JSON file ``path`` (bounded: :func:`parse_json`); a LieshapeError naming it (and
    ``what`` it is) otherwise.

    >>> read_json("/nonexistent.json", "handles file")
    Traceback (most recent call last):
    ...
    lieshape.errors.LieshapeError: /nonexistent.json: cannot read the handles file
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError:
        raise LieshapeError(f"{p}: cannot read the {what}") from None
    except UnicodeDecodeError:
        raise LieshapeError(f"{p}: not a text file") from None
    return parse_json(text, str(p))


def _is_int(x: Any) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


def _is_real(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool)


def index_list(value: Any, where: str, n: int, what: str = "element indices") -> np.ndarray:
    """A non-empty list of integers in [0, n) as int64; else a LieshapeError naming ``where`` (12.7, "3", true
    and 2**70 are refused, never converted).

    >>> index_list([3, 1], "handles[0].faces", 5).tolist()
    [3, 1]
    >>> index_list([12.7], "handles[0].faces", 20)
    Traceback (most recent call last):
    ...
    lieshape.errors.LieshapeError: handles[0].faces: expected a non-empty list of integer element indices, got 12.7
    """
    items = value if isinstance(value, list) else None
    bad = next((x for x in items if not _is_int(x)), None) if items else None
    if not items or bad is not None:
        got = repr(bad if bad is not None else value)
        raise LieshapeError(f"{where}: expected a non-empty list of integer {what}, got {got[:40]}")
    idx = np.array(items, dtype=np.int64)
    out = (idx < 0) | (idx >= n)
    if out.any():
        raise LieshapeError(f"{where}: index {int(idx[out][0])} out of range [0, {n})")
    return idx


def boolean(value: Any, where: str) -> bool:
    """``value`` when it is JSON ``true`` / ``false``; else a LieshapeError (``"no"``, 0, 1 are not booleans)."""
    if not isinstance(value, bool):
        raise LieshapeError(f"{where}: expected true or false, got {value!r:.40}")
    return value


def real(value: Any, where: str, limit: float) -> float:
    """A JSON number with ``|value| <= limit`` as a float; else a LieshapeError naming ``where`` and the range."""
    if not _is_real(value):
        raise LieshapeError(f"{where}: expected a number, got {value!r:.40}")
    x = float(value)
    if not abs(x) <= limit:
        raise LieshapeError(f"{where}: {x:g} out of range (|value| <= {limit:g})")
    return x


def reals(value: Any, where: str, n: int, limit: float) -> np.ndarray:
    """A list of ``n`` JSON numbers each with ``|x| <= limit`` as a float array; else a LieshapeError."""
    if not isinstance(value, list) or len(value) != n or not all(_is_real(x) for x in value):
        raise LieshapeError(f"{where}: expected {n} numbers, got {value!r:.60}")
    v = np.array(value, dtype=float)
    if not (np.abs(v) <= limit).all():
        raise LieshapeError(f"{where}: {float(v[~(np.abs(v) <= limit)][0]):g} out of range (|value| <= {limit:g})")
    return v
