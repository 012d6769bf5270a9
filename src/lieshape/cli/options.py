"""Command-line options shared by the subcommands: method names (choices and ``--help`` from ``lieshape.registry``),
the up axis, progress, and the help formatting (defaults shown, examples epilog)."""

from __future__ import annotations

import argparse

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
