"""``lieshape compare deform``: the chapter 3 scenarios, lie and lie-refined against libigl's ARAP (10 iterations).

Per scenario: ARAP energy relative to the rest mesh, % flipped faces, min / max area ratio, handle error, time;
one PNG with rest / lie / lie-refined / ARAP rendered side by side above bar charts of those metrics.
"""

from __future__ import annotations

import time
from pathlib import Path

from ..deform.metrics import report
from ..io.progress import progress
from ..registry import DEFORMATION
from .figures import markdown_table, renders_beside_plots, report_folder, write_report_files

METHODS = DEFORMATION.subset("lie", "lie-refined", "arap")


def run_scenario(case, arap_iterations: int = 10) -> dict:
    """Deform one (name, V, F, handles, motions) case with every method: {"results": {...}, "metrics": {...}}."""
    from ..deform.arap import ArapDeformer
    from ..deform.deformer import Deformer
    from ..deform.handles import handle_targets

    name, V, F, handles, motions = case
    verts, pos = handle_targets(V, F, handles, motions)
    t0 = time.perf_counter()
    d = Deformer(V, F, handles)
    setup = time.perf_counter() - t0
    d.update(motions)  # warm: numba's cached kernels load on first use
    results, metrics = {}, {}
    for label, refine in (("lie", 0), ("lie-refined", 3)):
        t0 = time.perf_counter()
        results[label] = d.update(motions, refine=refine)
        metrics[label] = report(V, results[label], F, verts, pos, time.perf_counter() - t0)
    arap = ArapDeformer(V, F, verts, iterations=arap_iterations)
    t0 = time.perf_counter()
    results["arap"] = arap.update(pos)
    metrics["arap"] = report(V, results["arap"], F, verts, pos, time.perf_counter() - t0)
    return {"name": name, "faces": len(F), "lie_setup_s": setup, "results": results, "metrics": metrics,
            "V": V, "F": F, "handles": handles}  # fmt: skip


def compare_deform(out, quick: bool = False) -> dict:
    from ..bench.scenarios import all_scenarios

    out = Path(out)
    report_folder(out)
    summary, lines = {}, ["# Deformation: lie / lie-refined vs libigl ARAP (10 iterations, same handles)", ""]
    for case in progress(all_scenarios(quick), desc="compare deform", unit="scenario"):
        r = run_scenario(case)
        slug = r["name"].replace(" ", "_")
        m = r["metrics"]
        labels = ["lie", "lie-refined", "ARAP"]
        plots = [
            ("ARAP energy (rel.)", labels, [m[k]["arap_energy_rel"] for k in METHODS], ""),
            ("flipped faces", labels, [m[k]["flipped_pct"] for k in METHODS], "%"),
            ("min area ratio", labels, [m[k]["area_ratio_min"] for k in METHODS], ""),
            ("time", labels, [m[k]["time_s"] for k in METHODS], "s"),
        ]
        V, F = r["V"], r["F"]
        meshes = [(V, F)] + [(r["results"][k], F) for k in METHODS]
        renders_beside_plots(out / f"{slug}.png", meshes, ["rest"] + labels, plots, suptitle=r["name"])
        summary[r["name"]] = {"faces": r["faces"], "lie_setup_s": r["lie_setup_s"], **m}
        lines += [f"## {r['name']} ({r['faces']} faces)", "", f"![{r['name']}]({slug}.png)", ""]
        rows = [[k, m[k]["arap_energy_rel"], m[k]["flipped_pct"], m[k]["area_ratio_min"], m[k]["area_ratio_max"],
                 m[k]["handle_error_rel_bbox"], m[k]["time_s"]] for k in METHODS]  # fmt: skip
        lines += [markdown_table(["method", "ARAP energy", "flipped %", "area min", "area max", "handle error",
                                  "time s"], rows), ""]  # fmt: skip
    write_report_files(out, summary, lines, default=float)
    return summary
