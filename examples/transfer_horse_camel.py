"""Horse to camel (Sumner & Popovic 2004's data): the gallop and the ten poses carried onto the camel, lie vs sumner.

    python examples/transfer_horse_camel.py OUT_DIR [--quick]

Writes OUT_DIR/report.md and report.json (per pose: % flipped faces, min/max area ratio, time) and pictures
OUT_DIR/gallop.png and OUT_DIR/poses.png (rows: the horse pose, the Lie transfer, Sumner's). The correspondence
comes from the 107 marker pairs of horse_camel.cons (Alg. 4, unconstrained biharmonic weights). Data:
../shared/data/sumner (or $LIESHAPE_DATA/sumner).
"""

from __future__ import annotations

import argparse
import json
import time
import warnings
from pathlib import Path

import numpy as np

from lieshape.deform.metrics import area_ratio, flipped_fraction
from lieshape.io.data import data_dir
from lieshape.io.meshes import read_mesh
from lieshape.io.sequences import read_sequence
from lieshape.transfer import make_transfer, marker_correspondence, read_markers

METHODS = ("lie", "sumner")
UP = [2, 0, 1]  # the data is y-up; pictures are z-up


def transfer_all(name, ref_path, pose_paths, camel, markers, out_rows):
    VP0, FP = read_mesh(ref_path)
    VQ0, FQ = camel
    _, poses, _ = read_sequence(pose_paths, progress=False)
    t0 = time.perf_counter()
    corr = marker_correspondence(VP0, FP, VQ0, FQ, markers, weights="biharmonic")
    setup_corr = time.perf_counter() - t0
    results = {}
    for method in METHODS:
        t0 = time.perf_counter()
        tr = make_transfer(method, VP0, FP, VQ0, FQ, correspondence=corr)
        setup = time.perf_counter() - t0
        tr(poses[0])  # warm
        frames = []
        for path, P in zip(pose_paths, poses, strict=True):
            t0 = time.perf_counter()
            X = tr(P)
            ms = 1e3 * (time.perf_counter() - t0)
            lo, hi = area_ratio(VQ0, X, FQ)
            frames.append(
                {
                    "pose": Path(path).name,
                    "flipped_percent": 100.0 * flipped_fraction(VQ0, X, FQ),
                    "area_ratio_min": lo,
                    "area_ratio_max": hi,
                    "ms": ms,
                    "X": X,
                }
            )
        results[method] = {"setup_s": setup, "frames": frames}
    out_rows[name] = {"correspondence_s": setup_corr, "results": results, "poses": poses, "faces": (FP, FQ)}


def picture(path, rows, picks, camel_faces):
    from PIL import Image

    from lieshape.render import render_meshes

    tiles = []
    for k in picks:
        P, FP, Xs = rows["poses"][k], rows["faces"][0], [rows["results"][m]["frames"][k]["X"] for m in METHODS]
        name = rows["results"]["lie"]["frames"][k]["pose"]
        tmp = Path(path).with_suffix(f".row{k}.png")
        meshes = [(P[:, UP], FP)] + [(X[:, UP], camel_faces) for X in Xs]
        titles = [f"horse {name}"] + [
            f"{m}: {rows['results'][m]['frames'][k]['flipped_percent']:.2f}% flipped" for m in METHODS
        ]
        render_meshes(meshes, tmp, titles=titles, view=(8.0, -90.0), size=(1200, 330),
                      colors=["#c9b79c", "#d9a441", "#7f9fbf"])  # fmt: skip
        tiles.append(Image.open(tmp).convert("RGB"))
        tmp.unlink()
    W, H = tiles[0].size
    sheet = Image.new("RGB", (W, H * len(tiles)), "white")
    for i, t in enumerate(tiles):
        sheet.paste(t, (0, i * H))
    sheet.save(path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--quick", action="store_true", help="a few poses only")
    args = ap.parse_args(argv)
    root = data_dir() / "sumner"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # camel_ref.obj: 14 duplicate faces dropped
        camel = read_mesh(root / "camel_ref.obj", repair=True)
    markers = read_markers(root / "horse_camel.cons")
    gallop = sorted((root / "horse-gallop").glob("0*.obj"))
    poses = sorted((root / "horse-poses").glob("horse-[0-9]*.obj"))
    if args.quick:
        gallop, poses = gallop[::12], poses[:3]
    rows: dict = {}
    print("gallop ...", flush=True)
    transfer_all("gallop", root / "horse-gallop" / "horse-gallop-rest.obj", gallop, camel, markers, rows)
    print("poses ...", flush=True)
    transfer_all("poses", root / "horse-poses" / "horse_ref.obj", poses, camel, markers, rows)
    args.out.mkdir(parents=True, exist_ok=True)
    report = {}
    lines = ["# Horse -> camel deformation transfer", ""]
    for name, r in rows.items():
        report[name] = {"correspondence_s": r["correspondence_s"]}
        lines += [f"## {name} ({len(r['poses'])} poses; correspondence {r['correspondence_s']:.1f} s)", ""]
        lines += ["| pose | " + " | ".join(f"{m} flipped % | {m} area min / max | {m} ms" for m in METHODS) + " |"]
        lines += ["|---|" + "---|---|---|" * len(METHODS)]
        for k in range(len(r["poses"])):
            cells = []
            for m in METHODS:
                f = r["results"][m]["frames"][k]
                cells += [f"{f['flipped_percent']:.3f}", f"{f['area_ratio_min']:.3f} / {f['area_ratio_max']:.2f}",
                          f"{f['ms']:.1f}"]  # fmt: skip
            lines.append(f"| {r['results']['lie']['frames'][k]['pose']} | " + " | ".join(cells) + " |")
        for m in METHODS:
            fr = r["results"][m]["frames"]
            summary = {
                "setup_s": r["results"][m]["setup_s"],
                "flipped_percent_mean": float(np.mean([f["flipped_percent"] for f in fr])),
                "flipped_percent_max": float(np.max([f["flipped_percent"] for f in fr])),
                "area_ratio_min": float(np.min([f["area_ratio_min"] for f in fr])),
                "area_ratio_max": float(np.max([f["area_ratio_max"] for f in fr])),
                "ms_mean": float(np.mean([f["ms"] for f in fr])),
                "frames": [{k: v for k, v in f.items() if k != "X"} for f in fr],
            }
            report[name][m] = summary
            lines.append(
                f"\n**{m}**: setup {summary['setup_s']:.2f} s, flipped {summary['flipped_percent_mean']:.3f} % mean /"
                f" {summary['flipped_percent_max']:.3f} % max, area ratio {summary['area_ratio_min']:.3f} .."
                f" {summary['area_ratio_max']:.2f}, {summary['ms_mean']:.1f} ms per pose"
            )
        lines.append("")
    (args.out / "report.json").write_text(json.dumps(report, indent=1) + "\n")
    (args.out / "report.md").write_text("\n".join(lines) + "\n")
    print("pictures ...", flush=True)
    n_g, n_p = len(rows["gallop"]["poses"]), len(rows["poses"]["poses"])
    picture(args.out / "gallop.png", rows["gallop"], sorted({0, n_g // 8, n_g // 4, (3 * n_g) // 8}), camel[1])  # one cycle
    picture(args.out / "poses.png", rows["poses"], list(range(n_p)), camel[1])
    print(f"wrote {args.out}/report.md, gallop.png, poses.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
