"""The app's server hardening: who may open its websocket, where it may bind, and errors as one line.

viser serves the page and its websocket from one ``websockets`` server, which it builds in a background thread
with its own ``process_request`` (the static page) and connection handler. :func:`guarded_server` builds the
``viser.ViserServer`` with both wrapped (``websockets.asyncio.server.serve`` is replaced only while viser starts):

- Origin: a websocket handshake whose ``Origin`` header is not the app's own page (``http://HOST:PORT`` for the
  bound host, or a loopback name when bound to loopback) is refused with 403, so that a web page open in the
  user's browser cannot drive the local app (read files through it, write into its folder). A missing Origin (a
  non-browser client; browsers always send one) is allowed, past the token check when there is a token. Bound
  to a wildcard address (0.0.0.0, ::), the page's own origin is the Host it was asked for, and the token is what
  guards it.
- Token: with a token every request's path must start with ``/TOKEN`` (the page at ``http://HOST:PORT/TOKEN/``,
  its websocket at ``ws://HOST:PORT/TOKEN``), compared in constant time; the prefix is removed before viser
  serves the file. :func:`needs_token` says when it is required (any host that is not loopback).
- Page script: :attr:`OriginGuard.page_script` (a ``<script>`` element: :func:`.page_script.page_script`) is
  added to the served page (``index.html``, before ``</body>``), gzip or not.
- Errors: a connection whose handler raises (a malformed message: viser's deserialisation fails) and exceptions of
  message-handler tasks on the server's event loop are logged as one line each (``lieshape gui: ...``), not as
  tracebacks.

:func:`check_bind` resolves and binds the address first, so that a bad ``--host`` is one error line (viser retries
1000 ports on any OSError, and an address that does not resolve would hang it).
"""

from __future__ import annotations

import contextlib
import dataclasses
import gzip
import hmac
import http
import ipaddress
import secrets
import socket
import sys
import threading
from urllib.parse import urlsplit

from ..errors import LieshapeError

__all__ = ["OriginGuard", "check_bind", "guarded_server", "is_loopback", "needs_token", "new_token"]

_LOOPBACK_NAMES = ("127.0.0.1", "localhost", "[::1]")
_WILDCARDS = ("0.0.0.0", "::", "")
_PATCH_LOCK = threading.Lock()


def log(message: str) -> None:
    """One line on stderr."""
    print(f"lieshape gui: {message}", file=sys.stderr, flush=True)


def is_loopback(host: str) -> bool:
    """Whether ``host`` names this machine's loopback interface only."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def needs_token(host: str) -> bool:
    """A token is required where the app is reachable from other machines: any host that is not loopback."""
    return not is_loopback(host)


def new_token() -> str:
    return secrets.token_urlsafe(16)


def check_bind(host: str, port: int) -> None:
    """LieshapeError (one line) unless ``host`` resolves and a socket can bind it; the port itself may be taken
    (viser moves to the next free one)."""
    try:
        infos = socket.getaddrinfo(host or None, None, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    except (OSError, UnicodeError) as exc:
        raise LieshapeError(f"--host {host!r} is not an address of this machine ({exc})") from None
    last: OSError | None = None
    for family, kind, proto, _, addr in infos:
        with contextlib.closing(socket.socket(family, kind, proto)) as s:
            try:
                s.bind((addr[0], 0) + tuple(addr[2:]))
                return
            except OSError as exc:
                last = exc
    raise LieshapeError(f"--host {host!r} cannot be bound on this machine ({last.strerror if last else 'no address'})")


class OriginGuard:
    """The ``process_request`` check (module docstring). ``port`` is set once the server has bound it."""

    def __init__(self, host: str, token: str | None = None):
        self.host = host
        self.token = token
        self.port: int | None = None
        self.page_script: str | None = None  # added to the served page
        self._pages: dict[tuple, bytes] = {}

    def allowed_origins(self, request_host: str | None) -> set[str]:
        if self.port is None:
            return set()
        names = set(_LOOPBACK_NAMES) if is_loopback(self.host) else set()
        if self.host not in _WILDCARDS:
            names.add(f"[{self.host}]" if ":" in self.host else self.host)
        allowed = {f"http://{name}:{self.port}" for name in names}
        if self.host in _WILDCARDS and request_host:  # reachable under any of the machine's names: the token guards
            allowed.add(f"http://{request_host}")
        return allowed

    def refusal(self, request) -> str | None:
        """None when ``request`` may pass (then with the token prefix removed: see ``check``), else a reason."""
        headers = request.headers
        if self.token is not None:
            path = request.path.partition("?")[0]
            head = path.lstrip("/").partition("/")[0]
            if not hmac.compare_digest(head.encode(), self.token.encode()):
                return "no valid token in the URL"
        if (headers.get("Upgrade") or "").lower() == "websocket":
            origin = headers.get("Origin")
            if (
                origin is None
            ):  # not a browser (every browser sends it): a process on this machine, or holding the token
                return None
            parts = urlsplit(origin)
            normal = f"{parts.scheme}://{parts.netloc}".lower()
            if normal not in {o.lower() for o in self.allowed_origins(headers.get("Host"))}:
                return f"websocket from a foreign origin {origin!r}"
        return None

    def strip(self, request):
        """The request with the token prefix removed from its path."""
        if self.token is None:
            return request
        rest = request.path.lstrip("/").partition("/")[2].partition("?")
        path = "/" + rest[0] + (("?" + rest[2]) if rest[2] else "")
        return dataclasses.replace(request, path=path)

    def wrap(self, process_request):
        """viser's ``process_request`` behind the check."""

        def guarded(connection, request):
            reason = self.refusal(request)
            if reason is not None:
                log(f"refused a request: {reason}")
                return connection.respond(http.HTTPStatus.FORBIDDEN, "Forbidden\n")
            request = self.strip(request)
            response = process_request(connection, request) if process_request is not None else None
            return self.with_script(request, response)

        return guarded

    def with_script(self, request, response):
        """The response with :attr:`page_script` added when it serves the page itself."""
        if self.page_script is None or response is None or response.status_code != 200:
            return response
        if request.path.partition("?")[0] not in ("/", "/index.html"):
            return response
        headers = response.headers
        zipped = (headers.get("Content-Encoding") or "").lower() == "gzip"
        key = (self.page_script, zipped, len(response.body))
        if key not in self._pages:
            html = gzip.decompress(response.body) if zipped else response.body
            i = html.rfind(b"</body>")
            script = self.page_script.encode()
            html = html[:i] + script + html[i:] if i >= 0 else html + script
            self._pages[key] = gzip.compress(html) if zipped else html
        body = self._pages[key]
        new = headers.copy()
        del new["Content-Length"]
        new["Content-Length"] = str(len(body))
        return dataclasses.replace(response, headers=new, body=body)


