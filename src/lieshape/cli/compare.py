"""``lieshape compare NAME -o DIR``: the benchmark comparisons as reports with renders next to metric plots."""

from __future__ import annotations

from ..compare import COMPARISONS
from .options import examples
from .outputs import INTO, one


def register(sub) -> None:
    p = sub.add_parser(
        "compare",
        help="comparisons with pictures: " + ", ".join(COMPARISONS) + " (affine: `lieshape affine compare`)",
        description="Run a comparison and write DIR/report.md, DIR/report.json and one PNG per case (renders of "
        "each method's result above bar charts of its metrics). deform: the chapter 3 scenarios against libigl "
        "ARAP; interpolate: analytic twists and bends against their true in-betweens; transfer: horse to camel, "
        "lie vs Sumner.",
        epilog=examples("lieshape compare deform -o reports/deform --quick"),
    )
    p.add_argument("name", choices=COMPARISONS, help="which comparison: " + ", ".join(COMPARISONS))
    p.add_argument("-o", "--output", required=True, help="output folder")
    p.add_argument("--quick", action="store_true", help="small cases only (a smoke run)")
    p.set_defaults(func=cmd_compare, outputs=one("-o", "report folder", INTO))


def cmd_compare(args) -> int:
    from importlib import import_module

    from ..io.progress import stage

    run = getattr(import_module(f"lieshape.compare.{args.name}"), f"compare_{args.name}")
    stage(f"compare {args.name}")
    run(args.output, quick=args.quick)
    print(f"wrote {args.output}/report.md")
    return 0
