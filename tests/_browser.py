"""Headless Chromium for the browser tests: Debian's /usr/bin/chromium driven by playwright (``make test`` installs
it); LIESHAPE_SKIP_BROWSER=1 skips these tests, a missing browser fails them."""

from __future__ import annotations

import os

import pytest

from lieshape.gui.headless import CHROMIUM


def need_browser():
    if os.environ.get("LIESHAPE_SKIP_BROWSER") == "1":
        pytest.skip("LIESHAPE_SKIP_BROWSER=1")
    if not os.path.exists(CHROMIUM):
        pytest.fail(
            f"{CHROMIUM} not found: the browser test needs Debian's chromium (apt-get install -y chromium; "
            ".ci/run installs it), or set LIESHAPE_SKIP_BROWSER=1 to skip it",
            pytrace=False,
        )
    try:
        from playwright.sync_api import sync_playwright
    except ImportError as exc:
        pytest.fail(f"the browser test needs the playwright package (pip install playwright): {exc}", pytrace=False)
    return sync_playwright
