"""``lieshape compare interpolate``: analytic twists and bends against their true in-betweens, per method.

Max vertex error (% of the bounding-box diagonal) over t in {0.25, 0.5, 0.75, -0.25, 1.25} for each angle, as a
line plot per shape; and per shape the in-betweens at t = 0.5 of every method rendered next to the truth.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import shapes
from ..io.progress import progress
from ..meshes.methods import interpolation
from ..registry import MESH_INTERPOLATION
from .figures import line_plot, markdown_table, renders_beside_plots, report_folder, write_report_files

TIMES = (0.25, 0.5, 0.75, -0.25, 1.25)
METHODS = MESH_INTERPOLATION.subset("linear", "lie", "lie-unwrap", "lie-segmented", "lie-winding")
CASES = [
    ("cylinder", "twist", [0.5, 1.0, 1.5, 2.0, 3.0]),
    ("bar", "twist", [0.5, 1.0, 1.5, 2.0, 3.0]),
    ("tet_bar", "twist", [0.5, 1.0, 1.5, 2.0, 3.0]),
    ("cylinder", "bend", [0.5, 1.0, 1.5]),
    ("tet_bar", "bend", [0.5, 1.0, 1.5]),
]


def compare_interpolate(out, quick: bool = False) -> dict:
    out = Path(out)
    report_folder(out)
    cases = [(s, k, a[:2]) for s, k, a in CASES[:1] + CASES[3:4]] if quick else CASES
    summary, lines = {}, ["# Interpolation against analytic in-betweens (max error, % of bbox diagonal)", ""]
    for shape, kind, angles in progress(cases, desc="compare interpolate", unit="case"):
        V, F = (
            getattr(shapes, shape)(rings=10, sectors=8) if quick and shape == "cylinder" else getattr(shapes, shape)()
        )
        deform = getattr(shapes, kind)
        diag = np.linalg.norm(V.max(0) - V.min(0))
        errors = {m: [] for m in METHODS}
        mids = {}
        for a in angles:
            V1 = deform(V, a * np.pi)
            for m in METHODS:
                path = interpolation(V, V1, F, m)
                errors[m].append(100 * max(np.linalg.norm(path(t) - deform(V, t * a * np.pi), axis=1).max()
                                           for t in TIMES) / diag)  # fmt: skip
                if a == angles[-1]:
                    mids[m] = path(0.5)
        slug = f"{shape}_{kind}"
        line_plot(out / f"{slug}_errors.png", {m: (angles, errors[m]) for m in METHODS}, f"{kind} angle / pi",
                  "max error, % of bbox diagonal", f"{shape} {kind}", logy=True)  # fmt: skip
        truth = deform(V, 0.5 * angles[-1] * np.pi)
        plots = [(f"max error at {angles[-1]:g} pi (%)", list(METHODS), [errors[m][-1] for m in METHODS], "%")]
        renders_beside_plots(out / f"{slug}.png", [(truth, F)] + [(mids[m], F) for m in METHODS],
                             ["truth t=0.5"] + list(METHODS), plots,
                             suptitle=f"{shape} {kind} {angles[-1]:g} pi, t = 0.5")  # fmt: skip
        summary[slug] = {"angles_pi": angles, **errors}
        lines += [f"## {shape} {kind}", "", f"![{slug}]({slug}.png)", "", f"![{slug} errors]({slug}_errors.png)", ""]
        rows = [[a] + [errors[m][i] for m in METHODS] for i, a in enumerate(angles)]
        lines += [markdown_table(["angle / pi"] + list(METHODS), rows), ""]
    write_report_files(out, summary, lines)
    return summary
