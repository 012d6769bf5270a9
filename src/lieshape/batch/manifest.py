"""The job file of ``lieshape batch transfer``: JSON or YAML, checked whole before anything runs.

Example (paths relative to the manifest's folder)::

    {"method": "lie", "block": 16, "dtype": "float64", "repair": false,
     "source": {"reference": "horse_ref.obj", "poses": ["horse-gallop/*.obj", "more_poses.npy"]},
     "targets": [{"name": "camel", "reference": "camel_ref.obj", "markers": "horse_camel.cons"},
                 {"name": "horse-x2", "reference": "horse_x2.obj"}]}

``poses`` items are mesh files, folders or globs (``io.sequences.sequence_paths``), or stacks (.npy of shape
(k, n, 3), .npz holding one such array, a zarr array of that shape: a ``.zarr`` store, or an array inside one such
as ``out.zarr/targets/camel/vertices``, so one job's output is another's input): one pose per file, one per stack
row. Every pose is named (its path, a
stack row as ``path[i]``); the store records the names, and failures are reported by them. A target without
markers must share the source's connectivity (registered meshes).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import LieshapeError
from ..io.arrays import check_times
from ..registry import HANDLE_WEIGHTS, TRANSFER

STACK_SUFFIXES = (".npy", ".npz")
ZARR_ARRAY_FILES = ("zarr.json", ".zarray")  # a folder holding one of these is a zarr array (v3, v2)
DTYPES = ("float64", "float32")


@dataclass(frozen=True)
class Pose:
    """One source pose: a mesh file, or row ``index`` of a stack file."""

    path: str
    index: int | None = None

    @property
    def name(self) -> str:
        return self.path if self.index is None else f"{self.path}[{self.index}]"


@dataclass(frozen=True)
class Target:
    name: str
    reference: str
    markers: str | None = None
    weights: str = "biharmonic"
    neighbours: int = 1
    weights_cache: str | None = None  # folder caching the marker weights (``transfer.marker_correspondence``)


@dataclass(kw_only=True)
class Job:
    """What every job has: frames per chunk, the stored dtype, the references' repair (as ``--repair`` does:
    duplicate faces, unused vertices), the manifest's name and its ``outputs``: ``{"usd": "usd/{name}.usdc",
    "up": "+y", "fps": 24}`` writes every array of the store, once complete, as a USD point cache (``{name}``: the
    target, path or mesh; relative to the manifest's folder; ``up`` guessed from the mesh when not given). The
    outputs are not part of the job: a store is resumed with other outputs."""

    block: int = 16
    dtype: str = "float64"
    repair: bool = False
    manifest: str = ""
    outputs: dict = field(default_factory=dict)  # "usd" (a path with {name}), "up", "fps": written after the run


@dataclass
class TransferJob(Job):
    """A resolved transfer job: every path absolute, every pose listed."""

    method: str
    source_reference: str
    poses: list[Pose]
    targets: list[Target]
    align: bool = False

    def describe(self) -> dict:
        """Everything that fixes the job's results, JSON-ready: a store is resumed only by the same job."""
        return {
            "method": self.method,
            "source_reference": self.source_reference,
            "poses": [p.name for p in self.poses],
            "targets": [{k: v for k, v in t.__dict__.items() if k != "weights_cache"} for t in self.targets],
            "block": self.block,
            "dtype": self.dtype,
            "align": self.align,
            "repair": self.repair,
        }


def read_manifest(path: str | Path, kind: str = "transfer"):
    """The job (``kind``: "transfer", a :class:`TransferJob`; "interpolate", an :class:`InterpolateJob`; "deform", a
    :class:`DeformJob`) of a manifest file; LieshapeError (one line, naming the file and the field) for anything
    wrong."""
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as exc:
        raise LieshapeError(f"{p}: cannot read the manifest ({exc.strerror or exc})") from None
    except UnicodeDecodeError:
        raise LieshapeError(f"{p}: not a text file (a manifest is JSON or YAML in UTF-8)") from None
    if p.suffix.lower() in (".yaml", ".yml"):
        import yaml

        try:
            data = yaml.safe_load(text)
        except Exception as exc:  # yaml.YAMLError: the parser's message, first line
            raise LieshapeError(f"{p}: not a valid manifest ({str(exc).splitlines()[0]})") from None
    else:
        from ..io.json_files import parse_json

        data = parse_json(text, str(p))  # bounded: depth, integer sizes, finite numbers
    parse = {"interpolate": parse_interpolate_manifest, "deform": parse_deform_manifest}.get(kind, parse_manifest)
    return parse(data, base=p.parent, name=str(p))


def _field(data: dict, key: str, kind, where: str, default=None):
    value = data.get(key, default)
    if value is None and default is None:
        raise LieshapeError(f"{where}: missing {key!r}")
    if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
        raise LieshapeError(f"{where}: {key!r} must be {getattr(kind, '__name__', kind)}, got {value!r}")
    return value


def parse_manifest(data, *, base: Path = Path("."), name: str = "manifest") -> TransferJob:
    """The job of a manifest's parsed content (a dict); relative paths are taken from ``base``."""
    _check_fields(data, name, {"method", "block", "dtype", "align", "repair", "source", "targets", "outputs"})
    method = TRANSFER.check(_field(data, "method", str, name, "lie"))
    block, dtype, repair = _common(data, name)
    align = _field(data, "align", bool, name, False)
    source = _field(data, "source", dict, name)
    where = f"{name}: source"
    reference = _path(_field(source, "reference", str, where), base, where)
    specs = source.get("poses")
    if isinstance(specs, str):
        specs = [specs]
    if not isinstance(specs, list) or not specs or not all(isinstance(s, str) for s in specs):
        raise LieshapeError(f"{where}: 'poses' must be a path or a non-empty list of paths")
    poses = [pose for spec in specs for pose in _poses(spec, base, where, reference)]
    raw_targets = _field(data, "targets", list, name)
    if not raw_targets:
        raise LieshapeError(f"{name}: 'targets' is empty")
    targets = [_target(t, i, base, name) for i, t in enumerate(raw_targets)]
    names = [t.name for t in targets]
    dup = next((n for n in names if names.count(n) > 1), None)
    if dup is not None:
        raise LieshapeError(f"{name}: two targets are named {dup!r}")
    return TransferJob(method, reference, poses, targets, align, block=block, dtype=dtype, repair=repair, manifest=name,
                       outputs=_outputs(data, base, name))  # fmt: skip


def _path(text: str, base: Path, where: str) -> str:
    p = Path(text) if Path(text).is_absolute() else base / text
    if not p.exists():
        raise LieshapeError(f"{where}: {text}: no such file")
    return str(p)


def _poses(spec: str, base: Path, where: str, reference: str | None = None) -> list[Pose]:
    """The poses ``spec`` names; a folder's or glob's listing leaves out the source reference and files named as
    rest meshes (``io.sequences.pose_paths``)."""
    from ..io.sequences import pose_paths

    full = spec if Path(spec).is_absolute() else str(base / spec)
    if is_stack(full):
        try:
            return [Pose(full, i) for i in range(load_stack(full).shape[0])]
        except LieshapeError as exc:
            raise LieshapeError(f"{where}: {exc}") from None
    try:
        return [Pose(str(p)) for p in pose_paths([full], reference)[0]]
    except LieshapeError as exc:
        raise LieshapeError(f"{where}: {exc}") from None


def is_stack(path: str) -> bool:
    """Whether ``path`` names a pose stack: an .npy / .npz file, or a folder that is a zarr array or store."""
    p = Path(path)
    if p.is_file():
        return p.suffix.lower() in STACK_SUFFIXES
    return p.is_dir() and (p.suffix.lower() == ".zarr" or any((p / f).is_file() for f in ZARR_ARRAY_FILES))


def load_stack(path: str):
    """A pose stack (k, n, 3): memory-mapped for .npy, read whole for .npz, opened lazily for zarr (rows read when
    sliced); LieshapeError when it is not one (io.arrays' readers: one line for empty / truncated files)."""
    from ..io.arrays import load_npy, load_npz

    if Path(path).is_dir():
        return _zarr_stack(path)
    if path.lower().endswith(".npz"):
        arrays = load_npz(path)
        if len(arrays) != 1:
            raise LieshapeError(f"{path}: a pose stack .npz holds one array, found {len(arrays)}")
        S = next(iter(arrays.values()))
    else:
        S = load_npy(path, mmap=True)
    return _check_stack(path, S)


def _check_stack(path: str, S):
    if len(S.shape) != 3 or S.shape[2] != 3:
        raise LieshapeError(f"{path}: a pose stack has shape (k, n, 3), got {S.shape}")
    return S


def _zarr_stack(path: str):
    """The zarr array at ``path``, or the one array of the zarr group there."""
    import zarr

    try:
        node = zarr.open(path, mode="r")
    except Exception as exc:  # zarr's errors for a folder that is not a store
        raise LieshapeError(f"{path}: not a readable zarr array ({str(exc).splitlines()[0]})") from None
    if isinstance(node, zarr.Group):
        arrays = list(node.array_keys())
        if len(arrays) != 1:
            raise LieshapeError(f"{path}: a zarr pose stack is an array or a group of one, found {len(arrays)} arrays")
        node = node[arrays[0]]
    return _check_stack(path, node)


def _target(t, i: int, base: Path, name: str) -> Target:
    where = f"{name}: targets[{i}]"
    if not isinstance(t, dict):
        raise LieshapeError(f"{where}: must be a mapping")
    unknown = set(t) - {"name", "reference", "markers", "weights", "neighbours", "weights_cache"}
    if unknown:
        raise LieshapeError(f"{where}: unknown field {sorted(unknown)[0]!r}")
    reference = _path(_field(t, "reference", str, where), base, where)
    label = _name(_field(t, "name", str, where, Path(reference).stem), where)
    markers = t.get("markers")
    if markers is not None:
        markers = _path(_field(t, "markers", str, where), base, where)
    weights = HANDLE_WEIGHTS.check(_field(t, "weights", str, where, "biharmonic"))
    neighbours = _field(t, "neighbours", int, where, 1)
    cache = t.get("weights_cache")
    if cache is not None:
        cache = str(base / _field(t, "weights_cache", str, where))
    return Target(label, reference, markers, weights, neighbours, cache)


# ------------------------------------------------------------------------------------------- interpolate


@dataclass(frozen=True)
class Pair:
    """One path: from mesh ``start`` to mesh ``end`` (one connectivity); or, with ``keys``, the lie-spline through
    all of those meshes (``start`` and ``end`` the first and the last) at ``times`` (None: 0, 1, ...)."""

    name: str
    start: str
    end: str
    keys: tuple[str, ...] = ()
    times: tuple[float, ...] | None = None

    def describe(self) -> dict:
        spline = {"keys": list(self.keys), "times": self.times} if self.keys else {}
        return {"name": self.name, "start": self.start, "end": self.end, **spline}


@dataclass
class InterpolateJob(Job):
    """A resolved interpolation job: every pair (a sequence gives one pair per consecutive meshes) at every t.

    Manifest::

        {"method": "lie-adaptive", "reconstruct": "poisson", "frames": 16,   # or "t": [0, 0.25, 0.5, 1.5]
         "pairs": [{"name": "twist", "from": "a.obj", "to": "b.obj"}],
         "sequences": [{"name": "walk", "meshes": "walk/*.obj"},            # walk-0000: mesh 0 to 1, ...
                       {"name": "run", "meshes": "run/*.obj", "spline": true, "times": [0, 1, 3]}]}

    A sequence with ``"spline": true`` is one path, the lie-spline through all its meshes at keyframe ``times``
    (default: evenly spaced); like a pair's, its t runs from 0 at the first key to 1 at the last.
    """

    method: str
    reconstruct: str
    t: list[float]
    pairs: list[Pair]

    def describe(self) -> dict:
        return {"method": self.method, "reconstruct": self.reconstruct, "t": self.t, "block": self.block,
                "pairs": [p.describe() for p in self.pairs], "dtype": self.dtype, "repair": self.repair}  # fmt: skip


def parse_interpolate_manifest(data, *, base: Path = Path("."), name: str = "manifest") -> InterpolateJob:
    """The interpolation job of a manifest's parsed content; relative paths are taken from ``base``."""
    from ..io.sequences import sequence_paths
    from ..registry import DEFAULT_MESH_INTERPOLATION, MESH_INTERPOLATION, RECONSTRUCTION

    _check_fields(
        data,
        name,
        {"method", "reconstruct", "frames", "t", "block", "dtype", "repair", "pairs", "sequences", "outputs"},
    )
    method = MESH_INTERPOLATION.check(_field(data, "method", str, name, DEFAULT_MESH_INTERPOLATION))
    reconstruct = RECONSTRUCTION.check(_field(data, "reconstruct", str, name, "poisson"))
    block, dtype, repair = _common(data, name)
    if "t" in data:
        t = data["t"]
        numbers = isinstance(t, list) and all(isinstance(x, int | float) and not isinstance(x, bool) for x in t)
        if not t or not numbers:
            raise LieshapeError(f"{name}: 't' must be a non-empty list of numbers")
        ts = [float(x) for x in t]
    else:
        frames = _field(data, "frames", int, name, 16)
        if frames < 2:
            raise LieshapeError(f"{name}: 'frames' must be >= 2, got {frames}")
        ts = np.linspace(0.0, 1.0, frames).tolist()
    pairs = []
    for i, item in enumerate(_list(data, "pairs", name)):
        where = f"{name}: pairs[{i}]"
        start = _path(_field(item, "from", str, where), base, where)
        end = _path(_field(item, "to", str, where), base, where)
        pairs.append(Pair(_name(_field(item, "name", str, where, Path(start).stem), where), start, end))
    for i, item in enumerate(_list(data, "sequences", name)):
        where = f"{name}: sequences[{i}]"
        label = _name(_field(item, "name", str, where), where)
        spec = _field(item, "meshes", str, where)
        spline = _field(item, "spline", bool, where, False)
        try:
            paths = sequence_paths(spec if Path(spec).is_absolute() else str(base / spec))
        except LieshapeError as exc:
            raise LieshapeError(f"{where}: {exc}") from None
        if len(paths) < 2:
            raise LieshapeError(f"{where}: a sequence needs two meshes or more, found {len(paths)}")
        if spline:
            if method not in (DEFAULT_MESH_INTERPOLATION, "lie-winding", "lie-spline"):
                raise LieshapeError(f"{where}: a spline is a lie-spline: the job's method is {method}")
            times = None
            if "times" in item:
                try:
                    times = tuple(check_times(item["times"], len(paths)).tolist())
                except LieshapeError as exc:
                    raise LieshapeError(f"{where}: {exc}") from None
            keys = tuple(str(p) for p in paths)
            pairs.append(Pair(label, keys[0], keys[-1], keys, times))
            continue
        pairs += [Pair(f"{label}-{k:04d}", str(paths[k]), str(paths[k + 1])) for k in range(len(paths) - 1)]
    if not pairs:
        raise LieshapeError(f"{name}: no 'pairs' and no 'sequences'")
    names = [p.name for p in pairs]
    dup = next((n for n in names if names.count(n) > 1), None)
    if dup is not None:
        raise LieshapeError(f"{name}: two paths are named {dup!r}")
    return InterpolateJob(method, reconstruct, ts, pairs, block=block, dtype=dtype, repair=repair, manifest=name,
                          outputs=_outputs(data, base, name))  # fmt: skip


def _check_fields(data, name: str, known: set[str]) -> None:
    if not isinstance(data, dict):
        raise LieshapeError(f"{name}: the manifest must be a mapping, got {type(data).__name__}")
    unknown = set(data) - known
    if unknown:
        raise LieshapeError(f"{name}: unknown field {sorted(unknown)[0]!r}")


def _common(data: dict, name: str) -> tuple[int, str, bool]:
    """block, dtype and repair of any manifest."""
    block = _field(data, "block", int, name, 16)
    if block < 1:
        raise LieshapeError(f"{name}: 'block' must be >= 1, got {block}")
    dtype = _field(data, "dtype", str, name, "float64")
    if dtype not in DTYPES:
        raise LieshapeError(f"{name}: 'dtype' must be one of {', '.join(DTYPES)}, got {dtype!r}")
    return block, dtype, _field(data, "repair", bool, name, False)


def _outputs(data: dict, base: Path, name: str) -> dict:
    """The manifest's ``outputs``, checked: ``usd`` a USD file name (``{name}`` in it), ``up``, ``fps``."""
    from ..io.up_axis import parse_up
    from ..io.usd import USD_SUFFIXES

    where = f"{name}: outputs"
    out = data.get("outputs", {})
    if not isinstance(out, dict):
        raise LieshapeError(f"{where}: must be a mapping")
    unknown = set(out) - {"usd", "up", "fps"}
    if unknown:
        raise LieshapeError(f"{where}: unknown field {sorted(unknown)[0]!r}")
    if "usd" not in out:
        if out:
            raise LieshapeError(f"{where}: 'up' and 'fps' go with 'usd'")
        return {}
    usd = _field(out, "usd", str, where)
    if "{name}" not in usd or Path(usd).suffix.lower() not in USD_SUFFIXES:
        raise LieshapeError(f"{where}: 'usd' must hold {{name}} and end in {', '.join(USD_SUFFIXES)}, got {usd!r}")
    result: dict = {"usd": usd if Path(usd).is_absolute() else str(base / usd)}
    if "up" in out:
        result["up"] = parse_up(_field(out, "up", str, where), f"{where}: 'up'")
    fps = out.get("fps", 24)
    if not isinstance(fps, int | float) or isinstance(fps, bool) or not fps > 0:
        raise LieshapeError(f"{where}: 'fps' must be a positive number, got {fps!r}")
    return result | {"fps": float(fps)}


def _list(data: dict, key: str, name: str) -> list[dict]:
    items = data.get(key, [])
    if not isinstance(items, list) or not all(isinstance(x, dict) for x in items):
        raise LieshapeError(f"{name}: {key!r} must be a list of mappings")
    return items


def _name(label: str, where: str) -> str:
    if not label or "/" in label or label.startswith("."):
        raise LieshapeError(f"{where}: name {label!r} is not a plain name")
    return label


# ------------------------------------------------------------------------------------------- deform


@dataclass
class DeformJob(Job):
    """A resolved deformation job: one rest mesh and handle set (the first handles file's faces), one frame per
    handles file (each the same handles, in the same order, with its own motions).

    Manifest::

        {"method": "lie", "weights": "biharmonic", "mesh": "bar.obj", "handles": ["poses/*.json"]}
    """

    method: str
    weights: str
    mesh: str
    handles: list[str]

    def describe(self) -> dict:
        return {"method": self.method, "weights": self.weights, "mesh": self.mesh, "handles": self.handles,
                "block": self.block, "dtype": self.dtype, "repair": self.repair}  # fmt: skip


def parse_deform_manifest(data, *, base: Path = Path("."), name: str = "manifest") -> DeformJob:
    """The deformation job of a manifest's parsed content; relative paths are taken from ``base``."""
    import glob

    from ..io.sequences import natural_key
    from ..registry import DEFORMATION

    _check_fields(data, name, {"method", "weights", "mesh", "handles", "block", "dtype", "repair", "outputs"})
    method = DEFORMATION.check(_field(data, "method", str, name, "lie"))
    weights = HANDLE_WEIGHTS.check(_field(data, "weights", str, name, "biharmonic"))
    block, dtype, repair = _common(data, name)
    mesh = _path(_field(data, "mesh", str, name), base, name)
    specs = data.get("handles")
    specs = [specs] if isinstance(specs, str) else specs
    if not isinstance(specs, list) or not specs or not all(isinstance(x, str) for x in specs):
        raise LieshapeError(f"{name}: 'handles' must be a path or a non-empty list of paths (globs)")
    files: list[str] = []
    for spec in specs:
        full = spec if Path(spec).is_absolute() else str(base / spec)
        found = sorted(glob.glob(full), key=natural_key) if any(c in spec for c in "*?[") else [full]
        if not found or not Path(found[0]).exists():
            raise LieshapeError(f"{name}: handles {spec}: no such file")
        files += found
    return DeformJob(method, weights, mesh, files, block=block, dtype=dtype, repair=repair, manifest=name,
                     outputs=_outputs(data, base, name))  # fmt: skip
