"""Reading mesh sequences (animation frames) that share one face list.

Example::

    paths, V, F = read_sequence("sumner/horse-gallop/00*.obj")   # V (48, 8431, 3), F (16843, 3)
"""

from __future__ import annotations

import glob
import re
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..errors import LieshapeError
from .arrays import StrPath
from .meshes import MESH_FORMATS, _read_raw
from .progress import progress as _bar
from .validate import DEGENERATE_TOL, _geometry_ok, _validate


def natural_key(text: str) -> list[int | str]:
    """Sort key that orders digit runs by value: ``frame2`` before ``frame10``.

    Example::

        sorted(names, key=natural_key)
    """
    return [int(t) if t.isdigit() else t.lower() for t in re.split(r"(\d+)", str(text))]


def sequence_paths(spec: StrPath | Sequence[StrPath]) -> list[Path]:
    """The files ``spec`` names: a folder (its mesh files, natural order), a glob pattern (natural order), or a
    list of paths (kept in the given order). TetGen pairs count once (the ``.ele``); hidden files are skipped.

    Example::

        sequence_paths("frames/")            # [frames/f1.obj, frames/f2.obj, frames/f10.obj]
    """
    if isinstance(spec, (list, tuple)):
        paths = [Path(p) for p in spec]
        if not paths:
            raise LieshapeError("empty list of mesh files")
        return paths
    text = str(spec)
    p = Path(text)
    if p.is_dir():
        found = [f for f in p.iterdir() if f.is_file() and f.suffix.lower() in MESH_FORMATS]
        what = f"{text}: no mesh files in folder (looked for {', '.join(MESH_FORMATS)})"
    elif any(c in text for c in "*?["):
        found = [Path(f) for f in glob.glob(text) if Path(f).is_file()]
        what = f"{text}: no files match the pattern"
    elif p.exists():
        return [p]
    else:
        raise LieshapeError(f"{text}: no such file or folder")
    found = [f for f in found if not f.name.startswith(".")]
    # a TetGen pair X.node + X.ele is one mesh: keep X.ele (or a lone X.node)
    stems = {f.with_suffix("") for f in found if f.suffix.lower() == ".ele"}
    found = [f for f in found if not (f.suffix.lower() == ".node" and f.with_suffix("") in stems)]
    if not found:
        raise LieshapeError(what)
    return sorted(found, key=lambda f: natural_key(str(f)))


def read_sequence(
    spec: StrPath | Sequence[StrPath], *, progress: bool = True
) -> tuple[list[Path], np.ndarray, np.ndarray]:
    """Read every mesh ``spec`` names (see :func:`sequence_paths`) into ``(paths, V (k, n, 3), F)``.

    All files must share the first file's vertex count and face list exactly, else a LieshapeError naming the
    first file that differs. Each file is validated as by :func:`~lieshape.io.meshes.read_mesh` (no repair).
    A tqdm progress bar goes to stderr when it is a terminal and ``progress`` is true.

    Example::

        paths, V, F = read_sequence("sumner/horse-gallop")
        paths, V, F = read_sequence(["a.obj", "b.obj"], progress=False)
    """
    paths = sequence_paths(spec)
    frames: list[np.ndarray] = []
    F0 = None
    for path in _bar(paths, desc="reading meshes", unit="mesh", show=progress and sys.stderr.isatty()):
        V, F = _read_raw(path)
        if F0 is None:
            V, F0 = _validate(V, F, str(path), False, DEGENERATE_TOL, stacklevel=2)
        elif len(V) != len(frames[0]):
            raise LieshapeError(f"{path}: {len(V)} vertices, but {paths[0]} has {len(frames[0])}")
        elif F.shape != F0.shape:
            raise LieshapeError(
                f"{path}: faces differ from {paths[0]}'s ({F.shape[0]} elements of {F.shape[1]} vertices, "
                f"expected {F0.shape[0]} of {F0.shape[1]})"
            )
        elif not np.array_equal(F, F0):
            first = int(np.flatnonzero((F != F0).any(axis=1))[0])
            raise LieshapeError(f"{path}: faces differ from {paths[0]}'s (first at element {first})")
        elif not _geometry_ok(V, F):  # same elements as the validated first frame: only geometry can fail
            _validate(V, F, str(path), False, DEGENERATE_TOL, stacklevel=2)
        frames.append(V)
    assert F0 is not None  # sequence_paths names at least one file
    return paths, np.stack(frames), F0
