"""``lieshape bench NAME [--json]``: benchmarks print a table, or one JSON object of their figures."""

from __future__ import annotations

import json

from ..errors import LieshapeError
from .options import count, examples


def register(sub) -> None:
    p = sub.add_parser(
        "bench",
        help="run a benchmark: " + ", ".join(_names()),
        epilog=examples(
            "lieshape bench affine --json", "lieshape bench deform --n 20000", "lieshape bench bbw --handles 20"
        ),
    )
    p.add_argument("name", help="benchmark name: " + ", ".join(_names()))
    p.add_argument("--json", action="store_true", help="print one JSON object of the figures")
    p.add_argument("--n", type=count(1), default=None, help="problem size (benchmark-specific default)")
    p.add_argument("--handles", type=count(2), default=None, help="bbw: the number of handles (default 12)")
    p.add_argument(
        "--mesh", default=None, help="bbw: dragon (20k faces, default), armadillo (86k) or horse-camel (107 markers)"
    )
    p.add_argument(
        "--threads",
        type=count(1),
        default=None,
        help="threads of the *_threads_* figures, timed next to the 1-thread ones (default: every core)",
    )
    p.set_defaults(func=cmd_bench)


def _names():
    from ..bench import BENCHMARKS

    return sorted(BENCHMARKS)


def cmd_bench(args) -> int:
    from ..bench import BENCHMARKS, benchmark

    if args.name not in BENCHMARKS:
        raise LieshapeError(f"unknown benchmark {args.name!r}; choose one of {', '.join(sorted(BENCHMARKS))}")
    from ..io.progress import stage

    stage(f"benchmark {args.name}")
    extra = {key: v for key in ("handles", "mesh") if (v := getattr(args, key)) is not None}
    if extra and args.name != "bbw":
        raise LieshapeError(f"--{next(iter(extra))} is an option of the bbw benchmark only")
    figures = benchmark(args.name)(n=args.n, threads=args.threads, **extra)
    if args.json:
        print(json.dumps(figures))
    else:
        width = max(len(k) for k in figures)
        print(f"benchmark {args.name}")
        for key, value in figures.items():
            shown = f"{value:.4g}" if isinstance(value, float) else str(value)
            print(f"  {key:<{width}}  {shown}")
    return 0
