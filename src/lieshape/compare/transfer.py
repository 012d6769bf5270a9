"""``lieshape compare transfer``: horse to camel through Sumner's markers, lie (ours) against Sumner & Popovic,
each through both dense correspondences.

The horse gallop (48 poses, reference horse-gallop-rest.obj) and the ten horse poses (reference horse_ref.obj) are
carried onto the camel (43.8k faces, another mesh) through horse_camel.cons, with each correspondence of
``registry.CORRESPONDENCE``: ``weights`` (Alg. 4, biharmonic marker weights, nearest match in weight space) and
``closest-point`` (Sumner & Popovic 2004 sec. 5: the horse registered onto the camel, triangles paired by
compatible centroids both ways). Per pose and (method, correspondence): % flipped faces, min / max area ratio,
milliseconds; per correspondence its time. Pictures: the per-pose flips as a line plot; for a few poses the horse
and the four results side by side above their metrics; and ``NAME_correspondence.png``: a checkerboard on the
horse carried to the camel through each correspondence (torn or grey squares: faces taking their deformation from
the wrong place, or from disagreeing places), and the horse registered onto the camel.
Sumner & Popovic's own camel transfers are not in the shared data, so this compares the two correspondences with
each other, not with their published results.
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
from ..registry import CORRESPONDENCE, TRANSFER
from .figures import line_plot, markdown_table, render_sheet, renders_beside_plots, report_folder, write_report_files

METHODS = TRANSFER.subset("lie", "sumner")
CORRESPONDENCES = CORRESPONDENCE.subset("weights", "closest-point")
COMBOS = [(m, c) for c in CORRESPONDENCES for m in METHODS]
UP = [2, 0, 1]  # the data is y-up; pictures are z-up


def label(method: str, corr: str) -> str:
    return f"{method} ({corr})"


def transfer_sequence(ref_path, pose_paths, camel, markers) -> dict:
    """Every pose of ``pose_paths`` (deformations of ``ref_path``) onto ``camel`` = (V, F), for each method and
    correspondence."""
    from ..transfer import dense_correspondence, make_transfer

    VP0, FP = read_mesh(ref_path)
    VQ0, FQ = camel
    _, poses, _ = read_sequence(pose_paths, progress=False)
    out = {"correspondence_s": {}, "correspondences": {}, "poses": poses, "VP0": VP0, "FP": FP,
           "names": [p.name for p in map(Path, pose_paths)], "results": {}}  # fmt: skip
    for corr in CORRESPONDENCES:
        t0 = time.perf_counter()
        C = dense_correspondence(corr, VP0, FP, VQ0, FQ, markers, weights="biharmonic")
        out["correspondence_s"][corr] = time.perf_counter() - t0
        out["correspondences"][corr] = C
        for method in METHODS:
            t0 = time.perf_counter()
            tr = make_transfer(method, VP0, FP, VQ0, FQ, correspondence=C)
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
            out["results"][label(method, corr)] = {"setup_s": setup, "frames": frames}
    return out


def checker(V: np.ndarray, F: np.ndarray, cells: int = 12) -> np.ndarray:
    """A 3D checkerboard (0 / 1 per face, ``cells`` cubes across the bounding box) on the faces' centroids."""
    c = V[F].mean(axis=1)
    size = np.linalg.norm(V.max(axis=0) - V.min(axis=0)) / cells
    return (np.floor((c - V.min(axis=0)) / size).astype(np.int64).sum(axis=1) % 2).astype(float)


