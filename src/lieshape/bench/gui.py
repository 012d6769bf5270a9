"""``lieshape bench gui``: how live the browser app feels, measured in headless Chromium (software WebGL).

For the bundled bar (2.4k faces) and the 86k-face armadillo (../shared/data/meshes, skipped when missing), with
one or two fixed handles and one moving handle whose weights are computed before the page opens:

- ``first_visible_s``: page open to the mesh on the screen (the first frame showing 90 % of the coloured pixels
  of the settled first picture); ``ready_s``: page open to the status line saying "ready".
- ``apply540_s``: a 540 degree rotation typed into the panel, "Apply motion" clicked, until the screen settles.
- ``drag_ms_median`` / ``drag_ms_max``: one gizmo pose given to the server as the gizmo callback gives it
  (``session.set_pose`` then a refresh request), until the screen settles; ``--n`` such steps.
- ``stream_*``: the same poses at 30 per second for 2 s, as a drag sends them: ``stream_refreshes`` the server's
  refreshes (coalesced: latest pose wins), ``stream_frames`` changed pictures, ``stream_release_ms`` from the last
  pose until the screen settles (a flooded link or a backlog of stale poses shows here).
- ``undo_s``: "Undo" clicked (back before the drag), until the screen settles.
- ``update_kb``: what the server sent per pose while streaming (viser's messages, payload of their arrays).

The screen is watched inside the page: an init script keeps the WebGL drawing buffer and, on every animation
frame after WebGL drew, draws the 3D canvas down to 160x100 pixels and logs the wall-clock time that read
finished (it waits for the frame to be drawn) of each frame that differs from
the last one logged (a pixel by more than 6 levels summed over its channels: rendering noise is below), with
its share of coloured (saturated) pixels and the canvas' opacity. "Settles": no change for 1 s; the time
of a change is that of the first frame from which on the picture shows 90 % of the change (counted in pixels that
differ from the settled picture). Software WebGL on a
shared machine: read the times as upper bounds, compare figures measured in one run.
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from ..errors import LieshapeError

W, H = 1280, 800
QUIET_S = 1.0  # the screen has settled after this long without a change
TOLERANCE = 16  # pixels of the 160x100 sample (0.1 %): smaller changes are not counted as pictures
SETTLED = 0.1  # a picture has settled when it differs from the final one by at most this share of the change
TIMEOUT_S = 180.0

SAMPLER_JS = """
(() => {
  const getContext = HTMLCanvasElement.prototype.getContext;
  HTMLCanvasElement.prototype.getContext = function (type, attrs) {
    if (type === "webgl" || type === "webgl2") attrs = Object.assign({}, attrs || {}, {preserveDrawingBuffer: true});
    return getContext.call(this, type, attrs);
  };
  // reading the canvas back stalls the page: read it only after WebGL drew (viser renders on demand)
  let drew = false;
  for (const proto of [WebGLRenderingContext.prototype, WebGL2RenderingContext.prototype]) {
    for (const name of ["drawElements", "drawArrays", "drawElementsInstanced", "drawArraysInstanced",
                        "drawRangeElements"]) {
      const draw = proto[name];
      if (!draw) continue;
      proto[name] = function (...args) { drew = true; return draw.apply(this, args); };
    }
  }
  window.__lsFrames = [];
  window.__lsImages = [];
  window.__lsReady = null;
  const differ = (a, b) => {
    let n = 0;
    for (let i = 0; i < a.length; i += 4)
      if (Math.abs(a[i] - b[i]) + Math.abs(a[i + 1] - b[i + 1]) + Math.abs(a[i + 2] - b[i + 2]) > 6) n++;
    return n;
  };
  // the earliest frame after `since` from which on every frame is within `share` of the change of the picture
  // (the last frame before `since` against the last one), or within `floor` pixels of the last one
  window.__lsSettledAt = (since, share, floor) => {
    const F = window.__lsFrames, I = window.__lsImages, n = F.length;
    if (!n) return null;
    let before = n - 1;
    while (before > 0 && F[before][0] > since) before--;
    const tol = Math.max(floor, share * (I[before] ? differ(I[before], I[n - 1]) : 0));
    let t = F[n - 1][0];
    for (let j = n - 2; j > before && I[j]; j--) {
      if (F[j][2] !== F[n - 1][2] || F[j][3] !== F[n - 1][3] || differ(I[j], I[n - 1]) > tol) break;
      t = F[j][0];
    }
    return t;
  };

  const small = document.createElement("canvas");
  small.width = 160; small.height = 100;
  let ctx = null, kept = null, keptStyle = "";
  const tick = () => {
    let best = null;
    for (const c of document.querySelectorAll("canvas")) {
      if (!best || c.width * c.height > best.width * best.height) best = c;
    }
    const opacity = best ? parseFloat(best.style.opacity || "1") : 1;
    const style = best ? opacity.toFixed(2) + "/" + best.width : "";
    if (best && best.width > 0 && best.height > 0 && (drew || style !== keptStyle)) {
      drew = false;
      ctx = ctx || small.getContext("2d", {willReadFrequently: true});
      ctx.drawImage(best, 0, 0, 160, 100);
      const d = ctx.getImageData(0, 0, 160, 100).data;
      const done = Date.now();  // the read waited for the GPU to finish the frame: an upper bound of its time
      const changed = kept ? differ(d, kept) : d.length / 4;
      if (changed > 0 || style !== keptStyle) {
        let sat = 0;
        for (let i = 0; i < d.length; i += 4)
          if (Math.max(d[i], d[i + 1], d[i + 2]) - Math.min(d[i], d[i + 1], d[i + 2]) > 25) sat++;
        window.__lsFrames.push([done, sat / 16000, opacity, best.width, changed]);
        kept = new Uint8ClampedArray(d);
        keptStyle = style;
        window.__lsImages.push(kept);
        if (window.__lsImages.length > 400) window.__lsImages[window.__lsImages.length - 401] = null;
      }
    }
    requestAnimationFrame(tick);
  };
  requestAnimationFrame(tick);
  setInterval(() => {
    if (window.__lsReady === null && document.body && document.body.textContent.includes("· ready"))
      window.__lsReady = Date.now();
  }, 50);
})();
"""


def _cases():
    from ..shapes import bar

    V, F = bar(segments=(48, 6, 6))  # what ``lieshape gui`` opens without a mesh
    z = V[F].mean(axis=1)[:, 2]
    yield "bar", V, F, [np.flatnonzero(z < 0.05)], np.flatnonzero(z > 4.0 - 0.05)
    from .scenarios import armadillo

    case = armadillo()
    if case is not None:
        _, V, F, (left, right, head), _ = case
        yield "armadillo", V, F, [left, right], head


class _Screen:
    """The page's frame log (wall-clock ms of each changed frame, its coloured share)."""

    def __init__(self, page):
        self.page = page

    def frames(self) -> list:
        return self.page.evaluate("window.__lsFrames")

    def count(self) -> int:
        return self.page.evaluate("window.__lsFrames.length")

    def settle(self, since_ms: float, what: str, shown: bool = False) -> list:
        """Wait until a frame newer than ``since_ms`` came and nothing changed for QUIET_S (``shown``: and the
        canvas is opaque, which viser's page makes it once its lighting has loaded); the frames since."""
        end = time.monotonic() + TIMEOUT_S
        while time.monotonic() < end:
            last = self.page.evaluate("window.__lsFrames.length ? window.__lsFrames.at(-1) : [0, 0, 0, 0]")
            if last[0] > since_ms and time.time() * 1e3 - last[0] > QUIET_S * 1e3 and (not shown or last[2] > 0.9):
                return [f for f in self.frames() if f[0] > since_ms]
            time.sleep(0.05)
        raise LieshapeError(f"bench gui: the screen did not settle after {what} within {TIMEOUT_S:.0f} s")

    def settled_at(self, since_ms: float, what: str) -> float:
        """Milliseconds from ``since_ms`` to the frame from which on the screen shows 90 % of the change to its
        settled picture (differs from it in at most SETTLED of the pixels that changed, and at most TOLERANCE)."""
        self.settle(since_ms, what)
        return self.page.evaluate(f"window.__lsSettledAt({since_ms}, {SETTLED}, {TOLERANCE})") - since_ms


