"""``lieshape affine ...``: interpolate maps, tetrahedra/triangles, keyframe splines; the thesis comparison."""

from __future__ import annotations

import sys

import numpy as np

from ..affine.interpolate import interpolate_elements, interpolate_maps
from ..affine.spline import affine_spline
from ..errors import LieshapeError, UnrepresentableError
from ..io.arrays import load_array, save_array
from ..io.budget import JSON_BYTES_PER_NUMBER, check_memory
from ..registry import AFFINE_INTERPOLATION
from .options import add_method_option, count, examples, time_value
from .outputs import FILE, INTO, one

_ARRAY_OUT = one("-o", "array file", FILE, (".npy", ".json"))


def register(sub) -> None:
    p = sub.add_parser("affine", help="interpolate 3D affine maps and elements (thesis ch. 2)")
    asub = p.add_subparsers(dest="affine_command", required=True, parser_class=type(p))

    q = asub.add_parser(
        "interpolate",
        help="interpolate 4x4 maps from the identity, or pairwise with --to",
        epilog=examples(
            "lieshape affine interpolate maps.npy --t 0 0.25 0.5 1 -o path.npy",
            "lieshape affine interpolate A.json --to B.json --t 0.5 --method polar -o mid.json",
        ),
    )
    q.add_argument("maps", help="MAPS.npy or .json: one 4x4 map or an (n, 4, 4) stack")
    q.add_argument("--to", help="B.npy/.json: interpolate from MAPS to B pairwise")
    q.add_argument("--t", type=time_value, nargs="+", required=True, help="times (any real numbers)")
    add_method_option(q, "--method", AFFINE_INTERPOLATION, "lie")
    q.add_argument("-o", "--output", required=True, help="OUT.npy or .json, shape (len(t), n, 4, 4)")
    q.set_defaults(func=cmd_interpolate, outputs=_ARRAY_OUT)

    q = asub.add_parser(
        "tets",
        help="interpolate tetrahedra (n, 4, 3) or triangles (n, 3, 3), eq. 2.4",
        epilog=examples("lieshape affine tets P.npy Q.npy --t 0 0.5 1 -o PQ.npy"),
    )
    q.add_argument("source", help="P.npy/.json")
    q.add_argument("target", help="Q.npy/.json, same shape as P")
    q.add_argument("--t", type=time_value, nargs="+", required=True, help="times (any real numbers, |t| <= 1e4)")
    add_method_option(q, "--method", AFFINE_INTERPOLATION, "lie")
    q.add_argument("-o", "--output", required=True, help="OUT.npy/.json, shape (len(t), n, k, 3)")
    q.set_defaults(func=cmd_tets, outputs=_ARRAY_OUT)

    q = asub.add_parser(
        "spline",
        help="C1 curve through keyframe maps (sec. 2.4.1)",
        epilog=examples("lieshape affine spline keys.npy --samples 100 -o curve.npy"),
    )
    q.add_argument("keys", help="KEYS.npy/.json: (k, 4, 4) or (k, n, 4, 4) keyframes")
    q.add_argument("--samples", type=count(2), required=True, help="number of samples over the whole curve")
    q.add_argument("--subdivide", type=count(0), default=0, help="insert geodesic midpoints this many times first")
    q.add_argument(
        "--scheme",
        choices=("bezier", "thesis"),
        default="bezier",
        help="bezier: stable cubic geodesic Bezier (default); thesis: eq. 2.5-2.6 (refuses when unstable)",
    )
    q.add_argument("-o", "--output", required=True, help="OUT.npy/.json: (samples, [n,] 4, 4)")
    q.set_defaults(func=cmd_spline, outputs=_ARRAY_OUT)

    q = asub.add_parser(
        "compare",
        help="the thesis' experiments as a report with pictures (Fig. 2.2, 2.3)",
        epilog=examples("lieshape affine compare -o reports/affine"),
    )
    q.add_argument("-o", "--output", default="demo-output", help="folder for report.md, tables and PNGs")
    q.set_defaults(func=cmd_compare, outputs=one("-o", "report folder", INTO))


