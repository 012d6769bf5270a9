"""``lieshape transfer`` (placeholder: being written)."""

from __future__ import annotations


def register(sub) -> None:
    """Add the ``transfer`` subcommand (not yet available)."""
