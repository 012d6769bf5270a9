"""``lieshape interpolate`` and ``lieshape morph``: sequences of meshes along geodesics of M^n (thesis ch. 5)."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..errors import LieshapeError
from ..io.arrays import check_output_file
from ..io.budget import check_memory, sequence_export_bytes
from ..io.frames import write_frames
from ..io.meshes import SURFACE_FORMATS, VOLUME_FORMATS, read_mesh
from ..io.progress import stage
from ..registry import DEFAULT_MESH_INTERPOLATION, MESH_INTERPOLATION, RECONSTRUCTION
from .options import add_method_option, add_up_option, count, examples, resolve_up, say_up_notes, time_value
from .outputs import sequence_outputs


def register(sub) -> None:
    p = sub.add_parser(
        "interpolate",
        help="interpolate / extrapolate two meshes of one connectivity (Alg. 5-6), or a C1 spline through more "
        "keyframes (sec. 2.4.1)",
        description="Frames along the geodesic of M^n between two meshes with the same elements (thesis Alg. "
        "5-6): t = 0 is SOURCE, t = 1 TARGET, other t in-between (t < 0 or > 1 extrapolates). With more than two "
        "meshes, the C1 lie-spline through all of them as keyframes (thesis sec. 2.4.1, eqs. 2.5-2.6).",
        epilog=examples(
            "lieshape interpolate rest.obj pose.obj --frames 9 -o frames/",
            "lieshape interpolate a.vtu b.vtu --t -0.5 0.5 1.5 --method lie --reconstruct ls -o out/ --glb out.glb",
            "lieshape interpolate k0.obj k1.obj k2.obj k3.obj --times 0 1 3 4 --frames 41 -o frames/",
        ),
    )
    p.add_argument("source", help="source mesh (triangles or tetrahedra)")
    p.add_argument("target", help="target mesh, same connectivity")
    p.add_argument("more", nargs="*", metavar="KEY", help="further keyframes: the lie-spline through all of them")
    p.add_argument("--times", type=float, nargs="+", help="the keyframes' times (default 0, 1, ...); --t, --frames "
                   "and --range (default: the first to the last) are on this time scale")  # fmt: skip
    _times(p)
    add_method_option(p, "--method", MESH_INTERPOLATION, DEFAULT_MESH_INTERPOLATION)
    add_method_option(p, "--reconstruct", RECONSTRUCTION, "poisson")
    _outputs(p)
    p.set_defaults(func=cmd_interpolate, outputs=sequence_outputs)

    p = sub.add_parser(
        "morph",
        help="morph a base mesh towards weighted targets (Fig. 5.2, 5.5)",
        description="Frames from BASE (t = 0) towards the mix of the TARGETS' deformations (t = 1), each target's "
        "share given by --mix.",
        epilog=examples("lieshape morph base.obj smile.obj frown.obj --mix 0.7 0.3 --frames 9 -o morph/"),
    )
    p.add_argument("base", help="base mesh")
    p.add_argument("targets", nargs="+", help="target meshes, same connectivity")
    p.add_argument(
        "--mix", type=time_value, nargs="+", metavar="W", help="one number per target: its share of the deformation"
    )
    p.add_argument("--weights", type=time_value, nargs="+", dest="legacy_mix", help=argparse.SUPPRESS)  # old --mix
    _times(p, default_frames=5)
    add_method_option(p, "--reconstruct", RECONSTRUCTION, "poisson")
    _outputs(p)
    p.set_defaults(func=cmd_morph, outputs=sequence_outputs)


def _times(p, default_frames=None) -> None:
    g = p.add_mutually_exclusive_group(required=default_frames is None)
    g.add_argument("--t", type=time_value, nargs="+", help="times (any real numbers; < 0 or > 1 extrapolates)")
    g.add_argument("--frames", type=count(1), help="N evenly spaced times over --range")
    p.add_argument(
        "--range",
        type=time_value,
        nargs=2,
        metavar=("A", "B"),
        help="first and last time of --frames (default: 0 1, or the first and last keyframe times)",
    )
    p.set_defaults(default_frames=default_frames)


def _outputs(p) -> None:
    p.add_argument("-o", "--output", required=True, help="output folder: frame_0000.<ext> ..., frames.json")
    p.add_argument("--format", help="output extension (default: the input's), e.g. obj, ply, vtu")
    p.add_argument("--repair", action="store_true", help="repair fixable input problems instead of refusing")
    add_exports(p, "also write all frames as one animated glTF binary (morph targets; tetrahedra: their boundary)")
    add_preview(p)


def add_exports(p, glb_help: str) -> None:
    """``--glb``, ``--usd``, ``--usd-blendshapes`` and ``--up``: the sequence exports and their up axis."""
    p.add_argument("--glb", metavar="FILE.glb", help=glb_help + "; written y up (glTF's convention)")
    p.add_argument(
        "--usd",
        metavar="FILE.usd",
        help="also write the frames as one USD stage (.usd, .usda, .usdc): a point cache (time-sampled points of "
        "one UsdGeom.Mesh), upAxis and metersPerUnit set",
    )
    p.add_argument(
        "--usd-blendshapes",
        action="store_true",
        help="--usd writes UsdSkel blend shapes (one per frame, named) and their weight animation instead",
    )
    add_up_option(p)


def check_exports(args) -> None:
    """Refuse bad ``--glb`` / ``--usd`` paths and a bad ``--up`` before any work."""
    from ..io.up_axis import parse_up

    if getattr(args, "glb", None) is not None:
        from ..io.gltf import check_glb_path

        check_glb_path(args.glb)
    if getattr(args, "usd", None) is not None:
        from ..io.usd import check_usd_path

        check_usd_path(args.usd)
    elif getattr(args, "usd_blendshapes", False):
        raise LieshapeError("--usd-blendshapes: give the stage's file with --usd FILE.usd")
    for option, text in (("--up", getattr(args, "up", None)), ("--preview-up", getattr(args, "preview_up", None))):
        if text is not None:
            parse_up(text, option)


def export_up(args, V, F) -> str:
    """The up axis when something is drawn or exported (``--preview``, ``--glb``, ``--usd``), else ``+z``
    (nothing is guessed or said then)."""
    if any(getattr(args, k, None) is not None for k in ("preview", "glb", "usd")):
        return resolve_up(args, V, F)
    return "+z"


PREVIEW_PANELS = 5  # frames shown side by side in a sequence's --preview
PREVIEW_PANEL = (360, 420)  # pixels per panel


def add_preview(p, what: str = "a row of up to 5 evenly chosen frames") -> None:
    p.add_argument(
        "--preview", metavar="FILE.png", help=f"also draw a picture of the result (off-screen, pyvista): {what}"
    )
    p.add_argument("--preview-up", help=argparse.SUPPRESS)  # deprecated: --up


def check_preview(path) -> Path | None:
    """Refuse a bad ``--preview`` path (not .png, a folder, under a file, not writable) and check that off-screen
    drawing works, before any long work; None when no preview was asked for."""
    if path is None:
        return None
    p = Path(path)
    if p.suffix.lower() != ".png":
        raise LieshapeError(f"{p}: --preview writes a PNG: the file name must end in .png")
    check_output_file(p, "--preview", "preview")
    from ..render import ensure_offscreen

    ensure_offscreen()  # no OpenGL: say what to install now, not after the meshes are made
    return p


def preview_indices(n: int, k: int = PREVIEW_PANELS) -> list[int]:
    """Up to ``k`` evenly chosen indices of ``n`` frames, first and last included."""
    if n <= k:
        return list(range(n))
    return sorted({int(round(x)) for x in np.linspace(0, n - 1, k)})


class FrameTap:
    """Wraps the ``frame`` callable given to ``write_frames``, keeping the vertices of the chosen calls (in call
    order) for the preview: ``tap = FrameTap(frame, n)``; ``write_frames(..., tap, ...)``; ``tap.kept``."""

    def __init__(self, frame, n: int, enabled: bool = True, k: int = PREVIEW_PANELS):
        self.frame, self.calls = frame, 0
        self.keep = set(preview_indices(n, k)) if enabled else set()
        self.kept: list[tuple[int, np.ndarray]] = []

    def __call__(self, entry):
        V = self.frame(entry)
        if self.calls in self.keep:
            self.kept.append((self.calls, np.array(V, dtype=float)))
        self.calls += 1
        return V


def write_preview(path, rows, up: str = "z") -> Path:
    """Draw ``rows`` (each a list of panels ``(V, F, title)`` or ``(V, F, title, handles)``, one row of meshes
    under one camera) into the PNG ``path``, rows stacked top to bottom; atomic. Returns the path."""
    from ..render import render_rows

    def row_args(row):
        handles = [list(panel[3]) if len(panel) > 3 and panel[3] is not None else None for panel in row]
        return dict(
            meshes=[(panel[0], panel[1]) for panel in row],
            titles=[panel[2] for panel in row],
            handles=handles if any(h is not None for h in handles) else None,
            size=(PREVIEW_PANEL[0] * len(row), PREVIEW_PANEL[1]),
            up=up,
        )

    render_rows(path, [row_args(list(r)) for r in rows if r])
    print(f"wrote {path}")
    return Path(path)


def sequence_preview(path, tap: FrameTap, F, label, up: str = "z") -> None:
    """The row of kept frames of a sequence, titled by ``label(index)``."""
    if path is not None:
        stage(f"drawing {path}")
        write_preview(path, [[(V, F, label(i)) for i, V in tap.kept]], up=up)


def times_of(args) -> list[float]:
    if args.t is not None:
        t = list(args.t)
    else:
        n = args.frames if args.frames is not None else args.default_frames
        if n is None or n < 1:
            raise LieshapeError("--frames must be at least 1")
        check_memory(n * SEQUENCE_BYTES_PER_FRAME, f"a sequence of {n} frames", "write fewer frames")
        a, b = args.range if args.range is not None else (0.0, 1.0)
        t = np.linspace(a, b, n).tolist() if n > 1 else [float(a)]
    if not np.isfinite(t).all():
        raise LieshapeError("times must be finite numbers")
    return [float(x) for x in t]


def output_extension(args, source: str, F: np.ndarray) -> str:
    ext = ("." + args.format.lstrip(".")) if args.format else Path(source).suffix.lower()
    if ext not in SURFACE_FORMATS + VOLUME_FORMATS:
        raise LieshapeError(f"unsupported output format {ext!r}")
    if F.shape[1] == 4 and ext not in VOLUME_FORMATS:
        raise LieshapeError(f"tetrahedra need a volume format ({', '.join(VOLUME_FORMATS)}), got {ext}")
    return ext


def _same_connectivity(path0, F0, path1, F1) -> None:
    if F0.shape != F1.shape or not np.array_equal(F0, F1):
        raise LieshapeError(f"{path1}: connectivity differs from {path0}'s (same elements in the same order needed)")


def check_sequence_memory(args, frames: int, vertices: int) -> None:
    """Refuse, with the estimate, a sequence that would not fit in memory: every frame's entry is kept for
    frames.json, and an animation export (--glb / --usd) keeps every frame until it is written (the frame files
    themselves are written one at a time)."""
    exports = [flag for flag in ("glb", "usd") if getattr(args, flag, None) is not None]
    nbytes = frames * SEQUENCE_BYTES_PER_FRAME + (sequence_export_bytes(frames, vertices) if exports else 0.0)
    what = f"--{' and --'.join(exports)} of " if exports else "a sequence of "
    check_memory(nbytes, f"{what}{frames} frames of {vertices} vertices", "write fewer frames or a coarser mesh")


SEQUENCE_BYTES_PER_FRAME = 1000  # a frame's entry, its line of frames.json and its time, in Python objects


def write_sequence(args, entries: list[dict], frame, F, ext: str, up: str, **kw) -> FrameTap:
    """Write the frames ``frame(entry)`` (folder, frames.json, --glb, --usd) keeping the preview's frames; the tap
    (``kw``: write_frames' other keywords, e.g. ``meta``, ``desc``, ``rest``, the tap's ``k``)."""
    check_sequence_memory(args, len(entries), int(F.max()) + 1)
    tap = FrameTap(frame, len(entries), args.preview is not None, **({"k": kw.pop("k")} if "k" in kw else {}))
    write_frames(args.output, entries, tap, F, ext, glb=args.glb, usd=args.usd,
                 usd_blendshapes=args.usd_blendshapes, up=up, **kw)  # fmt: skip
    for path in (args.glb, args.usd):
        if path is not None:
            print(f"wrote {path}")
    return tap


def _write_times(args, t: list[float], at, F, ext: str, meta: dict, desc: str, up: str) -> int:
    """Write the frames ``at(t)`` for every t (folder, frames.json, --glb, --usd, --preview) and say so."""
    tap = write_sequence(args, [{"t": x} for x in t], lambda e: at(e["t"]), F, ext, up, meta=meta, desc=desc)
    print(f"wrote {len(t)} frames to {args.output}")
    sequence_preview(args.preview, tap, F, lambda i: f"t = {t[i]:g}", up=up)
    say_up_notes(args)
    return 0


def cmd_interpolate(args) -> int:
    from ..io.arrays import check_times
    from ..meshes.methods import interpolation
    from ..meshes.spline import MeshSpline

    paths = [args.source, args.target, *args.more]
    if len(paths) > 2 and args.method not in (DEFAULT_MESH_INTERPOLATION, "lie-winding", "lie-spline"):
        raise LieshapeError(f"--method {args.method}: more than two keyframes are interpolated by lie-spline only")
    key_times = None if args.times is None else check_times(args.times, len(paths)).tolist()
    if args.range is None and (key_times is not None or len(paths) > 2):  # --frames: the first to the last key
        args.range = (key_times[0], key_times[-1]) if key_times is not None else (0.0, len(paths) - 1.0)
    t = times_of(args)
    check_exports(args)
    check_preview(args.preview)
    stage("reading meshes")
    V0, F = read_mesh(args.source, repair=args.repair)
    keys = [V0]
    for p in paths[1:]:
        Vk, Fk = read_mesh(p, repair=args.repair)
        _same_connectivity(args.source, F, p, Fk)
        if len(V0) != len(Vk):
            raise LieshapeError(f"{p}: {len(Vk)} vertices, {args.source} has {len(V0)}")
        keys.append(Vk)
    check_sequence_memory(args, len(t), len(V0))
    ext = output_extension(args, args.source, F)
    up = export_up(args, V0, F)
    stage(f"setting up {args.method if len(keys) == 2 else 'lie-spline'} interpolation ({len(F)} elements)")
    meta = {"source": args.source, "target": args.target, "method": args.method, "reconstruct": args.reconstruct}
    path: Callable[[float], np.ndarray]
    if len(keys) > 2:
        spline = path = MeshSpline(keys, F, key_times, reconstruct=args.reconstruct)
        meta.update(method="lie-spline", keys=paths, times=spline.times.tolist())
    else:
        pair = interpolation(V0, keys[1], F, method=args.method, reconstruct=args.reconstruct)
        a, b = key_times or (0.0, 1.0)
        path = pair if key_times is None else (lambda x: pair((x - a) / (b - a)))
        if key_times is not None:
            meta["times"] = key_times
    return _write_times(args, t, path, F, ext, meta, "interpolate", up)


def morph_mix(args) -> list[float]:
    """``--mix``, or the deprecated ``--weights`` spelling of it (one note on stderr); LieshapeError when neither
    or both are given."""
    import sys

    if args.legacy_mix is not None:
        if args.mix is not None:
            raise LieshapeError("give --mix only (--weights is its old spelling)")
        print(f"lieshape: note: morph --weights is deprecated: write --mix {' '.join(map(repr, args.legacy_mix))}",
              file=sys.stderr)  # fmt: skip
        return list(args.legacy_mix)
    if args.mix is None:
        raise LieshapeError("--mix: give one number per target (the share of its deformation)")
    return list(args.mix)


def cmd_morph(args) -> int:
    from ..meshes.interpolate import MeshMorph

    mix = morph_mix(args)
    if len(mix) != len(args.targets):
        raise LieshapeError(f"--mix: {len(mix)} numbers for {len(args.targets)} targets")
    t = times_of(args)
    check_exports(args)
    check_preview(args.preview)
    stage("reading meshes")
    V0, F = read_mesh(args.base, repair=args.repair)
    check_sequence_memory(args, len(t), len(V0))
    targets = []
    for path in args.targets:
        Vk, Fk = read_mesh(path, repair=args.repair)
        _same_connectivity(args.base, F, path, Fk)
        targets.append(Vk)
    ext = output_extension(args, args.base, F)
    up = export_up(args, V0, F)
    stage(f"setting up the morph ({len(targets)} targets, {len(F)} elements)")
    morph = MeshMorph(V0, targets, F, mix, reconstruct=args.reconstruct)
    meta = {"base": args.base, "targets": args.targets, "mix": mix, "reconstruct": args.reconstruct}
    return _write_times(args, t, morph, F, ext, meta, "morph", up)
