"""What the app adds to viser's page: a small script (served inside the page: :class:`.guard.OriginGuard` adds it)
for what viser has no hook for.

- Enter in a panel field presses the button that applies it (viser has hotkeys for commands, not for fields). The
  fields and buttons are named by their labels, ``{field label: button label}``; the button is looked up in the
  field's own tab and pressed a moment later, after viser (which sends a typed value at most every 50 ms) has sent
  the value just typed.
- Ctrl+drag on the 3D view draws a lasso (the camera does not move); on release its points, as fractions of the
  canvas (0 to 1, (0, 0) top left like viser's box), are typed into the field labelled ``lasso_field`` as JSON,
  which the server reads (:meth:`.deform_tab.DeformTab._on_lasso`).
"""

from __future__ import annotations

import json

PRESS_DELAY_MS = 150  #: wait before pressing: longer than viser's 50 ms throttle of typed values

_TEMPLATE = """<script>
(() => {
  const BUTTONS = %(buttons)s;
  const LASSO = %(lasso)s;
  const labelOf = (input) => {
    for (let node = input.parentElement; node; node = node.parentElement) {
      const found = node.querySelector("label");
      if (found) return found.textContent.trim();
    }
    return null;
  };
  document.addEventListener("keydown", (ev) => {
    if (ev.key !== "Enter" || ev.isComposing || ev.shiftKey || ev.ctrlKey || ev.altKey || ev.metaKey) return;
    const input = ev.target;
    if (!(input instanceof HTMLInputElement)) return;
    const target = BUTTONS[labelOf(input)];
    if (target === undefined) return;
    const scope = input.closest('[role="tabpanel"]') || document;
    const button = Array.from(scope.querySelectorAll("button")).find((b) => b.textContent.trim() === target);
    if (!button) return;
    ev.preventDefault();
    setTimeout(() => button.click(), %(delay)d);
  }, true);

  let lasso = null, swallowClick = false;
  const NS = "http://www.w3.org/2000/svg";
  window.addEventListener("pointerdown", (ev) => {
    if (LASSO === null || !(ev.ctrlKey || ev.metaKey) || ev.button !== 0) return;
    if (!(ev.target instanceof HTMLCanvasElement)) return;
    ev.preventDefault();
    ev.stopPropagation();
    const svg = document.createElementNS(NS, "svg");
    svg.setAttribute("style", "position:fixed;left:0;top:0;width:100vw;height:100vh;pointer-events:none;z-index:9999");
    const line = document.createElementNS(NS, "polyline");
    line.setAttribute("style", "fill:rgba(255,215,60,0.15);stroke:#ffd73c;stroke-width:2");
    svg.appendChild(line);
    document.body.appendChild(svg);
    const view = document.querySelector("canvas[data-engine]") || ev.target;  // three.js's canvas: the camera's
    lasso = { rect: view.getBoundingClientRect(), points: [[ev.clientX, ev.clientY]], svg, line };
  }, true);
  window.addEventListener("pointermove", (ev) => {
    if (lasso === null) return;
    ev.stopPropagation();
    lasso.points.push([ev.clientX, ev.clientY]);
    lasso.line.setAttribute("points", lasso.points.map((p) => p.join(",")).join(" "));
  }, true);
  window.addEventListener("pointerup", (ev) => {
    if (lasso === null) return;
    ev.stopPropagation();
    const { rect, points, svg } = lasso;
    lasso = null;
    svg.remove();
    swallowClick = true;
    setTimeout(() => { swallowClick = false; }, 300);
    if (points.length < 3) return;
    const field = Array.from(document.querySelectorAll("input")).find((i) => labelOf(i) === LASSO);
    if (!field) return;
    const norm = points.map(([x, y]) => [+((x - rect.left) / rect.width).toFixed(5),
                                         +((y - rect.top) / rect.height).toFixed(5)]);
    const setter = Object.getOwnPropertyDescriptor(HTMLInputElement.prototype, "value").set;
    setter.call(field, JSON.stringify(norm));
    field.dispatchEvent(new Event("input", { bubbles: true }));
  }, true);
  window.addEventListener("click", (ev) => {
    if (!swallowClick) return;
    swallowClick = false;
    ev.preventDefault();
    ev.stopPropagation();
  }, true);
})();
</script>"""


def page_script(enter_buttons: dict[str, str], lasso_field: str | None = None) -> str:
    """The ``<script>`` element for the page: Enter in the field labelled KEY presses the button VALUE; with
    ``lasso_field``, Ctrl+drag draws a lasso whose points go into that field."""

    def js(value) -> str:
        return json.dumps(value).replace("</", "<\\/")

    return _TEMPLATE % {"buttons": js(dict(enter_buttons)), "lasso": js(lasso_field), "delay": PRESS_DELAY_MS}
