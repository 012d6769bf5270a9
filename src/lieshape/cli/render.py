"""``lieshape render``: pictures of meshes, off-screen (no display): PNG side by side, GIF / MP4 sequences and
turntables, per-element colours (``--scalars``, ``--area-distortion``) and handles (``--handles``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import LieshapeError
from ..io.arrays import load_array
from ..io.budget import check_memory
from ..io.json_files import index_list, read_json
from ..io.meshes import read_mesh
from ..io.progress import progress, stage
from .options import add_up_option, count, examples, real, resolve_up, say_up_notes
from .outputs import FILE, one

LAYOUTS = ("row", "grid")


def register(sub) -> None:
    p = sub.add_parser(
        "render",
        help="draw meshes off-screen to a PNG (side by side), GIF or MP4 (one frame per mesh, or --turntable)",
        epilog=examples(
            "lieshape render rest.obj posed.obj --titles rest posed -o side_by_side.png",
            "lieshape render posed.obj --area-distortion rest.obj --turntable 36 -o turn.gif",
        ),
    )
    p.add_argument("meshes", nargs="+", metavar="MESH", help="meshes (triangles or tetrahedra, drawn by boundary)")
    p.add_argument("-o", "--output", required=True, help="OUT.png, OUT.gif or OUT.mp4 (MP4 needs imageio-ffmpeg)")
    p.add_argument("--layout", choices=LAYOUTS, default="row", help="panels in one row, or a roughly square grid")
    colour = p.add_mutually_exclusive_group()
    colour.add_argument(
        "--scalars", nargs="+", metavar="FILE", help="per-element values (.npy / .json), a file per mesh or one for all"
    )
    colour.add_argument(
        "--area-distortion",
        metavar="REST",
        help="colour each element by its area (tets: volume) ratio to REST, a mesh with the same elements",
    )
    p.add_argument(
        "--handles", nargs="+", metavar="H.json", help='{"handles": [{"faces": [...]}, ...]}, a file per mesh or one'
    )
    p.add_argument("--titles", nargs="*", metavar="T", help="one title per mesh (none given: the file names)")
    p.add_argument(
        "--turntable", type=count(0), default=0, metavar="N", help="GIF / MP4 of N views turning once round z"
    )
    p.add_argument(
        "--size",
        type=count(1, 16384),
        nargs=2,
        metavar=("W", "H"),
        help="picture size in pixels (default: by panel count)",
    )
    p.add_argument(
        "--view",
        type=real(-1e6, 1e6),
        nargs=2,
        default=(20.0, -60.0),
        metavar=("ELEV", "AZIM"),
        help="camera elevation and azimuth in degrees",
    )
    add_up_option(p)
    p.add_argument(
        "--fps",
        type=real(0.0, 1000.0, open_low=True),
        default=10.0,
        help="frames per second of a GIF / MP4 (default 10)",
    )
    p.add_argument("--repair", action="store_true", help="repair fixable input problems instead of refusing")
    p.set_defaults(func=cmd_render, outputs=one("-o", "picture", FILE))


def _one_per_mesh(files: list[str], n: int, option: str) -> list[str]:
    if len(files) == 1:
        return files * n
    if len(files) != n:
        raise LieshapeError(f"{option}: give one file per mesh ({n}) or one for all, got {len(files)}")
    return files


def read_scalars(path, n_elements: int) -> np.ndarray:
    """Per-element values from .npy / .json: ``n_elements`` finite-or-NaN numbers, one line naming the file else."""
    s = load_array(path, allow_null=True)  # null: no value (NaN), as save_array writes it
    if s.ndim == 2 and 1 in s.shape:
        s = s.ravel()
    if s.ndim != 1 or len(s) != n_elements:
        raise LieshapeError(f"{path}: expected {n_elements} values (one per element), got shape {s.shape}")
    if np.isinf(s).any():
        raise LieshapeError(f"{path}: values must be finite (or NaN for none)")
    return s


def read_handle_faces(path, n_elements: int) -> list[np.ndarray]:
    """The element lists of a ``--handles`` file (motions are not needed here and not checked)."""
    p = Path(path)
    data = read_json(p, "handles file")
    if not isinstance(data, dict) or not isinstance(data.get("handles"), list) or not data["handles"]:
        raise LieshapeError(f'{p}: expected {{"handles": [ ... ]}} with at least one handle')
    out = []
    for i, h in enumerate(data["handles"]):
        key = "faces" if isinstance(h, dict) and "faces" in h else "elements"
        if not isinstance(h, dict) or key not in h:
            raise LieshapeError(f"{p}: handles[{i}]: expected an object with 'faces'")
        el = index_list(h[key], f"{p}: handles[{i}].{key}", n_elements)
        out.append(el)
    return out


def area_distortion(rest_path, meshes, paths, repair: bool = False) -> np.ndarray:
    """Per mesh, each element's size ratio to the rest mesh's (areas for triangles, signed volumes for tets)."""
    from ..deform.metrics import element_size_ratios

    Vr, Fr = read_mesh(rest_path, repair=repair)
    out = []
    for (V, F), path in zip(meshes, paths, strict=True):
        if F.shape != Fr.shape or not np.array_equal(F, Fr) or len(V) != len(Vr):
            raise LieshapeError(f"{path}: elements differ from {rest_path}'s (--area-distortion needs the same mesh)")
        out.append(element_size_ratios(Vr, V, F))
    return out


def _check_frames_memory(args, n: int) -> None:
    """Every frame of a GIF / MP4 is held until it is written (RGB, plus its palette image for a GIF): refuse a
    --turntable or a sequence that would not fit in memory, with the estimate."""
    from ..render.scene import PANEL

    frames = args.turntable or (n if Path(args.output).suffix.lower() != ".png" else 1)
    w, h = args.size if args.size else (PANEL[0] * (n + 1), PANEL[1] * n)  # the default size, generously
    check_memory(
        float(frames) * w * h * 8,
        f"render of {frames} frames of {w}x{h} pixels",
        "lower --turntable or --size",
    )


def cmd_render(args) -> int:
    from ..render import render_meshes
    from ..render.writers import output_format

    output_format(args.output)  # a bad suffix, or MP4 without imageio-ffmpeg: refuse before reading anything
    if args.turntable < 0:
        raise LieshapeError(f"--turntable: expected a number of views >= 0, got {args.turntable}")
    if args.turntable and Path(args.output).suffix.lower() == ".png":
        raise LieshapeError(f"{args.output}: --turntable makes an animation: write a .gif or .mp4")
    n = len(args.meshes)
    if args.titles is not None and args.titles and len(args.titles) != n:
        raise LieshapeError(f"--titles: give one title per mesh ({n}), got {len(args.titles)}")
    _check_frames_memory(args, n)
    meshes = [read_mesh(path, repair=args.repair) for path in progress(args.meshes, desc="reading", unit="mesh")]
    up = resolve_up(args, *meshes[0])

    kw = {}
    if args.scalars:
        files = _one_per_mesh(args.scalars, n, "--scalars")
        kw["scalars"] = [read_scalars(f, len(F)) for f, (_, F) in zip(files, meshes, strict=True)]
    elif args.area_distortion:
        ratios = area_distortion(args.area_distortion, meshes, args.meshes, args.repair)
        tets = meshes[0][1].shape[1] == 4
        positive = all((r > 0).all() for r in ratios)
        spread = max(float(np.max(np.abs(np.log(np.concatenate(ratios))))) if positive else 0.0, np.log(1.05))
        kw.update(
            scalars=ratios,
            cmap="coolwarm",
            scalar_title="volume ratio" if tets else "area ratio",
            log_scale=positive,  # symmetric about 1 on a log scale: halving and doubling look alike
            clim=(np.exp(-spread), np.exp(spread)) if positive else None,
        )
    if args.handles:
        files = _one_per_mesh(args.handles, n, "--handles")
        kw["handles"] = [read_handle_faces(f, len(F)) for f, (_, F) in zip(files, meshes, strict=True)]
    if args.titles is not None:
        kw["titles"] = args.titles or [Path(p).name for p in args.meshes]

    stage(f"drawing {args.output}")
    out = render_meshes(
        meshes,
        args.output,
        layout=args.layout,
        turntable=args.turntable,
        size=args.size,
        view=args.view,
        up=up,
        fps=args.fps,
        **kw,
    )
    say_up_notes(args)
    frames = args.turntable or (n if out.suffix.lower() != ".png" else 1)
    print(f"wrote {out}" + (f" ({frames} frames)" if out.suffix.lower() != ".png" else ""))
    return 0
