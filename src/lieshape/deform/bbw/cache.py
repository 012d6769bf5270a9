"""Weights cached on disk, keyed by what determines them.

With ``cache_dir`` the result is stored as ``<method>-<sha256>.npz`` (arrays ``W`` (m, k) float64 and ``key``),
where the sha256 covers the method name, ``V`` and ``F`` (dtype, shape and bytes after conversion to float64 /
int64) and each handle's sorted unique element indices (so the order of a handle's elements does not matter);
written atomically and reused when present. An unreadable or stale file is recomputed and overwritten.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from ...errors import LieshapeError
from ...io.arrays import atomic_write, load_npz
from .problem import handle_arrays

__all__ = ["cache_key", "cached"]


def cache_key(V, F, handles, method: str) -> str:
    """The sha256 (hex) of the method name, V, F and the handles' sorted unique indices."""
    h = hashlib.sha256()
    h.update(f"lieshape-weights-v1:{method}\n".encode())
    for name, arr in (("V", np.ascontiguousarray(V, dtype=np.float64)), ("F", np.ascontiguousarray(F, dtype=np.int64))):
        h.update(f"{name}{arr.shape}\n".encode())
        h.update(arr.tobytes())
    h.update(f"k={len(handles)}\n".encode())
    for hd in handles:
        hd = np.unique(np.asarray(hd).reshape(-1).astype(np.int64))
        h.update(f"h{len(hd)}\n".encode())
        h.update(hd.tobytes())
    return h.hexdigest()


def cached(V, F, handles, method: str, cache_dir, compute) -> np.ndarray:
    """``compute()``, or the weights stored for (V, F, handles, method) under ``cache_dir`` (None: no cache)."""
    if cache_dir is None:
        return compute()
    hs = handle_arrays(handles)
    key = cache_key(V, F, hs, method)
    path = Path(cache_dir) / f"{method}-{key}.npz"
    m = len(np.asarray(F))
    if path.is_file():
        try:
            z = load_npz(path)
            W, stored = z["W"], str(z["key"])
            if stored == key and W.shape == (m, len(hs)) and np.isfinite(W).all():
                return W
        except (LieshapeError, KeyError):
            pass  # unreadable, truncated or stale: recompute and overwrite
    W = compute()

    def write(tmp):
        with open(tmp, "wb") as fh:
            np.savez(fh, W=W, key=np.array(key))

    atomic_write(path, write)
    return W
