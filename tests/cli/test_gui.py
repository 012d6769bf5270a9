"""``lieshape gui``: a bad --host is one line and exit 2 at once; off loopback the printed URL holds a token."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import time

import pytest

from lieshape.cli.main import main

pytestmark = pytest.mark.xdist_group("gui-server")


@pytest.mark.parametrize("host", ["256.1.1.1", "10.255.255.1", "no-such-host.invalid"])
def test_bad_host_is_one_line_exit_2_without_waiting(host, capsys):
    start = time.monotonic()
    assert main(["gui", "--host", host, "--no-browser", "--port", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("lieshape: error: --host")
    assert time.monotonic() - start < 30


def test_bad_token_refused(capsys):
    assert main(["gui", "--token", "a/b", "--no-browser", "--port", "0"]) == 2
    assert "--token" in capsys.readouterr().err


def test_wildcard_host_prints_url_with_token():
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    code = "import sys; from lieshape.cli.main import main; sys.exit(main())"
    proc = subprocess.Popen(
        [sys.executable, "-c", code, "gui", "--host", "0.0.0.0", "--port", "0", "--no-browser"],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
        env=env,
    )
    try:
        deadline = time.monotonic() + 120
        line = ""
        while time.monotonic() < deadline:
            line = proc.stdout.readline()
            if line.startswith("lieshape gui:") or not line:
                break
        assert re.search(r"at http://127\.0\.0\.1:\d+/[A-Za-z0-9_-]{16,}/ ", line), line
    finally:
        proc.terminate()
        proc.wait(30)