def _now_ms() -> float:
    return time.time() * 1e3


class _SendCounter:
    """Bytes of array payload and messages viser queues (all clients' buffers) while ``on``."""

    def __init__(self, server):
        self.bytes = 0
        self.messages = 0
        self.on = False
        handler = server._websock_server
        original = handler.queue_message

        def counting(message, original=original):
            if self.on:
                self.messages += 1
                self.bytes += _array_bytes(message)
            return original(message)

        handler.queue_message = counting


def _array_bytes(obj, depth: int = 0) -> int:
    if isinstance(obj, np.ndarray):
        return obj.nbytes
    if isinstance(obj, bytes):
        return len(obj)
    if depth > 4:
        return 0
    if isinstance(obj, dict):
        return sum(_array_bytes(v, depth + 1) for v in obj.values())
    if isinstance(obj, (list, tuple)):
        return sum(_array_bytes(v, depth + 1) for v in obj)
    if hasattr(obj, "__dict__"):
        return sum(_array_bytes(v, depth + 1) for v in vars(obj).values())
    return 0


def _rotation_wxyz(axis, angle_deg: float) -> np.ndarray:
    a = np.radians(angle_deg) / 2
    return np.array([np.cos(a), *(np.sin(a) * np.asarray(axis) / np.linalg.norm(axis))])


