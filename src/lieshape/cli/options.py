"""Command-line options whose values are method names: choices and ``--help`` from ``lieshape.registry``."""

from __future__ import annotations

from ..registry import Registry


def add_method_option(p, flag: str, registry: Registry, default: str, what: str | None = None) -> None:
    """Add ``flag`` to parser ``p`` with the registered names as its choices and their descriptions as its help."""
    what = what or f"{registry.kind} {registry.noun}"
    text = f"{what} (default {default}). {registry.help()}".replace("%", "%%")  # argparse formats help with %
    p.add_argument(flag, choices=registry.names, default=default, help=text)