def _in(path: str, fn):
    """Run ``fn`` and prefix any input error with the file it came from."""
    try:
        return fn()
    except LieshapeError as exc:
        msg = str(exc)
        raise LieshapeError(msg if msg.startswith(path) else f"{path}: {msg}") from None


def _finite(path: str, arr: np.ndarray) -> np.ndarray:
    if not np.isfinite(arr).all():
        raise LieshapeError(f"{path}: contains NaN or inf")
    return arr


def _warn_failures(method: str, ok: np.ndarray, t, out: np.ndarray) -> None:
    """Maps whose path is NaN somewhere: an error for ``lie`` (finite wherever representable, so NaN means that the
    exact result overflows float64), a warning for the baselines (NaN is their documented answer for negative real
    eigenvalues; overflow at a large |t| reads the same)."""
    ok = ok & np.isfinite(out).all(axis=tuple(i for i in range(out.ndim) if i != 1))  # a baseline's overflow too
    bad = int((~ok).sum())
    if not bad:
        return
    if method == "lie":
        raise UnrepresentableError(
            f"{bad} of {len(ok)} paths are not representable in float64 at t = {max(np.abs(t)):g} "
            "(entries overflow): use a smaller |t|"
        )
    print(
        f"lieshape: warning: method {method} cannot interpolate {bad} of {len(ok)} maps "
        "(negative real eigenvalues, or entries beyond float64 at this t); their entries are NaN",
        file=sys.stderr,
    )


def cmd_interpolate(args) -> int:
    maps = _in(args.maps, lambda: _finite(args.maps, load_array(args.maps)))
    to = None
    if args.to:
        to = _in(args.to, lambda: _finite(args.to, load_array(args.to)))
        # validate each input against its own file name
        from ..elements import check_affine

        _in(args.maps, lambda: check_affine(maps))
        _in(args.to, lambda: check_affine(to))
    with np.errstate(over="ignore", invalid="ignore"):  # overflow: the error or warning of _warn_failures
        paths, ok = _in(args.to or args.maps, lambda: interpolate_maps(maps, args.t, to=to, method=args.method))
    _warn_failures(args.method, ok, args.t, paths)
    save_array(args.output, paths)
    return 0


def cmd_tets(args) -> int:
    P = _in(args.source, lambda: _finite(args.source, load_array(args.source)))
    Q = _in(args.target, lambda: _finite(args.target, load_array(args.target)))
    from ..elements import encode

    for path, V in ((args.source, P), (args.target, Q)):
        _in(path, lambda V=V: encode(V))
    if P.shape != Q.shape:
        raise LieshapeError(f"{args.target}: shape {Q.shape} differs from {args.source}'s {P.shape}")
    with np.errstate(over="ignore", invalid="ignore"):
        out, ok = interpolate_elements(P, Q, args.t, method=args.method)
    _warn_failures(args.method, ok, args.t, out)
    save_array(args.output, out)
    return 0


def cmd_spline(args) -> int:
    K = _in(args.keys, lambda: _finite(args.keys, load_array(args.keys)))
    if args.samples < 2:
        raise LieshapeError("--samples must be at least 2")
    if args.subdivide < 0:
        raise LieshapeError("--subdivide must be >= 0")
    k = K.shape[0] if K.ndim >= 3 else 0
    n = int(np.prod(K.shape[1:-2])) if K.ndim >= 3 else 1  # maps per keyframe
    keys = (max(k - 1, 1) * 2.0**args.subdivide + 1) * n  # keyframe maps after the subdivision
    per_out = 16 * (JSON_BYTES_PER_NUMBER if args.output.lower().endswith(".json") else 8)
    check_memory(
        (keys * 16 * 8 * 8 + float(args.samples) * n * (16 * 8 * 4 + per_out)),  # keys and their logs; samples
        f"affine spline --samples {args.samples} --subdivide {args.subdivide} ({n} map(s) a keyframe)",
        "lower --samples or --subdivide",
    )
    u = np.linspace(0.0, max(k - 1, 1), args.samples)
    out = _in(args.keys, lambda: affine_spline(K, u, args.subdivide, scheme=args.scheme))
    save_array(args.output, out)
    return 0


def cmd_compare(args) -> int:
    from ..compare.affine import write_report

    path = write_report(args.output, progress=True)
    print(f"wrote {path}")
    return 0
