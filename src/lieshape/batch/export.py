"""One array of a batch store (a target of a transfer, a path of an interpolation, the mesh of a deformation) as a
USD point cache (``io.usd.write_usd``): every frame, checked complete first.

The faces are the array's own mesh (a target's reference, a path's first mesh, the deformed mesh), read as the job
read it (``repair``); frame k is shown at k / fps seconds. A store with a block not complete (a failed item, an
interrupted run) is refused, naming the array and the frames, so that no half-computed sequence is exported.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import LieshapeError
from .store import blocks, matches

GROUPS = ("targets", "paths", "poses")  # transfer, interpolate, deform
MESH = {"targets": "reference", "paths": "from", "poses": "mesh"}  # the attribute naming each group's mesh
NAMES = {"targets": "source_poses", "paths": "t", "poses": "handles"}  # the attribute naming each frame's input


def store_arrays(store: str | Path) -> list[str]:
    """The arrays' names of a store (``targets/camel``, ``paths/twist``, ...)."""
    return _arrays(_root(store))


def _arrays(root) -> list[str]:
    return [f"{g}/{n}" for g in GROUPS if g in root for n in root[g].group_keys()]


def _root(store: str | Path):
    import zarr

    p = Path(store)
    try:
        root = zarr.open_group(str(p), mode="r")
        meta = root.attrs.get("lieshape_batch")
    except Exception:  # not a zarr group
        meta = None
    if not meta:
        raise LieshapeError(f"{p}: not a store written by lieshape batch")
    return root


def complete_frames(store: str | Path, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
    """(frames (k, n, 3) float64, the mesh's vertices and faces, the array's attributes) of the array ``name``
    (``NAME`` alone when only one array has it), every block checked against its digest; LieshapeError when one is
    not complete."""
    from ..io.meshes import read_mesh

    root = _root(store)
    names = _arrays(root)
    found = [n for n in names if n == name or n.split("/", 1)[1] == name]
    if len(found) != 1:
        what = "no array" if not found else "more than one array"
        raise LieshapeError(f"{store}: {what} named {name!r} (the store holds {', '.join(names) or 'none'})")
    group = root[found[0]]
    V, marks = group["vertices"], group["complete"][:]
    job = root.attrs["lieshape_batch"]["job"]
    block = int(job["block"])
    X = V[:].astype(np.float64)  # exact for float32 too: the digest of X in the stored dtype is the stored one's
    bad = [(s, e) for b, (s, e) in enumerate(blocks(len(X), block)) if not matches(X[s:e], V.dtype, marks[b])]
    if bad:
        frames = ", ".join(f"{s}-{e - 1}" for s, e in bad[:5]) + (", ..." if len(bad) > 5 else "")
        raise LieshapeError(f"{store}: {found[0]}: frames {frames} are not complete (failed items or an interrupted "
                            "run): rerun the job")  # fmt: skip
    attrs = dict(V.attrs)
    kind = found[0].split("/", 1)[0]
    V0, F = read_mesh(attrs[MESH[kind]], repair=bool(job.get("repair", False)))
    return X, V0, F, attrs | {"array": found[0], "frame_names": _frame_names(kind, attrs)}


def _frame_names(kind: str, attrs: dict) -> list[str]:
    values = attrs.get(NAMES[kind], [])
    if kind == "paths":
        return [f"t={t:g}" for t in values]
    return [Path(str(v).split("[")[0]).stem + (f"_{v.rsplit('[', 1)[1][:-1]}" if "[" in str(v) else "")
            for v in values]  # fmt: skip


def export_usd(store: str | Path, name: str, path: str | Path, *, up: str | Callable | None = None,
               fps: float = 24.0, blendshapes: bool = False, meters_per_unit: float = 1.0) -> Path:  # fmt: skip
    """Write the array ``name`` of ``store`` as one USD stage at ``path`` (a point cache, or with ``blendshapes``
    one blend shape per frame after the first, named by its source pose); ``up``: the frames' up axis, or a
    function of the mesh (V, F) giving it (default: guessed from the mesh). Returns the path."""
    from ..io.up_axis import guess_up
    from ..io.usd import check_usd_path, write_usd

    p = check_usd_path(path)
    if not (np.isfinite(fps) and fps > 0):
        raise LieshapeError(f"fps must be a positive number, got {fps!r}")
    X, V0, F, attrs = complete_frames(store, name)
    up = up(V0, F) if callable(up) else (up or guess_up(V0, F).up)
    names = attrs["frame_names"][1:] if blendshapes and len(attrs["frame_names"]) == len(X) else None
    return write_usd(p, list(X), F, np.arange(len(X)) / fps, up=up, meters_per_unit=meters_per_unit,
                     blendshapes=blendshapes, shape_names=names)  # fmt: skip


def write_outputs(outputs: dict, store: str | Path) -> tuple[list[Path], list[dict]]:
    """The manifest's ``outputs`` of a store (``Job.outputs``): every array written as ``outputs["usd"]`` with its
    name; returns (the files written, the failures: arrays not complete, named as the run's failures)."""
    if "usd" not in outputs:
        return [], []
    written, failures = [], []
    for array in store_arrays(store):
        leaf = array.split("/", 1)[1]
        try:
            path = outputs["usd"].replace("{name}", leaf)
            written.append(export_usd(store, array, path, up=outputs.get("up"), fps=outputs.get("fps", 24.0)))
        except LieshapeError as exc:
            failures.append({"item": array, "error": f"USD not written: {exc}"})
    return written, failures