def _one_line_handler(handler):
    """A websocket connection handler whose exceptions (a malformed message, ...) end the connection with one
    logged line."""

    async def guarded(connection):
        try:
            await handler(connection)
        except Exception as exc:  # noqa: BLE001 - any failure of one connection: log it, keep serving
            log(f"connection closed after an error: {type(exc).__name__}: {str(exc)[:200]}")

    return guarded


def _loop_exception_handler(loop, context) -> None:
    exc = context.get("exception")
    what = f"{type(exc).__name__}: {str(exc)[:200]}" if exc is not None else str(context.get("message", ""))[:200]
    log(f"message handler failed: {what}")


def _one_line_future(future) -> None:
    if not future.cancelled() and future.exception() is not None:
        exc = future.exception()
        log(f"message handler failed: {type(exc).__name__}: {str(exc)[:200]}")


def _one_line_exception(exc: BaseException) -> None:
    log(f"message handler failed: {type(exc).__name__}: {str(exc)[:200]}")


def _quiet_viser_callbacks() -> None:
    """viser reports a failing callback with a traceback (``viser._threadpool_exceptions``, imported by name into
    its GUI and scene modules): one line instead."""
    import importlib

    for name, attr, fn in (
        ("viser._gui_api", "print_threadpool_errors", _one_line_future),
        ("viser._gui_handles", "print_task_error", _one_line_future),
        ("viser._scene_api", "print_awaited_callback_error", _one_line_exception),
        ("viser._scene_api", "print_task_error", _one_line_future),
    ):
        module = importlib.import_module(name)
        if hasattr(module, attr):
            setattr(module, attr, fn)


def guarded_server(host: str, port: int, token: str | None = None, verbose: bool = False):
    """``viser.ViserServer(host, port)`` with the Origin / token check and one-line errors (module docstring);
    returns (server, guard)."""
    import viser
    import websockets.asyncio.server as ws_server

    guard = OriginGuard(host, token)
    _quiet_viser_callbacks()
    with _PATCH_LOCK:
        original = ws_server.serve

        def serve(handler, *args, process_request=None, **kwargs):
            return original(_one_line_handler(handler), *args, process_request=guard.wrap(process_request), **kwargs)

        ws_server.serve = serve  # type: ignore[assignment,misc]
        try:
            server = viser.ViserServer(host=host, port=port, verbose=verbose)
        finally:
            ws_server.serve = original  # type: ignore[misc]
    guard.port = server.get_port()
    loop = getattr(getattr(server, "_websock_server", None), "_background_event_loop", None)
    if loop is not None:
        loop.call_soon_threadsafe(loop.set_exception_handler, _loop_exception_handler)
    return server, guard
