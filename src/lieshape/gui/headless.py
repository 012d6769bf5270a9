"""Driving the app in Debian's headless chromium through Playwright (the browser test, the README screenshots).

Never ``playwright install``: the browser is ``/usr/bin/chromium`` with flags that work without a GPU or network.
"""

from __future__ import annotations

import socket
import time
from pathlib import Path

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--headless=new",
    "--no-sandbox",
    "--disable-gpu",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-quic",
]


def free_port() -> int:
    """A TCP port on 127.0.0.1 that is free right now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(cond, what: str, timeout: float, error=AssertionError):
    """Poll ``cond()`` every 0.2 s until it is truthy (returned), or raise ``error`` naming ``what``."""
    end = time.monotonic() + timeout
    while True:
        value = cond()
        if value:
            return value
        if time.monotonic() > end:
            raise error(f"timed out after {timeout:.0f} s waiting for {what}")
        time.sleep(0.2)


def launch(playwright, profile, width: int, height: int):
    """A persistent chromium context with a fresh profile folder and the given viewport."""
    return playwright.chromium.launch_persistent_context(
        str(Path(profile)),
        executable_path=CHROMIUM,
        headless=True,
        args=CHROMIUM_ARGS,
        viewport={"width": width, "height": height},
    )


def open_app(ctx, app, width: int, height: int, timeout: float, error=AssertionError):
    """Open the app's page in the browser context and wait until it is connected with a ``width`` x ``height``
    canvas: (page, the server's client)."""
    page = ctx.pages[0] if ctx.pages else ctx.new_page()
    page.set_default_timeout(timeout * 1000)
    page.goto(app.url)
    clients = wait_for(lambda: list(app.server.get_clients().values()), "the page to connect", timeout, error)
    camera = clients[0].camera
    wait_for(lambda: (camera.image_width, camera.image_height) == (width, height), f"a {width}x{height} canvas",
             timeout, error)  # fmt: skip
    return page, clients[0]


def row_inputs(page, label: str):
    """The inputs in the panel row of a label (viser's text inputs are not linked to their labels)."""
    row = f"xpath=//label[normalize-space(text())='{label}']/ancestor::div[contains(@class, 'mantine-Flex-root')][1]"
    return page.locator(row).locator("input")


def choose(page, label: str, option: str) -> None:
    """Pick ``option`` in the panel's dropdown labelled ``label``."""
    row_inputs(page, label).first.click()
    page.get_by_role("option", name=option, exact=True).click()
