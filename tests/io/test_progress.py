"""Progress for long work: one API (stages, counted loops with ETA) that goes to the reporter installed, or nowhere."""

import contextlib
import io

import numpy as np
import pytest

import lieshape.deform.bbw as wmod
from lieshape.errors import LieshapeError
from lieshape.io.progress import (
    Reporter,
    TqdmReporter,
    counter,
    progress,
    reporter,
    reporting,
    stage,
    status,
    wanted,
)
from lieshape.shapes import bar


class Recorder(Reporter):
    """Records what the library reports: ("stage", name) and ("count", desc, total, done)."""

    def __init__(self):
        self.events = []

    def stage(self, name):
        self.events.append(("stage", name))

    @contextlib.contextmanager
    def counter(self, total, desc, unit):
        done = [0]

        def update(n=1, text=""):
            done[0] += n

        yield update
        self.events.append(("count", desc, total, done[0]))


def test_nothing_is_reported_without_a_reporter(capsys):
    stage("ignored")
    assert list(progress([1, 2, 3], desc="x")) == [1, 2, 3]
    with counter(5, "y") as update:
        update(5)
    assert reporter().__class__ is Reporter
    assert capsys.readouterr().err == ""


def test_stages_and_counts_go_to_the_installed_reporter():
    rec = Recorder()
    with reporting(rec):
        stage("reading")
        assert sum(progress(range(4), desc="frames", unit="frame")) == 6
        with status("solving") as tick:
            tick("1")
            tick("2")
    assert rec.events == [("stage", "reading"), ("count", "frames", 4, 4), ("count", "solving", None, 2)]
    assert reporter().__class__ is Reporter  # uninstalled after the block


def test_tqdm_reporter_writes_stage_names_counts_and_eta():
    out = io.StringIO()
    with reporting(TqdmReporter(out)):
        stage("marker weights")
        stage("matching faces")
        list(progress(range(3), desc="transfer", unit="frame"))
        reporter().note("lieshape: warning: a note")
    text = out.getvalue()
    assert "marker weights: 00:00" in text and "matching faces" in text
    assert "transfer: 100%" in text and "3/3" in text and "<00:00" in text  # count, and the ETA column
    assert "lieshape: warning: a note" in text


def test_wanted_follows_the_mode_the_environment_and_the_terminal(monkeypatch):
    class Tty(io.StringIO):
        def isatty(self):
            return True

    monkeypatch.delenv("LIESHAPE_PROGRESS", raising=False)
    assert wanted(None, Tty()) and not wanted(None, io.StringIO())
    assert wanted("always", io.StringIO()) and not wanted("never", Tty())
    monkeypatch.setenv("LIESHAPE_PROGRESS", "never")
    assert not wanted(None, Tty()) and wanted("always", io.StringIO())
    monkeypatch.setenv("LIESHAPE_PROGRESS", "always")
    assert wanted(None, io.StringIO())
    monkeypatch.setenv("LIESHAPE_PROGRESS", "sometimes")
    with pytest.raises(LieshapeError, match="LIESHAPE_PROGRESS"):
        wanted(None)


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


def test_the_deformer_reports_its_stages():
    from lieshape.deform.deformer import Deformer

    V, F = bar(segments=(12, 2, 2))
    z = V[F].mean(axis=1)[:, 2]
    rec = Recorder()
    with reporting(rec):
        Deformer(V, F, [np.flatnonzero(z < 0.2), np.flatnonzero(z > 3.8)], "biharmonic")
    names = [e[1] for e in rec.events if e[0] == "stage"]
    assert names[0].startswith("handle weights (biharmonic, 2 handles") and names[1].startswith("factorising")