def correspondence_picture(path, r: dict, camel) -> Path:
    """A checkerboard on the horse carried to the camel through each correspondence (a face of several source faces
    gets their mean: grey where they disagree), and the horse registered onto the camel with the same board."""
    from ..render import render_meshes

    VP0, FP = r["VP0"], r["FP"]
    VQ0, FQ = camel
    board = checker(VP0, FP)
    corrs = r["correspondences"]
    meshes = [(VP0[:, UP], FP)] + [(VQ0[:, UP], FQ) for _ in corrs]
    scalars = [board] + [C.matrix @ board for C in corrs.values()]
    titles = ["horse"] + [f"via {c}" for c in corrs]
    reg = corrs.get("closest-point")
    if reg is not None and reg.source_registered is not None:
        meshes.append((reg.source_registered[:, UP], FP))
        scalars.append(board)
        titles.append("registered horse")
    style = {"view": (8.0, -90.0), "cmap": "coolwarm", "clim": (0.0, 1.0), "size": (420 * len(meshes), 380)}
    return render_meshes(meshes, path, scalars=scalars, titles=titles, scalar_title="source checkerboard", **style)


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
    title = "# Horse -> camel deformation transfer: lie vs Sumner & Popovic 2004, both correspondences"
    note = "Sumner & Popovic's own camel transfers are not in the shared data: the correspondences are compared."
    summary, lines = {}, [title, "", note, ""]
    labels = [label(m, c) for m, c in COMBOS]
    for name, (ref, paths) in seqs.items():
        r = transfer_sequence(ref, paths, camel, markers)
        n = len(paths)
        res = r["results"]
        correspondence_picture(out / f"{name}_correspondence.png", r, camel)
        line_plot(out / f"{name}_flipped.png",
                  {c: (np.arange(1, n + 1), [f["flipped_percent"] for f in res[c]["frames"]]) for c in labels},
                  "pose", "flipped faces, %", f"{name}: flipped faces per pose")  # fmt: skip
        picks = sorted({0, n // 8, n // 4, (3 * n) // 8}) if name == "gallop" else list(range(min(n, 3)))
        sheet_rows = []
        short = [f"{m[:3]} {c[:7]}" for m, c in COMBOS]  # "lie weights", "sum closest"
        for k in picks:
            meshes = [(r["poses"][k][:, UP], r["FP"])] + [(res[c]["frames"][k]["X"][:, UP], camel[1]) for c in labels]
            fr = [res[c]["frames"][k] for c in labels]
            plots = [("flipped faces", short, [f["flipped_percent"] for f in fr], "%"),
                     ("min area ratio", short, [f["area_ratio_min"] for f in fr], ""),
                     ("max area ratio", short, [f["area_ratio_max"] for f in fr], ""),
                     ("time per pose", short, [f["ms"] for f in fr], "ms")]  # fmt: skip
            flips = [f"{c}: {f['flipped_percent']:.2f}%" for c, f in zip(short, fr, strict=True)]
            sheet_rows.append((meshes, [f"horse {r['names'][k]}", *flips]))
            renders_beside_plots(out / f"{name}_{k:02d}.png", meshes, [f"horse {r['names'][k]}", *labels], plots,
                                 view=(8.0, -90.0), suptitle=f"{name} pose {r['names'][k]}")  # fmt: skip
        render_sheet(out / f"{name}_sheet.png", sheet_rows, view=(8.0, -90.0), row_size=(1600, 330),
                     colors=["#c9b79c", "#d9a441", "#7f9fbf", "#c46a4a", "#5f9f6f"])  # fmt: skip
        summary[name] = {"correspondence_s": r["correspondence_s"]}
        times = ", ".join(f"{c} {t:.1f} s" for c, t in r["correspondence_s"].items())
        lines += [
            f"## {name} ({n} poses; correspondence: {times})",
            "",
            f"![correspondences]({name}_correspondence.png)",
            "",
            f"![flipped per pose]({name}_flipped.png)",
            "",
        ] + [f"![pose {k}]({name}_{k:02d}.png)" for k in picks]
        rows = []
        for k in range(n):
            row = [r["names"][k]]
            for c in labels:
                f = res[c]["frames"][k]
                row += [f["flipped_percent"], f"{f['area_ratio_min']:.3f} / {f['area_ratio_max']:.2f}"]
            rows.append(row)
        header = ["pose"] + [f"{c} {h}" for c in labels for h in ("flipped %", "area min / max")]
        lines += ["", markdown_table(header, rows), ""]
        table = []
        for c in labels:
            fr = res[c]["frames"]
            s = {
                "setup_s": res[c]["setup_s"],
                "flipped_percent_mean": float(np.mean([f["flipped_percent"] for f in fr])),
                "flipped_percent_max": float(np.max([f["flipped_percent"] for f in fr])),
                "area_ratio_min": float(np.min([f["area_ratio_min"] for f in fr])),
                "area_ratio_max": float(np.max([f["area_ratio_max"] for f in fr])),
                "ms_mean": float(np.mean([f["ms"] for f in fr])),
                "frames": [{k: v for k, v in f.items() if k != "X"} | {"pose": r["names"][i]} for i, f in
                           enumerate(fr)],
            }  # fmt: skip
            summary[name][c] = s
            area = f"{s['area_ratio_min']:.4f} .. {s['area_ratio_max']:.2f}"
            table.append([c, s["flipped_percent_mean"], s["flipped_percent_max"], area, s["setup_s"], s["ms_mean"]])
        lines += [markdown_table(["method (correspondence)", "flipped % mean", "flipped % max", "area ratio",
                                  "setup s", "ms per pose"], table), ""]  # fmt: skip
    write_report_files(out, summary, lines)
    return summary
