"""The app's websocket guard (``lieshape.gui.guard``): foreign origins refused, the token, one-line errors, and
addresses checked before serving. Real websocket handshakes against a running app (port 0: a free one)."""

from __future__ import annotations

import asyncio
import urllib.error
import urllib.request

import pytest

from lieshape.errors import LieshapeError
from lieshape.gui import guard
from lieshape.shapes import bar

viser = pytest.importorskip("viser")
from websockets.asyncio.client import connect  # noqa: E402
from websockets.exceptions import InvalidStatus  # noqa: E402

pytestmark = pytest.mark.xdist_group("gui-server")


def _app(token=None):
    from lieshape.gui.app import GuiApp

    V, F = bar(segments=(6, 2, 2))
    return GuiApp(V, F, port=0, transfer=None, token=token)


def _handshake(port: int, origin: str | None, path: str = "/", send: bytes | None = None) -> int:
    """Open a viser websocket with this Origin; the byte count of the first message from the server (the scene),
    or the HTTP status of the refusal."""

    async def go():
        headers = {} if origin is None else {"Origin": origin}
        url = f"ws://127.0.0.1:{port}{path}"
        try:
            async with connect(url, additional_headers=headers, subprotocols=[f"viser-v{viser.__version__}"]) as ws:
                first = await asyncio.wait_for(ws.recv(), 20)
                if send is not None:
                    await asyncio.sleep(0.5)  # the client handle is registered after the first messages
                    await ws.send(send)
                    await asyncio.sleep(0.5)
                return len(first)
        except InvalidStatus as exc:
            return -exc.response.status_code

    return asyncio.run(go())


@pytest.fixture(scope="module")
def app():
    a = _app()
    yield a
    a.stop()


def test_foreign_origin_refused_own_origin_served(app):
    port = app.port
    assert _handshake(port, "http://evil.example") == -403
    assert _handshake(port, f"http://evil.example:{port}") == -403  # DNS rebinding: the port matches, the host not
    assert _handshake(port, f"http://127.0.0.1:{port + 1}") == -403
    assert _handshake(port, f"http://127.0.0.1:{port}") > 0  # the page's own origin gets the scene
    assert _handshake(port, f"http://localhost:{port}") > 0
    assert app.url == f"http://127.0.0.1:{port}/"  # loopback: no token unless asked for


def test_malformed_message_is_one_line_and_server_keeps_serving(app, capfd):
    port = app.port
    assert _handshake(port, f"http://127.0.0.1:{port}", send=b"\xc1 not msgpack") > 0
    err = capfd.readouterr().err
    assert "lieshape gui: connection closed after an error: " in err
    assert "Traceback" not in err
    assert _handshake(port, f"http://127.0.0.1:{port}") > 0  # still serving


def test_token_required_in_path_for_page_and_websocket():
    a = _app(token="s3cret-T0ken")
    try:
        port = a.port
        assert a.url == f"http://127.0.0.1:{port}/s3cret-T0ken/"
        own = f"http://127.0.0.1:{port}"
        assert _handshake(port, own, "/s3cret-T0ken") > 0
        assert _handshake(port, own, "/") == -403
        assert _handshake(port, own, "/s3cret-T0kem") == -403
        assert _handshake(port, "http://evil.example", "/s3cret-T0ken") == -403  # the token does not lift Origin
        with urllib.request.urlopen(a.url, timeout=20) as r:  # the page itself, behind the token
            assert r.status == 200 and b"<html" in r.read().lower()
        with pytest.raises(urllib.error.HTTPError) as exc:
            urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=20)
        assert exc.value.code == 403
    finally:
        a.stop()


def test_token_default_only_off_loopback():
    assert not guard.needs_token("127.0.0.1") and not guard.needs_token("localhost") and not guard.needs_token("::1")
    assert guard.needs_token("0.0.0.0") and guard.needs_token("192.168.1.10") and guard.needs_token("::")


def test_wildcard_host_accepts_the_asked_host_only():
    g = guard.OriginGuard("0.0.0.0", token="x")
    g.port = 8080
    assert g.allowed_origins("myhost.lan:8080") == {"http://myhost.lan:8080"}
    loop = guard.OriginGuard("127.0.0.1")
    loop.port = 8080
    assert "http://evil.example:8080" not in loop.allowed_origins("evil.example:8080")


@pytest.mark.parametrize("host", ["256.1.1.1", "10.255.255.1", "nonexistent.invalid"])
def test_check_bind_refuses_addresses_not_on_this_machine(host):
    with pytest.raises(LieshapeError, match="--host"):
        guard.check_bind(host, 8080)


def test_check_bind_accepts_loopback_and_wildcard():
    guard.check_bind("127.0.0.1", 0)
    guard.check_bind("0.0.0.0", 0)


def test_failing_viser_callback_is_one_line(app, capfd):
    """viser reports a failing GUI callback through the names below (its thread pool's done-callback, its
    scene and handle tasks'); after the app starts they log one line, no traceback."""
    from concurrent.futures import Future

    import viser._gui_api as gui_api
    import viser._gui_handles as gui_handles
    import viser._scene_api as scene_api

    failed: Future = Future()
    failed.set_exception(RuntimeError("kaboom"))
    gui_api.print_threadpool_errors(failed)
    gui_handles.print_task_error(failed)
    scene_api.print_awaited_callback_error(RuntimeError("kaboom"))
    err = capfd.readouterr().err.strip().splitlines()
    assert err == ["lieshape gui: message handler failed: RuntimeError: kaboom"] * 3


@pytest.mark.parametrize("encoding", ["gzip", "identity"])
def test_page_script_is_served_inside_the_page(encoding):
    import gzip

    a = _app(token="s3cret-T0ken")
    try:
        with urllib.request.urlopen(urllib.request.Request(a.url, headers={"Accept-Encoding": encoding})) as r:
            body = r.read()
            assert int(r.headers["Content-Length"]) == len(body)
            if r.headers.get("Content-Encoding") == "gzip":
                body = gzip.decompress(body)
        html = body.decode()
        assert html.count(a.origin_guard.page_script) == 1
        assert html.index(a.origin_guard.page_script) < html.rindex("</body>")
        assert '"Angle (deg)": "Apply motion"' in html and '"Lasso"' in html
        other = urllib.request.urlopen(a.url + "index.html").read()  # the same page by its file name
        assert a.origin_guard.page_script.encode() in (gzip.decompress(other) if other[:2] == b"\x1f\x8b" else other)
    finally:
        a.stop()
