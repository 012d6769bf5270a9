"""The page's questions: one answer per question (a second click does nothing), answers run guarded, no page
means no question (refused, or the named unattended answer)."""

from __future__ import annotations

import pytest

from _gui_client import FakeClient
from lieshape.errors import LieshapeError
from lieshape.gui.dialogs import ask, confirm_overwrite
from lieshape.shapes import bar


@pytest.fixture(scope="module")
def app():
    from lieshape.gui.app import GuiApp

    app = GuiApp(*bar(segments=(2, 1, 1)), port=0, transfer=None)
    yield app
    app.stop()


def test_one_answer_per_question(app):
    done = []
    q = ask(app, FakeClient(app), "Sure?", "body", [("Yes", lambda: done.append(1)), ("No", None)])
    assert q.answers == ("Yes", "No") and app.questions[-1] is q and not q.modal.closed
    q.answer("Yes")
    q.answer("Yes")
    q.answer("No")
    assert done == [1] and q.chosen == "Yes" and q.modal.closed


def test_answers_run_guarded_and_unattended(app):
    def boom():
        raise LieshapeError("disk full")

    ask(app, FakeClient(app), "Write", "", [("Go", boom)]).answer("Go")
    assert app.message == "Write failed: disk full"
    with pytest.raises(LieshapeError, match="needs an answer in the page"):
        ask(app, None, "Overwrite x?", "", [("Overwrite", boom), ("Cancel", None)])
    assert ask(app, None, "Q", "", [("A", None), ("B", None)], unattended="B").chosen == "B"


def test_confirm_overwrite_writes_new_files_at_once(app, tmp_path):
    written = []
    assert confirm_overwrite(app, None, tmp_path / "new.obj", lambda: written.append(1)) is None and written == [1]
    (tmp_path / "old.obj").write_text("x")
    q = confirm_overwrite(app, FakeClient(app), tmp_path / "old.obj", lambda: written.append(2))
    assert q.title == "Overwrite old.obj?" and written == [1]
    q.answer("Overwrite")
    assert written == [1, 2]
