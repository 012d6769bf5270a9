"""Memory guards (io.budget): the limit, the refusal with the estimate, and the commands that use it."""

from __future__ import annotations

import psutil
import pytest

from lieshape.errors import LieshapeError
from lieshape.io.budget import available_memory, check_memory, gib


def test_available_memory_is_psutil_capped_by_the_variable(monkeypatch):
    monkeypatch.delenv("LIESHAPE_MEMORY_LIMIT", raising=False)
    free = psutil.virtual_memory().available
    assert 0.5 * free <= available_memory() <= 2 * free  # memory moves between the two readings; same order
    monkeypatch.setenv("LIESHAPE_MEMORY_LIMIT", "1e6")
    assert available_memory() == 1_000_000
    monkeypatch.setenv("LIESHAPE_MEMORY_LIMIT", "lots")
    with pytest.raises(LieshapeError, match="LIESHAPE_MEMORY_LIMIT"):
        available_memory()


def test_check_memory_refuses_with_the_estimate(monkeypatch):
    monkeypatch.setenv("LIESHAPE_MEMORY_LIMIT", str(2 * 2**30))
    check_memory(2**30, "a job", "make it smaller")
    with pytest.raises(LieshapeError, match=r"a job needs about 3.0 GiB of memory, 2.0 GiB available: make it"):
        check_memory(3 * 2**30, "a job", "make it smaller")


def test_gib():
    assert gib(1.5 * 2**30) == "1.5 GiB" and gib(300 * 2**20) == "300 MiB"


def test_spline_guard_uses_the_limit(monkeypatch, tmp_path, capsys):
    import numpy as np

    from lieshape.cli.main import main

    np.save(tmp_path / "k.npy", np.tile(np.eye(4), (2, 1, 1)))
    argv = ["affine", "spline", str(tmp_path / "k.npy"), "--samples", "1000", "-o", str(tmp_path / "o.npy")]
    monkeypatch.setenv("LIESHAPE_MEMORY_LIMIT", "100000")  # 1000 samples of one map: ~0.7 MB estimated
    assert main(argv) == 2
    assert "needs about" in capsys.readouterr().err and not (tmp_path / "o.npy").exists()
    monkeypatch.setenv("LIESHAPE_MEMORY_LIMIT", "1e9")
    assert main(argv) == 0 and np.load(tmp_path / "o.npy").shape == (1000, 4, 4)
