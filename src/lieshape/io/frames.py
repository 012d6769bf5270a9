"""Writing a sequence of meshes as ``DIR/frame_0000.<ext>`` ... plus ``DIR/frames.json``, all or nothing.

The frames are written into a staging folder beside DIR (``io.staging``), ``frames.json`` last, which then replaces
DIR as a whole: the old DIR is moved aside, the new one renamed in, the old one removed. So DIR holds exactly the
frames ``frames.json`` lists (rewriting a folder of 8 frames with 3 leaves 3), and an error or a signal at any
point leaves DIR as it was, or (once the renames have begun) the new DIR complete. Frame names have one width for
the whole run, fixed by the number of frames (4 digits, more from 10,001 frames on); frames made from input files
may be named after them instead (``names``). Shared by every command that writes a sequence (interpolate, morph,
deform --frames, transfer). With ``glb=FILE.glb`` the same frames are also written as one animated glTF binary
(``io.gltf.write_glb``, turned from the frames' up axis ``up`` to glTF's +Y), and with ``usd=FILE.usd`` as one USD
stage (``io.usd.write_usd``: a point cache, or blend shapes), in the same transaction as DIR.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

import numpy as np

from .arrays import StrPath, atomic_write
from .meshes import write_mesh
from .progress import progress
from .staging import check_folder, transaction


def frame_names(count: int) -> list[str]:
    """``frame_0000`` ... for ``count`` frames, all of one width (at least 4 digits)."""
    width = max(4, len(str(max(count - 1, 0))))
    return [f"frame_{i:0{width}d}" for i in range(count)]


def stem_names(paths: Sequence[StrPath]) -> list[str]:
    """One frame name per input file: the file's stem, and ``STEM-2``, ``STEM-3`` ... for a stem seen before."""
    seen: dict[str, int] = {}
    out = []
    for p in paths:
        stem = Path(p).stem
        key = stem.lower()
        seen[key] = seen.get(key, 0) + 1
        out.append(stem if seen[key] == 1 else f"{stem}-{seen[key]}")
    if len({n.lower() for n in out}) < len(out):  # a STEM-2 that is also an input's stem: plain numbers
        return frame_names(len(out))
    return out


def write_frames(
    out_dir: StrPath,
    entries: Iterable[dict],
    frame: Callable[[dict], np.ndarray],
    F: np.ndarray,
    ext: str,
    *,
    meta: dict | None = None,
    desc: str = "frames",
    glb: StrPath | None = None,
    usd: StrPath | None = None,
    usd_blendshapes: bool = False,
    rest: np.ndarray | None = None,
    up: str = "+z",
    names: Sequence[str] | None = None,
) -> list[Path]:
    """For each entry (a dict such as ``{"t": 0.5}``) write ``frame(entry)`` vertices with faces F.

    ``frames.json`` lists ``{"file": "frame_0000.obj", **entry}`` per frame, plus ``meta``. Returns the paths.
    ``names``: the frames' file names without the extension, one per entry (default :func:`frame_names`).
    ``glb``: also write all frames as one ``.glb`` there (tetrahedra: their boundary), shown at ``entry["t"]``
    seconds when every entry has a ``"t"`` and they are >= 0 and strictly increasing, else at 24 frames per second.
    A failure there (bad path, over 4 GiB) leaves DIR as it was. ``usd``: also write a USD stage, at the same times;
    with ``usd_blendshapes`` the frames are blend shapes of ``rest`` (default: frame 0), each named by its entry's
    ``"source"`` file (else ``frame_0000`` ...). ``up``: the frames' up axis, for both.
    """
    if glb is not None:
        from .gltf import check_glb_path

        check_glb_path(glb)
    if usd is not None:
        from .usd import check_usd_path

        check_usd_path(usd)
    out = check_folder(out_dir, "out_dir", "frames folder")
    keep = glb is not None or usd is not None
    ext = ext if ext.startswith(".") else "." + ext
    entries = list(entries)
    names = frame_names(len(entries)) if names is None else list(names)
    if len(names) != len(entries):
        raise ValueError(f"{len(names)} names for {len(entries)} frames")
    with transaction() as tx:
        tmp = tx.folder(out)
        listing, vertices = [], []
        for entry, stem in zip(progress(entries, total=len(entries), desc=desc, unit="frame"), names, strict=True):
            name = stem + ext
            V = frame(entry)
            write_mesh(tmp / name, V, F)
            listing.append({"file": name, **entry})
            if keep:
                vertices.append(np.asarray(V, dtype=float))
        text = json.dumps({**(meta or {}), "frames": listing}, indent=1) + "\n"
        atomic_write(tmp / "frames.json", lambda p: Path(p).write_text(text))  # last: it lists what is there
        if glb is not None:
            from .gltf import write_glb

            write_glb(glb, vertices, F, glb_times(entries), up=up)
        if usd is not None:
            _write_usd(usd, entries, vertices, F, usd_blendshapes, rest, up)
    return [out / e["file"] for e in listing]


def glb_times(entries: list[dict], fps: float = 24.0) -> np.ndarray:
    """Seconds per frame for a ``.glb``: the entries' ``"t"`` when all have one and they are >= 0 and strictly
    increasing (also as float32, as glTF stores them), else ``k / fps``."""
    try:
        t = np.array([e["t"] for e in entries], dtype=float)
    except (KeyError, TypeError, ValueError):
        t = None
    if t is not None and len(t) and np.isfinite(t).all() and t[0] >= 0 and (np.diff(t.astype(np.float32)) > 0).all():
        return t
    return np.arange(len(entries), dtype=float) / fps


def _write_usd(
    path: StrPath,
    entries: list[dict],
    vertices: list[np.ndarray],
    F: np.ndarray,
    blendshapes: bool,
    rest: np.ndarray | None,
    up: str,
) -> None:
    """The USD stage of a sequence: a point cache at ``glb_times``; or blend shapes, one per frame after the first
    (of ``rest`` and then every frame when a rest mesh is given, the rest shown one frame step before the first)."""
    from .usd import write_usd

    times = glb_times(entries)
    if not blendshapes:
        write_usd(path, vertices, F, times, up=up)
        return
    default = frame_names(len(entries))  # the frame files' own names, one width for the whole sequence
    names = [Path(e["source"]).stem if "source" in e else default[i] for i, e in enumerate(entries)]
    if rest is not None:
        step = float(times[1] - times[0]) if len(times) > 1 else 1.0 / 24
        vertices, times = [np.asarray(rest, dtype=float), *vertices], np.concatenate([[times[0]], times + step])
    else:
        names = names[1:]
    write_usd(path, vertices, F, times, up=up, blendshapes=True, shape_names=names)
