"""Reading a JSON input file with the one-line errors of the command line."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ..errors import LieshapeError
from .arrays import StrPath


def read_json(path: StrPath, what: str = "file") -> Any:
    """The parsed content of the JSON file ``path``; a LieshapeError naming it (and ``what`` it is) otherwise.

    >>> read_json("/nonexistent.json", "handles file")
    Traceback (most recent call last):
    ...
    lieshape.errors.LieshapeError: /nonexistent.json: cannot read the handles file
    """
    p = Path(path)
    try:
        return json.loads(p.read_text())
    except OSError:
        raise LieshapeError(f"{p}: cannot read the {what}") from None
    except UnicodeDecodeError:
        raise LieshapeError(f"{p}: not a text file") from None
    except json.JSONDecodeError as exc:
        raise LieshapeError(f"{p}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
