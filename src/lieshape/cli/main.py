"""``lieshape`` — the command line. Errors are one line on stderr and nothing half-written; exit codes:

- 0: done;
- 2: bad input (``lieshape: error: ...``, any :class:`~lieshape.errors.LieshapeError`, and bad arguments), or an
  optional extra the command needs is not installed (the line says which: ``pip install 'lieshape[render]'``);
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

EXIT_BAD_INPUT = 2
EXIT_NUMERICAL = 3

# the packages of the optional extras (pyproject's [render] and [gui]): the core imports none of them
EXTRAS = {
    "pyvista": "render",
    "vtk": "render",
    "vtkmodules": "render",
    "matplotlib": "render",
    "mpl_toolkits": "render",
    "imageio_ffmpeg": "render",
    "viser": "gui",
}


class _Parser(argparse.ArgumentParser):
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
    return parser


_DEFAULT_SHOWWARNING = warnings.showwarning


def _one_line_warning(message, category, filename, lineno, file=None, line=None):
    print(f"lieshape: warning: {message}", file=sys.stderr if file is None else file)


def main(argv=None) -> int:
    with warnings.catch_warnings():
        if warnings.showwarning is _DEFAULT_SHOWWARNING:  # not when a caller (e.g. pytest) records warnings
            warnings.showwarning = _one_line_warning  # repairs and other notices: one line, no source excerpt
        return _main(argv)


def _main(argv) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except NumericalError as exc:
        print(f"lieshape: error: numerical failure: {exc}", file=sys.stderr)
        return EXIT_NUMERICAL
    except LieshapeError as exc:
        print(f"lieshape: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except ModuleNotFoundError as exc:
        extra = EXTRAS.get((exc.name or "").partition(".")[0])
        if extra is None:
            raise
        print(
            f"lieshape: error: {args.command} needs {exc.name}, which is not installed: "
            f"pip install 'lieshape[{extra}]' (or 'lieshape[all]')",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("lieshape: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
