"""The outputs of each command, declared once and checked before any work (``io.staging``).

A command declares its outputs with ``p.set_defaults(outputs=fn)``, ``fn(args)`` giving one :class:`Out` per path
asked for (None paths are skipped); ``lieshape.cli.main`` checks them all before the command runs, then runs it in
one output transaction, so that its outputs are written together or not at all.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

from ..errors import LieshapeError
from ..io.staging import check_file, check_folder

FILE, FOLDER, INTO = "file", "folder", "into"  # a file; a folder replaced as a whole; a folder written into


@dataclass(frozen=True)
class Out:
    """One output path: ``kind`` FILE (with ``suffixes`` when they are fixed), FOLDER (replaced as a whole, e.g.
    a sequence of frames) or INTO (a folder files are written into, e.g. a cache or a report); ``option`` and
    ``noun`` name it in errors."""

    path: str | None
    option: str
    noun: str
    kind: str = FILE
    suffixes: tuple[str, ...] | None = None

    def check(self) -> Path:
        assert self.path is not None
        if self.kind == FILE:
            return check_file(self.path, self.option, self.noun, self.suffixes)
        return check_folder(self.path, self.option, self.noun, replaced=self.kind == FOLDER)


def check_outputs(outs: Iterable[Out]) -> None:
    """Check every output path, then that no two name the same path and that no file lies in a folder that is
    replaced as a whole; LieshapeError naming the first bad path."""
    outs = [o for o in outs if o.path is not None]
    for o in outs:
        o.check()
    resolved = [(o, Path(o.path).resolve()) for o in outs]  # type: ignore[arg-type]
    for i, (a, pa) in enumerate(resolved):
        for b, pb in resolved[i + 1 :]:
            if pa == pb:
                raise LieshapeError(f"{b.path}: given to both {a.option} and {b.option}")
            for (f, pf), (d, pd) in (((a, pa), (b, pb)), ((b, pb), (a, pa))):
                if d.kind == FOLDER and pd in pf.parents:
                    raise LieshapeError(f"{f.path}: {f.option} lies in {d.path}, which {d.option} replaces as a whole")


def sequence_outputs(args) -> list[Out]:
    """A sequence command's outputs: the ``-o`` folder and ``--glb``, ``--usd``, ``--preview``, ``--weights-cache``."""
    return [Out(args.output, "-o", "frames folder", FOLDER), *export_outputs(args)]


def export_outputs(args) -> list[Out]:
    """``--glb``, ``--usd``, ``--preview`` and ``--weights-cache`` when the command has them."""
    from ..io.usd import USD_SUFFIXES

    return [
        Out(getattr(args, "glb", None), "--glb", "glTF binary", FILE, (".glb",)),
        Out(getattr(args, "usd", None), "--usd", "USD stage", FILE, USD_SUFFIXES),
        Out(getattr(args, "preview", None), "--preview", "PNG", FILE, (".png",)),
        Out(getattr(args, "weights_cache", None), "--weights-cache", "weights cache", INTO),
    ]


def one(option: str, noun: str, kind: str = FILE, suffixes: tuple[str, ...] | None = None) -> Callable:
    """The ``outputs`` of a command with one output, ``args.output``."""
    return lambda args: [Out(args.output, option, noun, kind, suffixes)]
