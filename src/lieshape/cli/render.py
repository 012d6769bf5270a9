"""``lieshape render`` (placeholder: being written)."""

from __future__ import annotations


def register(sub) -> None:
    """Add the ``render`` subcommand (not yet available)."""
