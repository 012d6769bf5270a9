"""The deformation benchmark of Botsch & Sorkine 2008 ("On Linear Variational Surface Deformation Methods").

Models ``bar``, ``cactus``, ``cylinder`` in ``<data>/survey/`` (never copied into the repository), per model X:

- ``X.off``: rest mesh (read with :func:`lieshape.io.meshes.read_mesh`, vertex and face order kept);
- ``X.sel``: after two comment lines, one status per vertex: 0 fixed, 1 free (deformable), 2 handle;
- ``X.def``: after one comment line, the 4x4 transform of the handle vertices, row-major, acting on columns
  ``[x, y, z, 1]^T`` (translation in the last column; the survey's Laplacian results put the handles exactly there);
- ``X-laplacian_editing.off``: the survey's linear (Laplacian editing) result, same connectivity.

Data folder: ``data_dir`` if given (the data root holding ``survey/``, or the survey folder itself), else the
``LIESHAPE_DATA`` variable, else ``shared/data`` beside the project root.

Example::

    from lieshape.bench.survey import load_survey, survey_constraints
    from lieshape.deform.arap import arap_deform
    s = load_survey("cactus")
    b, bc = survey_constraints(s)             # fixed vertices at rest + handle vertices transformed
    V = arap_deform(s["V"], s["F"], b, bc)
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import LieshapeError
from ..io.data import data_dir as _data_root

SURVEY_MODELS = ("bar", "cactus", "cylinder")
FIXED, FREE, HANDLE = 0, 1, 2


def survey_dir(data_dir: str | os.PathLike | None = None) -> Path:
    """The folder holding the survey models: ``<data>/survey``, or ``data_dir`` itself if it holds them."""
    root = Path(data_dir) if data_dir is not None else _data_root()  # (the argument shadows io.data.data_dir)
    sub = root / "survey"
    return sub if sub.is_dir() or not (root / "bar.off").is_file() else root


def _lines(path: Path) -> list[str]:
    if not path.is_file():
        raise LieshapeError(f"{path}: no such file (survey data; set LIESHAPE_DATA)")
    return path.read_text().splitlines()


def read_sel(path, n: int | None = None) -> np.ndarray:
    """(n,) int statuses from a ``.sel`` file (two comment lines, then one of 0 / 1 / 2 per vertex)."""
    path = Path(path)
    body = [t for t in _lines(path)[2:] if t.strip()]
    try:
        status = np.array([int(t.split()[0]) for t in body], dtype=np.int64)
    except ValueError:
        raise LieshapeError(f"{path}: statuses must be integers 0, 1 or 2") from None
    if n is not None and len(status) != n:
        raise LieshapeError(f"{path}: {len(status)} statuses for {n} vertices")
    bad = ~np.isin(status, (FIXED, FREE, HANDLE))
    if bad.any():
        raise LieshapeError(f"{path}: status {int(status[bad][0])} is not 0, 1 or 2")
    return status


def read_def(path) -> np.ndarray:
    """(4, 4) affine transform from a ``.def`` file (one comment line, then 4 rows of 4 numbers)."""
    path = Path(path)
    body = [t for t in _lines(path)[1:] if t.strip()]
    try:
        T = np.array([[float(x) for x in t.split()] for t in body], dtype=float)
    except ValueError:
        raise LieshapeError(f"{path}: expected 4 rows of 4 numbers") from None
    if T.shape != (4, 4) or not np.isfinite(T).all():
        raise LieshapeError(f"{path}: expected 4 rows of 4 finite numbers, got shape {T.shape}")
    if not np.allclose(T[3], [0.0, 0.0, 0.0, 1.0]):
        raise LieshapeError(f"{path}: last row must be 0 0 0 1 (an affine map), got {T[3].tolist()}")
    return T


def load_survey(name: str, data_dir: str | os.PathLike | None = None) -> dict:
    """One survey model as a dict:

    ``V`` (n, 3) rest vertices, ``F`` (m, 3) faces, ``status`` (n,) 0/1/2, ``fixed`` / ``free`` / ``handle``
    sorted vertex indices, ``transform`` (4, 4), ``handle_positions`` (len(handle), 3) = ``transform`` applied to
    ``V[handle]``, ``laplacian_result`` (n, 3) the survey's Laplacian-editing vertices, ``name``, ``path``.
    """
    from ..io.meshes import read_mesh

    if name not in SURVEY_MODELS:
        raise LieshapeError(f"unknown survey model {name!r}; one of {', '.join(SURVEY_MODELS)}")
    d = survey_dir(data_dir)
    if not (d / f"{name}.off").is_file():
        raise LieshapeError(f"{d / f'{name}.off'}: no such file (survey data; set LIESHAPE_DATA)")
    V, F = read_mesh(d / f"{name}.off")
    status = read_sel(d / f"{name}.sel", len(V))
    T = read_def(d / f"{name}.def")
    L, FL = read_mesh(d / f"{name}-laplacian_editing.off")
    if L.shape != V.shape or not np.array_equal(FL, F):
        raise LieshapeError(f"{d / f'{name}-laplacian_editing.off'}: connectivity differs from {name}.off")
    handle = np.flatnonzero(status == HANDLE)
    return {
        "name": name,
        "path": d / f"{name}.off",
        "V": V,
        "F": F,
        "status": status,
        "fixed": np.flatnonzero(status == FIXED),
        "free": np.flatnonzero(status == FREE),
        "handle": handle,
        "transform": T,
        "handle_positions": V[handle] @ T[:3, :3].T + T[:3, 3],
        "laplacian_result": L,
    }


def survey_constraints(model: dict) -> tuple[np.ndarray, np.ndarray]:
    """``(vertices, positions)`` for a deformer: the fixed vertices at their rest positions, then the handle
    vertices at ``handle_positions``."""
    b = np.concatenate([model["fixed"], model["handle"]])
    bc = np.concatenate([model["V"][model["fixed"]], model["handle_positions"]])
    return b, bc
