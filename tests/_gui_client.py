"""A stand-in for a viser client in the app's tests without a browser: modals go to the server's GUI (every page),
downloads are kept in ``downloads`` as (file name, bytes)."""

from __future__ import annotations


class FakeClient:
    def __init__(self, app):
        self.gui = app.server.gui
        self.downloads: list[tuple[str, bytes]] = []

    def send_file_download(self, filename: str, content: bytes, chunk_size: int = 0, save_immediately: bool = False):
        self.downloads.append((filename, bytes(content)))

    def add_notification(self, *args, **kw):
        return None


class Event:
    """A GUI event from ``client``."""

    def __init__(self, client=None, target=None):
        self.client = client
        self.target = target
