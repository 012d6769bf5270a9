"""``lieshape gui`` (placeholder: being written)."""

from __future__ import annotations


def register(sub) -> None:
    """Add the ``gui`` subcommand (not yet available)."""