def measure_case(p, V, F, fixed, moving, steps: int, profile: Path) -> dict:
    """The figures of one mesh (see the module docstring); ``p``: a started sync Playwright."""
    from ..gui.app import GuiApp
    from ..gui.headless import free_port, launch, open_app, row_inputs

    app = GuiApp(V, F, name="bench", port=free_port(), transfer=None)
    out: dict = {}
    try:
        s = app.session
        for el in fixed:
            s.add_handle(el, fixed=True)
        k = s.add_handle(moving, fixed=False)
        app.handles_changed()
        t0 = time.perf_counter()
        if not app.wait_idle(TIMEOUT_S * 5):
            raise LieshapeError("bench gui: the weights took too long")
        out["setup_s"] = time.perf_counter() - t0
        counter = _SendCounter(app.server)
        ctx = launch(p, profile, W, H)
        try:
            ctx.add_init_script(SAMPLER_JS)
            t_open = _now_ms()
            page, _ = open_app(ctx, app, W, H, TIMEOUT_S, LieshapeError)
            screen = _Screen(page)
            frames = screen.settle(t_open, "opening the page", shown=True)
            final = frames[-1][1]
            shown = next(f for f in frames if f[1] >= 0.9 * final and f[2] > 0.9)
            out["first_visible_s"] = (shown[0] - t_open) / 1e3
            ready = page.evaluate("window.__lsReady")
            out["ready_s"] = (ready - t_open) / 1e3 if ready else float("nan")
            out["load_1min"] = _load()

            # --- a typed 540 degree rotation, applied by the button
            row_inputs(page, "Angle (deg)").first.fill("540")
            row_inputs(page, "Angle (deg)").first.press("Tab")
            deadline = time.monotonic() + TIMEOUT_S
            while app.deform_tab.angle_in.value != 540 and time.monotonic() < deadline:
                time.sleep(0.05)
            screen.settle(0, "typing the angle")
            t0 = _now_ms()
            page.get_by_role("button", name="Apply motion").click()
            out["apply540_s"] = screen.settled_at(t0, "applying 540 degrees") / 1e3

            # --- a drag, as the gizmo callback feeds it: checkpoint, then poses
            h = s.snapshot()[k]
            axis, base, pos = h.axis, h.angle_deg, h.center + h.translate
            s.checkpoint()
            step_ms = []
            for i in range(1, steps + 1):
                t0 = _now_ms()
                s.set_pose(_rotation_wxyz(axis, base + 3.0 * i), pos, index=k, undoable=False)
                app.deform_tab.request_refresh()
                step_ms.append(screen.settled_at(t0, "a gizmo pose"))
            out["drag_ms_median"] = statistics.median(step_ms)
            out["drag_ms_max"] = max(step_ms)

            # --- the same at 30 poses a second for 2 s
            sent: list[float] = []  # when each refresh had sent its update
            refresh = app.deform_tab.refresh

            def counted_refresh():
                refresh()
                sent.append(_now_ms())

            vars(app.deform_tab)["refresh"] = counted_refresh  # what the refresh requests call from now on
            counter.on = True
            t_start = _now_ms()
            base = s.snapshot()[k].angle_deg
            n_stream = 60
            for i in range(1, n_stream + 1):
                s.set_pose(_rotation_wxyz(axis, base + 2.0 * i), pos, index=k, undoable=False)
                app.deform_tab.request_refresh()
                time.sleep(1 / 30)
            t_last = _now_ms()
            out["stream_release_ms"] = screen.settled_at(t_last, "the streamed drag")
            counter.on = False
            del vars(app.deform_tab)["refresh"]
            frames = [f for f in screen.frames() if f[0] > t_start and f[4] > TOLERANCE]
            out["stream_poses"] = n_stream
            out["stream_refreshes"] = len(sent)
            out["stream_frames"] = len(frames)
            out["update_kb"] = counter.bytes / 1e3 / max(len(sent), 1)

            # --- undo: back before the drag
            t0 = _now_ms()
            page.get_by_role("button", name="Undo").click()
            out["undo_s"] = screen.settled_at(t0, "undo") / 1e3
            out["load_1min_end"] = _load()
        finally:
            ctx.close()
    finally:
        app.stop()
    return out


def _load() -> float:
    try:
        return float(Path("/proc/loadavg").read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return float("nan")


def bench_gui(n: int | None = None) -> dict:
    from ..gui.headless import CHROMIUM

    if not Path(CHROMIUM).exists():
        raise LieshapeError(f"bench gui: {CHROMIUM} not found (apt-get install chromium)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        raise LieshapeError("bench gui: needs the playwright package (pip install playwright)") from None
    steps = n or 8
    out: dict = {"viewport": f"{W}x{H}", "drag_steps": steps}
    with tempfile.TemporaryDirectory(prefix="lieshape-bench-gui-") as tmp, sync_playwright() as p:
        for name, V, F, fixed, moving in _cases():
            out[f"{name}_faces"] = len(F)
            figures = measure_case(p, V, F, fixed, moving, steps, Path(tmp) / name)
            out.update({f"{name}_{key}": value for key, value in figures.items()})
    return out
