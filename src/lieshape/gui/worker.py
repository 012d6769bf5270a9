"""A background thread that runs the latest request per key: live dragging sends many poses, only the newest one
is worth computing once the previous computation is done."""

from __future__ import annotations

import sys
import threading
import traceback
from collections import OrderedDict
from collections.abc import Callable


class LatestWorker:
    """``submit(key, fn)`` queues ``fn`` in place of any not yet started job of the same key; jobs run one at a
    time in a daemon thread, in order of first submission. An exception goes to ``on_error(exc)`` (default: the
    traceback on stderr) and the worker goes on."""

    def __init__(self, name: str = "lieshape-worker", on_error: Callable[[BaseException], None] | None = None):
        self._pending: OrderedDict[str, Callable[[], None]] = OrderedDict()
        self._cond = threading.Condition()
        self._busy = False
        self._stopped = False
        self.on_error = on_error
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def submit(self, key: str, fn: Callable[[], None]) -> None:
        with self._cond:
            if self._stopped:
                return
            self._pending[key] = fn
            self._cond.notify_all()

    def busy(self) -> bool:
        with self._cond:
            return self._busy or bool(self._pending)

    def wait_idle(self, timeout: float | None = None) -> bool:
        """Block until nothing is pending or running; False on timeout."""
        with self._cond:
            return self._cond.wait_for(lambda: not self._busy and not self._pending, timeout)

    def stop(self, timeout: float | None = 5.0) -> None:
        with self._cond:
            self._stopped = True
            self._pending.clear()
            self._cond.notify_all()
        if threading.current_thread() is not self._thread:
            self._thread.join(timeout)

    def _run(self) -> None:
        while True:
            with self._cond:
                self._cond.wait_for(lambda: self._pending or self._stopped)
                if self._stopped:
                    self._busy = False
                    self._cond.notify_all()
                    return
                _, fn = self._pending.popitem(last=False)
                self._busy = True
            try:
                fn()
            except BaseException as exc:  # noqa: BLE001 - the worker must survive any job
                try:
                    if self.on_error is not None:
                        self.on_error(exc)
                    else:
                        traceback.print_exception(exc, file=sys.stderr)
                except BaseException:  # noqa: BLE001
                    traceback.print_exc()
            finally:
                with self._cond:
                    self._busy = False
                    self._cond.notify_all()
