"""``lieshape compare transfer``: horse to camel through Sumner's markers, lie (ours) against Sumner & Popovic.

The horse gallop (48 poses, reference horse-gallop-rest.obj) and the ten horse poses (reference horse_ref.obj) are
carried onto the camel (43.8k faces, another mesh) through horse_camel.cons (Alg. 4, biharmonic marker weights,
nearest match in weight space). Per pose: % flipped faces, min / max area ratio, milliseconds. Pictures: the
per-pose flips of both methods as a line plot; for a few poses the horse, lie and Sumner rendered side by side
above their metrics.
"""

from __future__ import annotations

import time
import warnings
from pathlib import Path

import numpy as np

from ..deform.metrics import area_ratio, flipped_fraction
from ..errors import LieshapeError
from ..io.data import data_dir
from ..io.meshes import read_mesh
from ..io.sequences import read_sequence
from ..registry import TRANSFER
from .figures import line_plot, markdown_table, render_sheet, renders_beside_plots, report_folder, write_report_files

METHODS = TRANSFER.subset("lie", "sumner")
UP = [2, 0, 1]  # the data is y-up; pictures are z-up


def transfer_sequence(ref_path, pose_paths, camel, markers) -> dict:
    """Every pose of ``pose_paths`` (deformations of ``ref_path``) onto ``camel`` = (V, F), for each method."""
    from ..transfer import make_transfer, marker_correspondence

    VP0, FP = read_mesh(ref_path)
    VQ0, FQ = camel
    _, poses, _ = read_sequence(pose_paths, progress=False)
    t0 = time.perf_counter()
    corr = marker_correspondence(VP0, FP, VQ0, FQ, markers, weights="biharmonic")
    out = {"correspondence_s": time.perf_counter() - t0, "poses": poses, "FP": FP, "names": [p.name for p in
           map(Path, pose_paths)], "results": {}}  # fmt: skip
    for method in METHODS:
        t0 = time.perf_counter()
        tr = make_transfer(method, VP0, FP, VQ0, FQ, correspondence=corr)
        setup = time.perf_counter() - t0
        tr(poses[0])  # warm
        frames = []
        for P in poses:
            t0 = time.perf_counter()
            X = tr(P)
            ms = 1e3 * (time.perf_counter() - t0)
            lo, hi = area_ratio(VQ0, X, FQ)
            frames.append({"flipped_percent": 100.0 * flipped_fraction(VQ0, X, FQ), "area_ratio_min": lo,
                           "area_ratio_max": hi, "ms": ms, "X": X})  # fmt: skip
        out["results"][method] = {"setup_s": setup, "frames": frames}
    return out


def compare_transfer(out, quick: bool = False) -> dict:
    from ..transfer import read_markers

    root = data_dir() / "sumner"
    if not (root / "camel_ref.obj").is_file():
        raise LieshapeError(f"{root}: the Sumner data (camel_ref.obj, horse-gallop/, horse-poses/) is not there")
    out = Path(out)
    report_folder(out)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # camel_ref.obj: 14 duplicate faces dropped
        camel = read_mesh(root / "camel_ref.obj", repair=True)
    markers = read_markers(root / "horse_camel.cons")
    gallop = sorted((root / "horse-gallop").glob("0*.obj"))
    poses = sorted((root / "horse-poses").glob("horse-[0-9]*.obj"))
    if quick:
        gallop, poses = gallop[:2], poses[:2]
    seqs = {
        "gallop": (root / "horse-gallop" / "horse-gallop-rest.obj", gallop),
        "poses": (root / "horse-poses" / "horse_ref.obj", poses),
    }
    summary, lines = {}, ["# Horse -> camel deformation transfer: lie vs Sumner & Popovic 2004", ""]
    for name, (ref, paths) in seqs.items():
        r = transfer_sequence(ref, paths, camel, markers)
        n = len(paths)
        res = r["results"]
        line_plot(out / f"{name}_flipped.png",
                  {m: (np.arange(1, n + 1), [f["flipped_percent"] for f in res[m]["frames"]]) for m in METHODS},
                  "pose", "flipped faces, %", f"{name}: flipped faces per pose")  # fmt: skip
        picks = sorted({0, n // 8, n // 4, (3 * n) // 8}) if name == "gallop" else list(range(min(n, 3)))
        sheet_rows = []
        for k in picks:
            meshes = [(r["poses"][k][:, UP], r["FP"])] + [(res[m]["frames"][k]["X"][:, UP], camel[1]) for m in METHODS]
            fr = [res[m]["frames"][k] for m in METHODS]
            plots = [("flipped faces", list(METHODS), [f["flipped_percent"] for f in fr], "%"),
                     ("min area ratio", list(METHODS), [f["area_ratio_min"] for f in fr], ""),
                     ("max area ratio", list(METHODS), [f["area_ratio_max"] for f in fr], ""),
                     ("time per pose", list(METHODS), [f["ms"] for f in fr], "ms")]  # fmt: skip
            sheet_rows.append(
                (
                    meshes,
                    [f"horse {r['names'][k]}"]
                    + [f"{m}: {f['flipped_percent']:.2f}% flipped" for m, f in zip(METHODS, fr, strict=True)],
                )
            )
            renders_beside_plots(out / f"{name}_{k:02d}.png", meshes, [f"horse {r['names'][k]}", *METHODS], plots,
                                 view=(8.0, -90.0), suptitle=f"{name} pose {r['names'][k]}")  # fmt: skip
        render_sheet(out / f"{name}_sheet.png", sheet_rows, view=(8.0, -90.0),
                     colors=["#c9b79c", "#d9a441", "#7f9fbf"])  # fmt: skip
        summary[name] = {"correspondence_s": r["correspondence_s"]}
        lines += [
            f"## {name} ({n} poses; correspondence {r['correspondence_s']:.1f} s)",
            "",
            f"![flipped per pose]({name}_flipped.png)",
            "",
        ] + [f"![pose {k}]({name}_{k:02d}.png)" for k in picks]
        rows = []
        for k in range(n):
            row = [r["names"][k]]
            for m in METHODS:
                f = res[m]["frames"][k]
                row += [f["flipped_percent"], f"{f['area_ratio_min']:.3f} / {f['area_ratio_max']:.2f}", f["ms"]]
            rows.append(row)
        header = ["pose"] + [f"{m} {h}" for m in METHODS for h in ("flipped %", "area min / max", "ms")]
        lines += ["", markdown_table(header, rows), ""]
        for m in METHODS:
            fr = res[m]["frames"]
            s = {
                "setup_s": res[m]["setup_s"],
                "flipped_percent_mean": float(np.mean([f["flipped_percent"] for f in fr])),
                "flipped_percent_max": float(np.max([f["flipped_percent"] for f in fr])),
                "area_ratio_min": float(np.min([f["area_ratio_min"] for f in fr])),
                "area_ratio_max": float(np.max([f["area_ratio_max"] for f in fr])),
                "ms_mean": float(np.mean([f["ms"] for f in fr])),
                "frames": [{k: v for k, v in f.items() if k != "X"} | {"pose": r["names"][i]} for i, f in
                           enumerate(fr)],
            }  # fmt: skip
            summary[name][m] = s
            lines.append(f"**{m}**: setup {s['setup_s']:.2f} s, flipped {s['flipped_percent_mean']:.3f} % mean / "
                         f"{s['flipped_percent_max']:.3f} % max, area ratio {s['area_ratio_min']:.3f} .. "
                         f"{s['area_ratio_max']:.2f}, {s['ms_mean']:.1f} ms per pose\n")  # fmt: skip
    write_report_files(out, summary, lines)
    return summary
