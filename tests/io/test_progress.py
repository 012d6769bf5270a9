"""Progress shown for long work: bars over known items, a counter for iterations of unknown number."""

import contextlib

import numpy as np

import lieshape.deform.bbw as wmod
from lieshape.io.progress import progress, status
from lieshape.shapes import bar


def test_status_counts_on_stderr_only_when_shown(capsys):
    with status("solving", unit="solve", show=True) as tick:
        tick("3 entries")
        tick("7 entries")
    err = capsys.readouterr().err
    assert "solving" in err and "7 entries" in err
    with status("quiet", show=False) as tick:
        tick("nothing")
    assert capsys.readouterr().err == ""
    assert progress([1, 2], show=False) == [1, 2]


def test_bbw_ticks_once_per_solve(monkeypatch):
    said = []

    @contextlib.contextmanager
    def recorder(desc, **kw):
        said.append(desc)
        yield said.append

    monkeypatch.setattr(wmod, "status", recorder)
    V, F = bar(segments=(30, 4, 4))
    C = V[F].mean(axis=1)
    hs = [np.argsort(np.linalg.norm(C - p, axis=1))[:2] for p in ([1, 0.5, 0], [1, 0.5, 2], [1, 0.5, 4])]
    wmod.bbw_dual(V, F, hs, solver="dual-active-set")
    assert said[0].startswith("BBW weights") and len(said) > 3
    assert all(t.startswith("dual active set:") for t in said[1:])
