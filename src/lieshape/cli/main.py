"""``lieshape`` — the command line. Errors are one line on stderr and nothing half-written; exit codes:

- 0: done;
- 2: bad input (``lieshape: error: ...``, any :class:`~lieshape.errors.LieshapeError`, and bad arguments);
- 3: numerical failure on valid input (``lieshape: error: numerical failure: ...``,
  :class:`~lieshape.errors.NumericalError`: a factorisation or solver failed; the message says what to try);
- 130: interrupted.
"""

from __future__ import annotations

import argparse
import sys
import warnings

from ..errors import LieshapeError, NumericalError
from . import affine, batch, bench, compare, deform, gui, meshes, render, transfer
from .options import HelpFormatter, add_progress_options, progress_mode

EXIT_BAD_INPUT = 2
EXIT_NUMERICAL = 3


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message):  # one line, exit 2 (argparse's default prints usage too)
        self.exit(2, f"lieshape: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="lieshape",
        description="Deform, interpolate, morph and transfer deformations between triangle and tet meshes with a "
        "Lie-group representation of every "
        "element. Bad input: one line on stderr, exit code 2, nothing half-written (a numerical failure: exit code 3).",
    )
    from .. import __version__

    parser.add_argument("--version", action="version", version=f"lieshape {__version__}")
    add_progress_options(parser)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    affine.register(sub)
    meshes.register(sub)
    deform.register(sub)
    transfer.register(sub)
    compare.register(sub)
    render.register(sub)
    gui.register(sub)
    bench.register(sub)
    batch.register(sub)
    for command in _subparsers(parser):  # also after the subcommand: lieshape transfer ... --quiet
        add_progress_options(command, suppress=True)
    return parser


def _subparsers(parser: argparse.ArgumentParser) -> list[argparse.ArgumentParser]:
    """Every subcommand's parser (``affine interpolate``, ``batch transfer`` ... included), depth first."""
    out = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for p in dict.fromkeys(action.choices.values()):
                out.append(p)
                out += _subparsers(p)
    return out


_DEFAULT_SHOWWARNING = warnings.showwarning


def _one_line_warning(message, category, filename, lineno, file=None, line=None):
    from ..io.progress import reporter

    if file is None:
        reporter().note(f"lieshape: warning: {message}")  # above the progress bars, when there are some
    else:
        print(f"lieshape: warning: {message}", file=file)


def main(argv=None) -> int:
    with warnings.catch_warnings():
        if warnings.showwarning is _DEFAULT_SHOWWARNING:  # not when a caller (e.g. pytest) records warnings
            warnings.showwarning = _one_line_warning  # repairs and other notices: one line, no source excerpt
        return _main(argv)


def _main(argv) -> int:
    from ..io.progress import TqdmReporter, reporting, wanted

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        show = wanted(progress_mode(args))
        with reporting(TqdmReporter() if show else None):
            return int(args.func(args) or 0)
    except NumericalError as exc:
        print(f"lieshape: error: numerical failure: {exc}", file=sys.stderr)
        return EXIT_NUMERICAL
    except LieshapeError as exc:
        print(f"lieshape: error: {exc}{_repair_hint(args, exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("lieshape: interrupted", file=sys.stderr)
        return 130


def _repair_hint(args, exc: LieshapeError) -> str:
    """For a mesh refused for problems that repairing fixes: how to ask for the repair in this command."""
    from ..io.validate import MeshValidationError

    if not (isinstance(exc, MeshValidationError) and exc.repairable):
        return ""
    if hasattr(args, "repair") and not args.repair:
        return " (--repair drops or flips them and says what it changed)"
    if getattr(args, "command", None) == "batch":
        return " (repair: true in the manifest drops or flips them)"
    return ""


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
