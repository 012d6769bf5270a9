"""What the app writes, without the viewer: default file names per open mesh, files as bytes for a browser download,
the deformation as an animation, and the checks before a file or a frames folder in the server's folder is replaced.

Every file is made by the package's own writers (``io.meshes.write_mesh``, ``io.gltf.write_glb``,
``io.usd.write_usd``, ``io.frames.write_frames``), into a temporary folder for a download, or in place (atomically:
``io.arrays.atomic_write`` and the transactions of ``io.staging``) for a save.
"""

from __future__ import annotations

import io
import json
import re
import tempfile
import zipfile
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from ..errors import LieshapeError

MESH_DOWNLOADS = (".obj", ".ply", ".glb")  # the posed mesh
ANIMATION_DOWNLOADS = (".glb", ".usdc")  # a sequence as one file
FRAMES_DOWNLOADS = (".glb", ".usdc", ".zip")  # .zip: the frames folder (one mesh file per frame, frames.json)

# what is saved, and the default file name's tail after the open mesh's stem
DEFAULT_TAILS = {
    "mesh": "-posed.obj",
    "handles": "-handles.json",
    "animation": "-animation.glb",
    "frames": "-frames",
    "transfer": "-transferred.obj",
}


def mesh_stem(name: str) -> str:
    """A file-name stem from a mesh's display name (``horse.obj`` -> ``horse``, ``test bar`` -> ``test-bar``)."""
    stem = Path(str(name).strip()).stem or "mesh"
    stem = re.sub(r"[^\w.+-]+", "-", stem).strip("-.") or "mesh"
    return stem


def default_name(mesh_name: str, what: str) -> str:
    """The default file name to save ``what`` (a key of ``DEFAULT_TAILS``) of the mesh named ``mesh_name``: one
    that derives from the open mesh, so that saving another mesh never reuses its file."""
    return mesh_stem(mesh_name) + DEFAULT_TAILS[what]


def handles_text(data: dict) -> str:
    """The handles JSON (``lieshape deform --handles``, read by ``deform.handles.read_handles``) as text."""
    return json.dumps(data, indent=1) + "\n"


def handles_fingerprint(session) -> str | None:
    """What identifies the session's handle set (None: no handles): equal fingerprints, equal handles JSON."""
    with session.lock:
        return handles_text(session.to_json()) if session.handles else None


def written_bytes(filename: str, write: Callable[[Path], object]) -> bytes:
    """The bytes ``write(path)`` puts in a file named ``filename`` (in a temporary folder, removed after)."""
    with tempfile.TemporaryDirectory(prefix=".lieshape-download.") as tmp:
        p = Path(tmp) / Path(filename).name
        write(p)
        return p.read_bytes()


def send_download(app, client, filename: str, data: bytes) -> None:
    """Send ``data`` to the page of ``client`` (a viser client) as a file named ``filename``, saved at once by the
    browser, and say so."""
    if client is None:
        raise LieshapeError("a download needs a page to send it to")
    client.send_file_download(filename, data, save_immediately=True)
    app.say("downloaded", f"{filename} ({len(data):,} bytes)", "green", client)


def write_posed_mesh(path, V, F, up: str = "+z") -> None:
    """A posed mesh: ``.glb`` by the glTF writer (a still mesh, turned to glTF's +Y up), any other format by
    ``write_mesh``."""
    if Path(path).suffix.lower() == ".glb":
        from ..io.gltf import write_glb

        write_glb(path, [V], F, up=up)
    else:
        from ..io.meshes import write_mesh

        write_mesh(path, V, F)


def write_animation(path, frames: Sequence[np.ndarray], F, times, up: str = "+z") -> None:
    """A sequence as one file: ``.glb`` (``write_glb``) or a USD stage (``write_usd``, a point cache)."""
    suffix = Path(path).suffix.lower()
    if suffix == ".glb":
        from ..io.gltf import write_glb

        write_glb(path, list(frames), F, times, up=up)
    elif suffix in (".usd", ".usda", ".usdc"):
        from ..io.usd import write_usd

        write_usd(path, list(frames), F, times, up=up)
    else:
        raise LieshapeError(f"{path}: an animation is written as .glb or .usdc")


def frame_times(count, start: float = 0.0, end: float = 1.0) -> np.ndarray:
    """``count`` (>= 2) evenly spaced times from ``start`` to ``end``."""
    try:
        n = int(count)
    except (TypeError, ValueError):
        raise LieshapeError(f"frames: expected a whole number, got {count!r}") from None
    if n != count or n < 2:
        raise LieshapeError(f"frames: need at least 2, got {count!r}")
    if not (np.isfinite(start) and np.isfinite(end) and end > start):
        raise LieshapeError(f"frames: times from {start} to {end} are no interval")
    return np.linspace(float(start), float(end), n)


def deformation_frames(engine, handles, count: int) -> tuple[list[np.ndarray], np.ndarray]:
    """The handles' motion from rest to the pose as frames at fractions 0..1 (as ``lieshape deform --frames``:
    ``Deformer.update(motions, t)``), and their times in seconds at 24 frames a second."""
    t = frame_times(count)
    if not any(not h.fixed for h in handles):
        raise LieshapeError("no moving handle: nothing to animate")
    deformer = engine.deformer(handles)
    motions = [h.motion() for h in handles]
    frames = [np.asarray(deformer.update(motions, float(x)), dtype=float) for x in t]
    return frames, np.arange(len(t)) / 24.0


def zip_folder(folder: Path) -> bytes:
    """A zip archive of the files in ``folder`` (flat, by name), as bytes."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for p in sorted(Path(folder).iterdir()):
            if p.is_file():
                z.write(p, p.name)
    return buf.getvalue()


def check_frames_folder(path) -> bool:
    """Whether saving frames to the folder ``path`` replaces one (True: it exists, ask first). A folder that holds
    anything but a frames listing (``frames.json`` written by lieshape) is refused: it is replaced as a whole."""
    p = Path(path)
    if not p.exists():
        return False
    if not p.is_dir():
        raise LieshapeError(f"{p}: frames are saved into a folder, this is a file")
    if any(p.iterdir()) and not (p / "frames.json").is_file():
        raise LieshapeError(f"{p}: holds files other than frames (no frames.json): it would be replaced as a whole")
    return True
