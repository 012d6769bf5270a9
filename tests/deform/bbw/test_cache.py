"""Weights cached on disk (lieshape.deform.bbw.cache): one file per (method, mesh, handle sets), reused, and
recomputed when corrupt."""

from __future__ import annotations

import numpy as np
import pytest

import lieshape.deform.bbw as bbw
from _bbw import MESHES, three_patches
from lieshape.deform.bbw import bbw_dual, biharmonic_dual


def test_cache(tmp_path, monkeypatch):
    V, F = MESHES["bar"]()
    hs = three_patches(V, F)
    W1 = bbw_dual(V, F, hs, cache_dir=tmp_path)
    files = list(tmp_path.iterdir())
    assert len(files) == 1 and files[0].name.startswith("bbw_dual-") and files[0].suffix == ".npz"
    monkeypatch.setattr(bbw, "_bbw", lambda *a: pytest.fail("cache not used"))
    W2 = bbw_dual(V, F, [h[::-1] for h in hs], cache_dir=tmp_path)  # same sets, other order: same key
    assert np.array_equal(W1, W2)
    assert len(list(tmp_path.iterdir())) == 1
    with np.load(files[0]) as z:
        assert np.array_equal(z["W"], W1)
    monkeypatch.undo()
    biharmonic_dual(V, F, hs, cache_dir=tmp_path)  # another method: another file
    bbw_dual(V, F, hs[:2], cache_dir=tmp_path)  # other handles: another file
    assert len(list(tmp_path.iterdir())) == 3
    files[0].write_bytes(b"garbage")  # a corrupt file is recomputed and replaced
    assert np.array_equal(bbw_dual(V, F, hs, cache_dir=tmp_path), W1)
