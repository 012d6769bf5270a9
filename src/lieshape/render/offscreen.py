"""Off-screen OpenGL for VTK/pyvista with no display: pick a working render-window class once per process.

The VTK wheels (9.4+) load OpenGL at run time and can draw through GLX (needs an X server), EGL or OSMesa. With
no display we want EGL: Mesa's software rasteriser (llvmpipe) behind ``libEGL.so.1`` draws off-screen with no
X server. On Debian 12 that takes two packages (see ``.ci/apt-render.txt``)::

    apt-get install -y --no-install-recommends libegl1 libgl1-mesa-dri

A render window that cannot get an OpenGL context crashes the process (segmentation fault) at its first render
instead of raising, so each candidate class is tried once in a child process first; the first that draws is put
in ``VTK_DEFAULT_OPENGL_WINDOW`` for this process. A class the user set in ``VTK_DEFAULT_OPENGL_WINDOW`` is the
only candidate. Failure is a one-line :class:`~lieshape.errors.LieshapeError` that says what to install.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys

from ..errors import LieshapeError

ENV = "VTK_DEFAULT_OPENGL_WINDOW"
EGL = "vtkEGLRenderWindow"
OSMESA = "vtkOSOpenGLRenderWindow"
APT_PACKAGES = ("libegl1", "libgl1-mesa-dri")

_PROBE = r"""
import sys
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (registers the OpenGL render windows)
from vtkmodules.vtkRenderingCore import vtkRenderer, vtkRenderWindow
w = vtkRenderWindow()
w.SetOffScreenRendering(1)
w.SetSize(8, 8)
w.AddRenderer(vtkRenderer())
w.Render()
print(w.GetClassName())
sys.exit(0 if w.SupportsOpenGL() else 3)
"""

_chosen: str | None = None


def candidates() -> list[str | None]:
    """Render-window classes to try, best first (None: VTK's own default, GLX when a display is set)."""
    if os.environ.get(ENV):
        return [os.environ[ENV]]
    out: list[str | None] = [EGL, OSMESA]
    if os.environ.get("DISPLAY"):
        out.append(None)
    return out


def _probe(cls: str | None) -> tuple[str | None, str]:
    """(class VTK created, '') when a window of ``cls`` draws in a child process, else (None, why)."""
    env = dict(os.environ)
    env.pop(ENV, None)
    if cls is not None:
        env[ENV] = cls
    try:
        r = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return None, type(exc).__name__
    if r.returncode == 0 and r.stdout.strip():
        return r.stdout.strip().splitlines()[-1], ""
    text = re.sub(r"\x1b\[[0-9;]*m", "", r.stderr)
    lines = [re.split(r"WARN\||ERR\|", ln)[-1].strip() for ln in text.splitlines() if "WARN|" in ln or "ERR|" in ln]
    why = lines[0] if lines else (f"exit code {r.returncode}" if r.returncode else "no OpenGL")
    return None, why


def ensure_offscreen() -> str:
    """Make sure VTK can draw off-screen in this process; returns the render-window class in use."""
    global _chosen
    if _chosen is not None:
        return _chosen
    reasons = []
    for cls in candidates():
        got, why = _probe(cls)
        if got is not None:
            if cls is not None:
                os.environ[ENV] = got
            _chosen = got
            return got
        reasons.append(f"{cls or 'default'}: {why}")
    raise LieshapeError(
        "cannot render off-screen: VTK found no working OpenGL ("
        + "; ".join(reasons)
        + f"); on Debian/Ubuntu run: apt-get install -y {' '.join(APT_PACKAGES)}"
    )


def pyvista():
    """The pyvista module, set up for off-screen drawing (after :func:`ensure_offscreen`)."""
    ensure_offscreen()
    import pyvista as pv

    pv.OFF_SCREEN = True
    return pv
