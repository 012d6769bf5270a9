"""The deformation scenarios of the thesis' chapter 3 as (name, V, F, handles, motions) cases.

Bundled: a bar twisted by 360 / 540 degrees with two end handles, a capsule folded by 180 degrees out of its plane.
Data (../shared/data, skipped when missing): the survey cactus, bar and cylinder with their ``.sel`` / ``.def``
handles, the 86k-face armadillo with both feet fixed and the head turned by 180 degrees.
"""

from __future__ import annotations

import numpy as np

from .. import shapes
from ..deform.handles import Motion


def bar_twist(angle_deg: float, segments=(40, 5, 5), cap: float = 0.05):
    """The bar with its faces within ``cap`` of either end as handles: the bottom fixed, the top turned by
    ``angle_deg`` about the bar's axis (any angle: 540 degrees is one and a half turns)."""
    V, F = shapes.bar(segments=segments)
    z = V[F].mean(axis=1)[:, 2]
    motion = Motion(rotation=np.radians(angle_deg) * np.array([0, 0, 1.0]), center=np.array([0, 0, 4.0]))
    handles = [np.flatnonzero(z < cap), np.flatnonzero(z > 4.0 - cap)]
    return f"bar twist {angle_deg:g}", V, F, handles, [Motion(fixed=True), motion]


def capsule_fold(rings: int = 48):
    V, F = shapes.capsule(rings=rings)
    z = V[F].mean(axis=1)[:, 2]
    L = V[:, 2].max()
    fold = Motion(rotation=np.array([np.pi, 0.0, 0.0]), center=np.array([0.0, 0.6, L / 2]))
    return "capsule fold 180", V, F, [np.flatnonzero(z < 0.4), np.flatnonzero(z > L - 0.4)], [Motion(fixed=True), fold]


def survey(name: str):
    """A survey case, or None when its files are missing from ../shared/data/survey (any other problem raises)."""
    from .survey import load_survey, survey_dir

    d = survey_dir()
    if not all((d / f"{name}.{ext}").is_file() for ext in ("off", "sel", "def")):
        return None
    s = load_survey(name)
    V, F = s["V"], s["F"]
    status = np.full(len(V), 1)
    status[s["fixed"]] = 0
    status[s["handle"]] = 2
    fixed = np.flatnonzero((status[F] == 0).all(axis=1))
    handle = np.flatnonzero((status[F] == 2).all(axis=1))
    return f"survey {name}", V, F, [fixed, handle], [Motion(fixed=True), Motion(affine=s["transform"])]


def armadillo():
    """The 86k-face armadillo (../shared/data/meshes), both feet fixed, the head turned by 180 degrees about the
    vertical axis; None when the file is missing."""
    from ..io.data import data_dir
    from ..io.meshes import read_mesh

    path = data_dir() / "meshes" / "armadillo-86k.obj"
    if not path.is_file():
        return None
    V, F = read_mesh(path)
    c = V[F].mean(axis=1)
    y = c[:, 1]
    feet = y < np.quantile(y, 0.01)
    left, right = np.flatnonzero(feet & (c[:, 0] < 0)), np.flatnonzero(feet & (c[:, 0] >= 0))
    head = np.flatnonzero(y > np.quantile(y, 0.995))
    centre = V[np.unique(F[head])].mean(axis=0)
    motions = [Motion(fixed=True), Motion(fixed=True),
               Motion(rotation=np.array([0.0, np.pi, 0.0]), center=centre)]  # fmt: skip
    return "armadillo head 180", V, F, [left, right, head], motions


def all_scenarios(quick: bool = False) -> list:
    """Every available scenario (``quick``: the bundled ones at low resolution only)."""
    if quick:
        return [bar_twist(540, segments=(16, 3, 3)), capsule_fold(rings=16)]
    cases = [bar_twist(360), bar_twist(540), capsule_fold(), survey("cactus"), survey("bar"), survey("cylinder")]
    cases.append(armadillo())
    return [c for c in cases if c is not None]
