"""Off-screen pictures of meshes with pyvista (no display needed): PNG, animated GIF, MP4.

- :func:`render_meshes` — meshes side by side under one camera, per-element colours with a colour bar, handles,
  titles, sequences and turntables; :func:`preview` — one mesh to one picture (the ``--preview`` flags).
- :mod:`.offscreen` — choosing an OpenGL that works without a display (EGL, OSMesa) and what to install.
- :mod:`.surface` — the triangles drawn for triangle and tet meshes; :mod:`.writers` — PNG / GIF / MP4 files.
"""

from .offscreen import ensure_offscreen
from .scene import preview, render_meshes, render_rows
from .writers import FORMATS

__all__ = ["FORMATS", "ensure_offscreen", "preview", "render_meshes", "render_rows"]
