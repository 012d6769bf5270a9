"""``lieshape`` — the command line. Errors are one line on stderr and nothing half-written; exit codes:

- 0: done;
- 2: bad input (``lieshape: error: ...``, any :class:`~lieshape.errors.LieshapeError`, and bad arguments), or an
  optional extra the command needs is not installed (the line says which: ``pip install 'lieshape[render]'``);
- 3: numerical failure on valid input (``lieshape: error: numerical failure: ...``,
  :class:`~lieshape.errors.NumericalError`: a factorisation or solver failed; the message says what to try);
- 130: interrupted (SIGINT, Ctrl+C: ``lieshape: interrupted``); 143: terminated (SIGTERM: ``lieshape: terminated``).

Outputs (``cli.outputs``, ``io.staging``): every output path a command is given is checked before any work; the
command then runs in one output transaction, so its outputs are put in place together at the end, or, on any
error or signal before that, none is and the staging names are removed. A signal that arrives while the outputs are
being renamed into place is taken once they all are. Any OSError (disk full, permission denied) is one line, exit 2.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import sys
import threading
import warnings

from ..errors import LieshapeError, NumericalError
from . import affine, batch, bench, compare, deform, gui, meshes, render, transfer
from .options import HelpFormatter, add_progress_options, progress_mode

EXIT_BAD_INPUT = 2
EXIT_NUMERICAL = 3
EXIT_INTERRUPTED = 130  # 128 + SIGINT
EXIT_TERMINATED = 143  # 128 + SIGTERM


class Terminated(KeyboardInterrupt):
    """Raised by the SIGTERM handler: unwinds like Ctrl+C, so every clean-up (staging, temporary files) runs."""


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
        with _sigterm_raises(), reporting(TqdmReporter() if show else None):
            return _run(args)
    except NumericalError as exc:
        print(f"lieshape: error: numerical failure: {exc}", file=sys.stderr)
        return EXIT_NUMERICAL
    except LieshapeError as exc:
        print(f"lieshape: error: {exc}{_repair_hint(args, exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:
        print(f"lieshape: error: {os_error_line(exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Terminated:
        print("lieshape: terminated", file=sys.stderr)
        return EXIT_TERMINATED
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
        return EXIT_INTERRUPTED


def _run(args) -> int:
    """Check the command's output paths, then run it in one output transaction (none for ``staged=False``)."""
    from ..io.staging import transaction
    from .outputs import check_outputs

    outputs = getattr(args, "outputs", None)
    if outputs is not None:
        check_outputs(outputs(args))
    if not getattr(args, "staged", True):
        return int(args.func(args) or 0)
    with transaction():
        return int(args.func(args) or 0)


def os_error_line(exc: OSError) -> str:
    """``PATH: what went wrong`` for an OSError (``exc.filename`` when it has one), e.g. ``out/a.obj: no space
    left on device``."""
    what = (exc.strerror or str(exc) or type(exc).__name__).rstrip(".")
    what = what[:1].lower() + what[1:]
    if exc.filename is not None:
        where = os.fsdecode(exc.filename)
        if exc.filename2 is not None:
            where += f" -> {os.fsdecode(exc.filename2)}"
        return f"{where}: {what}"
    return what


@contextlib.contextmanager
def _sigterm_raises():
    """SIGTERM raises :class:`Terminated` while the command runs (main thread only; the old handler restored)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def terminated(signum, frame):
        raise Terminated()

    old = signal.signal(signal.SIGTERM, terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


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
