"""Command-line options shared by the subcommands: method names (choices and ``--help`` from ``lieshape.registry``),
the up axis, progress, the help formatting (defaults shown, examples epilog), and the bounded number types every
numeric option uses (:func:`count`, :func:`real`): a bad value is argparse's one line ``lieshape: error: argument
--samples: ...``, exit 2, before anything is read."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable

from ..registry import Registry

EXAMPLES = "example"  # how every examples epilog starts (kept as written by HelpFormatter)


class HelpFormatter(argparse.HelpFormatter):
    """The examples epilog kept as written (descriptions wrapped as usual); every option's help ends with its
    default when it has one (not None / False) and the help does not already say it."""

    def _fill_text(self, text, width, indent):
        if text.startswith(EXAMPLES):
            return "".join(indent + line for line in text.splitlines(keepends=True))
        return super()._fill_text(text, width, indent)

    def _get_help_string(self, action):
        text = action.help or ""
        default = action.default
        if (
            action.option_strings
            and default not in (None, False, argparse.SUPPRESS)
            and "default" not in text
            and "%(default)" not in text
        ):
            shown = " ".join(map(str, default)) if isinstance(default, (list, tuple)) else "%(default)s"
            text += f" (default: {shown})"
        return text


def examples(*lines: str) -> str:
    """The epilog of a subcommand's help: its example command lines (each parsed by tests/cli/test_help.py); a
    line may hold ``\\`` + newline continuations."""
    body = "\n".join("  " + line.replace("\\\n", "\\\n      ") for line in lines)
    return EXAMPLES + ("s" if len(lines) > 1 else "") + ":\n" + body


def add_progress_options(p, suppress: bool = False) -> None:
    """``--quiet`` and ``--progress``, on the main parser and (``suppress``: no default that would overwrite the
    main parser's) after every subcommand."""
    default = argparse.SUPPRESS if suppress else None
    p.add_argument(
        "-q",
        "--quiet",
        action="store_true",
        default=argparse.SUPPRESS if suppress else False,
        help="no progress bars or stage lines on stderr",
    )
    p.add_argument(
        "--progress",
        choices=("auto", "always", "never"),
        default=default,
        help="stage names, counts and ETA on stderr: auto (default: when stderr is a terminal; $LIESHAPE_PROGRESS "
        "overrides it), always, never",
    )


def progress_mode(args) -> str | None:
    """``--progress`` when given, else ``never`` with ``--quiet``, else None (``$LIESHAPE_PROGRESS`` or auto)."""
    if getattr(args, "progress", None) is not None:
        return args.progress
    return "never" if getattr(args, "quiet", False) else None


MAX_COUNT = 2**53  #: the largest count any option takes (a size guard then says whether it fits in memory)
REAL_LIMIT = 1e15  #: default range of a real option: |x| <= 1e15
T_LIMIT = 1e4  #: interpolation times and morph weights: |t| <= 1e4, the range the interpolations are tested over


def count(low: int = 0, high: int = MAX_COUNT) -> Callable[[str], int]:
    """An argparse type: an integer in [low, high]; ``1e8`` is taken as 100000000, ``2.5``, ``nan``, ``1e400`` and
    ``99999999999999999999`` (above ``high``) are refused with the range.

    >>> count(1)("1e3"), count(0, 10)("7")
    (1000, 7)
    """

    def parse(text: str) -> int:
        t = text.strip()
        try:
            n = int(t) if len(t) <= 40 else None
        except ValueError:
            n = None
        if n is None:
            try:
                x = float(t)
            except ValueError:
                raise argparse.ArgumentTypeError(f"expected an integer, got {text[:40]!r}") from None
            if not math.isfinite(x) or x != int(x) or abs(x) > 2.0**63:
                raise argparse.ArgumentTypeError(f"expected an integer in [{low}, {high}], got {text[:40]!r}")
            n = int(x)
        if not low <= n <= high:
            raise argparse.ArgumentTypeError(f"expected an integer in [{low}, {high}], got {text[:40]}")
        return n

    parse.__name__ = "integer"  # argparse names the type in its messages
    return parse


def real(low: float = -REAL_LIMIT, high: float = REAL_LIMIT, open_low: bool = False) -> Callable[[str], float]:
    """An argparse type: a finite real in [low, high] (``(low, high]`` when ``open_low``); nan, inf and values
    outside are refused with the range.

    >>> real(0, 1)("0.25")
    0.25
    """

    def parse(text: str) -> float:
        try:
            x = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text[:40]!r}") from None
        inside = (low < x if open_low else low <= x) and x <= high
        if not math.isfinite(x) or not inside:
            lo = "(" if open_low else "["
            raise argparse.ArgumentTypeError(f"expected a finite number in {lo}{low:g}, {high:g}], got {text[:40]}")
        return x

    parse.__name__ = "number"
    return parse


def add_method_option(p, flag: str, registry: Registry, default: str, what: str | None = None) -> None:
    """Add ``flag`` to parser ``p`` with the registered names as its choices and their descriptions as its help."""
    what = what or (registry.kind if registry.noun in registry.kind else f"{registry.kind} {registry.noun}")
    text = f"{what} (default {default}). {registry.help()}".replace("%", "%%")  # argparse formats help with %
    p.add_argument(flag, choices=registry.names, default=default, help=text)


UP_METAVAR = "+y|-y|+z|-z|+x|-x"


def add_up_option(p, what: str = "the meshes' up axis") -> None:
    """Add ``--up``, the one spelling of the up axis for every command (``io.up_axis``); None: guess it."""
    p.add_argument(
        "--up",
        metavar=UP_METAVAR,
        help=f"{what} (default: guessed from the mesh, said in one line; write --up=-y for a minus). Pictures show "
        "it upward; glTF is written turned to y up, USD with its upAxis",
    )


def resolve_up(args, V, F) -> str:
    """The up axis of this command's meshes: ``--up`` (or a deprecated spelling: a note), else the guess from
    (V, F) (a note saying what was guessed). Resolved once per command; LieshapeError when bad. The notes are said
    by :func:`say_up_notes` once the outputs are written, so that bad input stays one line."""
    from ..io.up_axis import guess_up, parse_up

    if getattr(args, "resolved_up", None) is not None:
        return args.resolved_up
    text, legacy = getattr(args, "up", None), getattr(args, "preview_up", None)
    notes = []
    if text is None and legacy is not None:
        notes.append(f"note: --preview-up is deprecated: write --up {parse_up(legacy, '--preview-up')}")
        text = legacy
    elif text is not None and text.strip().lower() in ("x", "y", "z"):
        notes.append(f"note: --up {text} is deprecated: write --up {parse_up(text)}")
    if text is not None:
        up = parse_up(text, "--up")
    else:
        up, reason = guess_up(V, F)
        notes.append(f"up axis {up} (guessed: {reason}; --up sets it)")
    args.resolved_up, args.up_notes = up, notes
    return up


def say_up_notes(args) -> None:
    """Print the notes of :func:`resolve_up` (each one line on stderr, ``lieshape: ...``), once."""
    import sys

    for note in getattr(args, "up_notes", ()):
        print(f"lieshape: {note}", file=sys.stderr)
    args.up_notes = []


def time_value(text: str) -> float:
    """An argparse type for interpolation times, ``--range`` ends and morph weights: finite, |t| <= 1e4."""
    return real(-T_LIMIT, T_LIMIT)(text)


time_value.__name__ = "number"
