"""Reading mesh sequences (animation frames) that share one face list.

Example::

    paths, V, F = read_sequence("sumner/horse-gallop/00*.obj")   # V (48, 8431, 3), F (16843, 3)
"""

from __future__ import annotations

import glob
import re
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


#: Words that mark a file as a rest / reference mesh rather than a pose (``horse-gallop-rest.obj``, ``horse_ref``).
REFERENCE_WORDS = ("rest", "ref", "reference", "neutral")


def is_reference_name(path: StrPath) -> bool:
    """Whether the file's name marks it as a rest / reference mesh: one of ``REFERENCE_WORDS`` as a word of its
    stem (words split at anything but letters and digits)."""
    return any(w in REFERENCE_WORDS for w in re.split(r"[^a-z0-9]+", Path(path).stem.lower()))


def pose_paths(specs: Sequence[StrPath], reference: StrPath | None = None) -> tuple[list[Path], list[Path]]:
    """The pose files ``specs`` name (each a file, folder or glob, see :func:`sequence_paths`; in order) and the
    files left out of them. A folder or a glob lists an animation's frames, and animation folders often hold the
    rest mesh too (the gallop's ``horse-gallop-rest.obj``, sorted last: the animation would jump back to rest at
    the end): from a listing, the ``reference`` file itself and files whose names mark them as rest / reference
    meshes (:func:`is_reference_name`) are left out, unless that would leave the listing empty. A file named on its
    own is always kept.

    Example::

        poses, skipped = pose_paths(["sumner/horse-gallop"], "sumner/horse-gallop/horse-gallop-rest.obj")
        # 48 frames 0001.obj .. 0048.obj; skipped: [.../horse-gallop-rest.obj]
    """
    ref = Path(reference) if reference is not None else None

    def same_as_reference(p: Path) -> bool:
        try:
            return ref is not None and ref.exists() and p.samefile(ref)
        except OSError:
            return False

    paths: list[Path] = []
    skipped: list[Path] = []
    for spec in specs:
        found = sequence_paths(spec)
        text = str(spec)
        if Path(text).is_dir() or (any(c in text for c in "*?[") and not Path(text).exists()):
            drop = [p for p in found if same_as_reference(p) or is_reference_name(p)]
            if drop and len(drop) < len(found):
                skipped += drop
                found = [p for p in found if p not in drop]
        paths += found
    return paths, skipped


def read_sequence(
    spec: StrPath | Sequence[StrPath], *, progress: bool = True
) -> tuple[list[Path], np.ndarray, np.ndarray]:
    """Read every mesh ``spec`` names (see :func:`sequence_paths`) into ``(paths, V (k, n, 3), F)``.

    All files must share the first file's vertex count and face list exactly, else a LieshapeError naming the
    first file that differs. Each file is validated as by :func:`~lieshape.io.meshes.read_mesh` (no repair).
    The files read are counted by the progress reporter (``io.progress``) unless ``progress`` is false.

    Example::

        paths, V, F = read_sequence("sumner/horse-gallop")
        paths, V, F = read_sequence(["a.obj", "b.obj"], progress=False)
    """
    paths = sequence_paths(spec)
    frames: list[np.ndarray] = []
    F0 = None
    for path in _bar(paths, desc="reading meshes", unit="mesh", show=None if progress else False):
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
