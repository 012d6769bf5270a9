"""Questions the page asks before it destroys something: a modal with one button per answer.

:func:`ask` opens the modal in the asking client's page (a viser modal is per client); each answer's callback runs
guarded (its errors become messages) after the modal is closed. Without a client (a script calling a tab's
callback) there is nobody to ask: ``unattended`` names the answer taken, or the call is refused.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence

from ..errors import LieshapeError

Answer = tuple[str, Callable[[], None] | None]  # (button label, what it does; None: nothing, e.g. Cancel)


class Question:
    """An open modal (``answers``: the labels offered); ``answer(label)`` does what a click on that button does."""

    def __init__(self, title: str, answers: Sequence[Answer], guard: Callable):
        self.title = title
        self._answers = dict(answers)
        self.answers = tuple(self._answers)
        self._guard = guard
        self._lock = threading.Lock()
        self.modal = None
        self.chosen: str | None = None

    def answer(self, label: str) -> None:
        with self._lock:
            if self.chosen is not None:
                return  # a second click on a closing modal
            self.chosen = label
            if self.modal is not None:
                self.modal.close()
        fn = self._answers[label]
        if fn is not None:
            self._guard(self.title)(lambda event=None: fn())()


def ask(app, client, title: str, body: str, answers: Sequence[Answer], unattended: str | None = None) -> Question:
    """Ask ``client`` (``body`` in markdown) with one button per answer. ``app.questions`` keeps the last question
    asked (for scripts and tests). ``unattended``: the answer taken when there is no client (None: refuse)."""
    q = Question(title, answers, app.guard)
    app.questions = getattr(app, "questions", [])[-9:] + [q]
    if client is None:
        if unattended is None:
            raise LieshapeError(f"{title}: needs an answer in the page")
        q.answer(unattended)
        return q
    with client.gui.add_modal(title) as modal:
        client.gui.add_markdown(body)
        for label in q.answers:
            button = client.gui.add_button(label, color="red" if label.startswith(("Overwrite", "Drop")) else None)
            button.on_click(lambda event, label=label: q.answer(label))
    q.modal = modal
    return q


def confirm_overwrite(app, client, path, write: Callable[[], None], what: str = "file") -> Question | None:
    """``write()`` now when nothing is at ``path``; else ask first (Overwrite / Cancel). Returns the question, or
    None when none was needed."""
    from pathlib import Path

    p = Path(path)
    if not p.exists():
        write()
        return None
    return ask(
        app,
        client,
        f"Overwrite {p.name}?",
        f"`{p.resolve()}` exists. Replace this {what}?",
        [("Overwrite", write), ("Cancel", None)],
    )
