"""The page's Enter key: a small script, served inside the app's page (:class:`.guard.OriginGuard` adds it), that
makes Enter in a panel field press the button that applies it (viser has hotkeys for commands, not for fields).

The fields and buttons are named by their labels, ``{field label: button label}``; the button is looked up in the
field's own tab and pressed a moment later, after viser (which sends a typed value at most every 50 ms) has sent
the value just typed.
"""

from __future__ import annotations

import json

PRESS_DELAY_MS = 150  #: wait before pressing: longer than viser's 50 ms throttle of typed values

_TEMPLATE = """<script>
(() => {
  const BUTTONS = %(buttons)s;
  document.addEventListener("keydown", (ev) => {
    if (ev.key !== "Enter" || ev.isComposing || ev.shiftKey || ev.ctrlKey || ev.altKey || ev.metaKey) return;
    const input = ev.target;
    if (!(input instanceof HTMLInputElement)) return;
    let node = input.parentElement, label = null;
    while (node && label === null) {
      const found = node.querySelector("label");
      if (found) label = found.textContent.trim();
      node = node.parentElement;
    }
    const target = label === null ? undefined : BUTTONS[label];
    if (target === undefined) return;
    const scope = input.closest('[role="tabpanel"]') || document;
    const button = Array.from(scope.querySelectorAll("button")).find((b) => b.textContent.trim() === target);
    if (!button) return;
    ev.preventDefault();
    setTimeout(() => button.click(), %(delay)d);
  }, true);
})();
</script>"""


def enter_script(buttons: dict[str, str]) -> str:
    """The ``<script>`` element for the page: Enter in the field labelled KEY presses the button VALUE."""
    text = json.dumps(dict(buttons)).replace("</", "<\\\\/")
    return _TEMPLATE % {"buttons": text, "delay": PRESS_DELAY_MS}
