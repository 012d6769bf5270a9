"""Memory guards: a command estimates what it will hold in memory and refuses, before any work, when that is more
than the machine has available (``psutil.virtual_memory().available``; the environment variable
``LIESHAPE_MEMORY_LIMIT``, in bytes, lowers it, e.g. for tests or a shared machine).

The estimates are the sizes of the big arrays a command holds at once (outputs, frames kept for an animation,
subdivided keyframes) times a small factor for the temporaries made alongside; they are meant to catch a
``--samples 1e8`` or ``--turntable 100000`` before it swaps the machine, not to be exact.
"""

from __future__ import annotations

import os

from ..errors import LieshapeError

#: bytes per number of a JSON array output (text plus the Python list built to write it)
JSON_BYTES_PER_NUMBER = 80


def available_memory() -> int:
    """Bytes of memory available to a new allocation now (psutil), at most ``LIESHAPE_MEMORY_LIMIT`` when set."""
    import psutil

    avail = int(psutil.virtual_memory().available)
    limit = os.environ.get("LIESHAPE_MEMORY_LIMIT")
    if limit:
        try:
            avail = min(avail, int(float(limit)))
        except ValueError:
            raise LieshapeError(f"LIESHAPE_MEMORY_LIMIT: expected a number of bytes, got {limit!r}") from None
    return avail


def gib(nbytes: float) -> str:
    """``nbytes`` in words: ``'12.3 GiB'``, ``'450 MiB'``; beyond 1 PiB as a power of ten.

    >>> gib(3 * 2**30), gib(5 * 2**20), gib(2.0**70)
    ('3.0 GiB', '5 MiB', '1.2e+21 bytes')
    """
    if nbytes >= 2**50:
        return f"{nbytes:.2g} bytes"
    if nbytes >= 2**30:
        return f"{nbytes / 2**30:.1f} GiB"
    return f"{nbytes / 2**20:.0f} MiB"


def check_memory(nbytes: float, what: str, hint: str) -> None:
    """Refuse (LieshapeError, one line) when ``nbytes``, the estimate for ``what``, exceeds the available memory:
    ``<what> needs about 25.6 GiB of memory, 7.1 GiB available: <hint>``."""
    avail = available_memory()
    if nbytes > avail:
        raise LieshapeError(f"{what} needs about {gib(nbytes)} of memory, {gib(avail)} available: {hint}")


def sequence_export_bytes(frames: int, vertices: int) -> float:
    """The estimate for an animation export (``--glb`` / ``--usd``) of ``frames`` frames of ``vertices`` vertices:
    every frame is kept (float64) and written with its float32 positions and normals (about 40 bytes a vertex a
    frame, beside the 24 of the frame itself)."""
    return float(frames) * float(vertices) * 64.0
