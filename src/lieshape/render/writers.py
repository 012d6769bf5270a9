"""Writing rendered frames (H, W, 3) uint8 as PNG, animated GIF or MP4, atomically (nothing half-written)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import LieshapeError
from ..io.arrays import atomic_write

FORMATS = (".png", ".gif", ".mp4")


def output_format(path) -> str:
    """The suffix of ``path`` if it is one we write, else LieshapeError naming the file."""
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise LieshapeError(f"{path}: unsupported picture format {Path(path).suffix!r} (use .png, .gif or .mp4)")
    if suffix == ".mp4":
        _ffmpeg(path)
    return suffix


def _ffmpeg(path):
    try:
        import imageio_ffmpeg
    except ImportError:
        raise LieshapeError(
            f"{path}: writing MP4 needs the imageio-ffmpeg package (pip install 'lieshape[render]'); "
            "write a .gif or .png instead"
        ) from None
    return imageio_ffmpeg


def write_png(path, frame: np.ndarray) -> None:
    from PIL import Image

    atomic_write(path, lambda tmp: Image.fromarray(frame).save(tmp, format="PNG"))


def write_gif(path, frames: list[np.ndarray], fps: float = 10.0) -> None:
    """Animated GIF, looping; one adaptive palette per frame. (GIF merges a frame identical to the one before.)"""
    from PIL import Image

    images = [Image.fromarray(f).quantize(colors=255, method=Image.Quantize.MEDIANCUT) for f in frames]

    def write(tmp):
        images[0].save(
            tmp, format="GIF", save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0, disposal=1
        )

    atomic_write(path, write)


def write_mp4(path, frames: list[np.ndarray], fps: float = 10.0) -> None:
    """H.264 MP4 (yuv420p, so odd widths / heights lose their last pixel column / row)."""
    imageio_ffmpeg = _ffmpeg(path)
    h, w = (frames[0].shape[0] // 2) * 2, (frames[0].shape[1] // 2) * 2

    def write(tmp):
        gen = imageio_ffmpeg.write_frames(
            tmp, (w, h), fps=fps, codec="libx264", pix_fmt_out="yuv420p", macro_block_size=1, quality=8
        )
        gen.send(None)
        for f in frames:
            gen.send(np.ascontiguousarray(f[:h, :w, :3]))
        gen.close()

    atomic_write(path, write)


def write_frames(path, frames: list[np.ndarray], fps: float = 10.0) -> None:
    """By suffix: .png (exactly one frame), .gif, .mp4."""
    suffix = output_format(path)
    if suffix == ".png":
        if len(frames) != 1:
            raise LieshapeError(f"{path}: a PNG holds one picture, got {len(frames)} frames (use .gif or .mp4)")
        write_png(path, frames[0])
    elif suffix == ".gif":
        write_gif(path, frames, fps)
    else:
        write_mp4(path, frames, fps)
