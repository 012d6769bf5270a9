"""Command-line options whose values are method names: choices and ``--help`` from ``lieshape.registry``."""

from __future__ import annotations

from ..registry import Registry


def add_method_option(p, flag: str, registry: Registry, default: str, what: str | None = None) -> None:
    """Add ``flag`` to parser ``p`` with the registered names as its choices and their descriptions as its help."""
    what = what or f"{registry.kind} {registry.noun}"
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
