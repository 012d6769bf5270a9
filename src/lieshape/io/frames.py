"""Writing a sequence of meshes as ``DIR/frame_0000.<ext>`` ... plus ``DIR/frames.json``, all or nothing.

The frames are written into a temporary folder beside DIR, which then replaces DIR's frames (each file by an atomic
rename, ``frames.json`` last), so an error half-way leaves DIR as it was. Shared by every command that writes a
sequence (interpolate, morph, and later deform --frames, transfer). With ``glb=FILE.glb`` the same frames are also
written as one animated glTF binary (``io.gltf.write_glb``, turned from the frames' up axis ``up`` to glTF's +Y),
and with ``usd=FILE.usd`` as one USD stage (``io.usd.write_usd``: a point cache, or blend shapes), after all frames
are made and before DIR is touched.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Callable, Iterable
from pathlib import Path

import numpy as np

from .arrays import StrPath
from .meshes import write_mesh
from .progress import progress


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
) -> list[Path]:
    """For each entry (a dict such as ``{"t": 0.5}``) write ``frame(entry)`` vertices with faces F.

    ``frames.json`` lists ``{"file": "frame_0000.obj", **entry}`` per frame, plus ``meta``. Returns the paths.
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
    keep = glb is not None or usd is not None
    out = Path(out_dir)
    out.parent.mkdir(parents=True, exist_ok=True)
    ext = ext if ext.startswith(".") else "." + ext
    entries = list(entries)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        listing, vertices = [], []
        for i, entry in enumerate(progress(entries, total=len(entries), desc=desc, unit="frame")):
            name = f"frame_{i:04d}{ext}"
            V = frame(entry)
            write_mesh(tmp / name, V, F)
            listing.append({"file": name, **entry})
            if keep:
                vertices.append(np.asarray(V, dtype=float))
        (tmp / "frames.json").write_text(json.dumps({**(meta or {}), "frames": listing}, indent=1) + "\n")
        if glb is not None:
            from .gltf import write_glb

            write_glb(glb, vertices, F, glb_times(entries), up=up)
        if usd is not None:
            _write_usd(usd, entries, vertices, F, usd_blendshapes, rest, up)
        out.mkdir(exist_ok=True)
        names = sorted(p.name for p in tmp.iterdir())
        for name in [n for n in names if n != "frames.json"] + ["frames.json"]:
            os.replace(tmp / name, out / name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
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
    names = [Path(e["source"]).stem if "source" in e else f"frame_{i:04d}" for i, e in enumerate(entries)]
    if rest is not None:
        step = float(times[1] - times[0]) if len(times) > 1 else 1.0 / 24
        vertices, times = [np.asarray(rest, dtype=float), *vertices], np.concatenate([[times[0]], times + step])
    else:
        names = names[1:]
    write_usd(path, vertices, F, times, up=up, blendshapes=True, shape_names=names)
