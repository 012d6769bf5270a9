"""``lieshape affine compare``: the thesis' chapter-2 experiments as a report with pictures.

- Fig. 2.2: five planar examples (triangles in the xy plane, translation in all; 2 rotation only, 4 shear only,
  5 large rotation with large shear, where SAM and Alexa do not exist), every method at t = 0.25, 0.5, 0.75.
- Table 2.1: ARA per method and example (50 poses, barycentric grid of step 0.01 on the source triangle).
- Fig. 2.3: a fixed rotation about z with a growing xy shear on a regular tetrahedron; existence and ARA per method.
- Sec. 2.5.2: path difference over the 12 vertex orderings, and the volume along the paths (Lemma 2.4.3).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
from matplotlib.patches import Polygon

from ..affine.interpolate import METHODS, element_map_between, interpolate_elements
from ..affine.metrics import average_relative_acceleration, tetrahedron_grid, triangle_grid, volume_ratio
from ..affine.reordering import reordering_sensitivity
from ..elements import triangle_fourth_vertex
from ..io.arrays import atomic_write
from ..io.progress import stage
from ..io.staging import make_folder

COLOURS = {"lie": "#d4a017", "polar": "#1f77b4", "sumner": "#9467bd", "alexa": "#8c564b", "sam": "#d62728"}
LABELS = {
    "lie": "Lie group (proposed)",
    "polar": "Shoemake & Duff 1992",
    "sumner": "Sumner 2005",
    "alexa": "Alexa 2002",
    "sam": "SAM (Rossignac 2011)",
}
TIMES = (0.25, 0.5, 0.75)


def _planar_map(angle_deg: float, shear: float, scale: float, shift) -> np.ndarray:
    c, s = np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg))
    T = np.eye(4)
    T[:2, :2] = scale * np.array([[c, -s], [s, c]]) @ np.array([[1.0, shear], [0.0, 1.0]])
    T[:2, 3] = shift
    return T


PLANAR_EXAMPLES = {
    "1 rotation + shear": _planar_map(60, 0.8, 1.0, (3.0, 0.5)),
    "2 rotation only": _planar_map(120, 0.0, 1.0, (3.0, 1.0)),
    "3 rotation + small shear + scale": _planar_map(45, 0.3, 1.3, (2.5, -0.5)),
    "4 shear only": _planar_map(0, 1.5, 1.0, (2.5, 0.0)),
    "5 large rotation + large shear": _planar_map(160, -2.5, 1.0, (3.5, 0.5)),
}
SOURCE_TRIANGLE = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.35, 0.8, 0.0]])
REGULAR_TET = np.array(
    [[np.sqrt(8 / 9), 0, -1 / 3], [-np.sqrt(2 / 9), np.sqrt(2 / 3), -1 / 3], [-np.sqrt(2 / 9), -np.sqrt(2 / 3), -1 / 3],
     [0, 0, 1.0]]
)  # fmt: skip
SWEEP_ANGLE_DEG = 120.0
SWEEP_SHEARS = np.linspace(0.0, 2.2, 12)


def _pyplot():
    """matplotlib.pyplot on the headless Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def map_path(P: np.ndarray, Q: np.ndarray, method: str):
    """Callable t (k,) -> maps (k, n, 4, 4) from the elements P onto the method's interpolants between P and Q."""

    def path(t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        X, _ = interpolate_elements(P, Q, t, method=method)
        k, n = X.shape[:2]
        Pk = np.broadcast_to(P, X.shape).reshape(k * n, *P.shape[1:])
        return element_map_between(Pk, X.reshape(k * n, *P.shape[1:])).reshape(k, n, 4, 4)

    return path


def _apply(T: np.ndarray, V: np.ndarray) -> np.ndarray:
    return V @ T[:3, :3].T + T[:3, 3]


def _planar_results():
    rows = {}
    for name, T in PLANAR_EXAMPLES.items():
        P = SOURCE_TRIANGLE[None]
        Q = _apply(T, SOURCE_TRIANGLE)[None]
        grid = triangle_grid(SOURCE_TRIANGLE, 0.01)
        per = {}
        for method in METHODS:
            X, ok = interpolate_elements(P, Q, TIMES, method=method)
            ara = float(average_relative_acceleration(map_path(P, Q, method), grid)[0]) if ok[0] else None
            per[method] = {"exists": bool(ok[0]), "ara": ara, "triangles": X[:, 0]}
        rows[name] = {"source": P[0], "target": Q[0], "methods": per}
    return rows


def _sweep_results():
    out = []
    c, s = np.cos(np.radians(SWEEP_ANGLE_DEG)), np.sin(np.radians(SWEEP_ANGLE_DEG))
    Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    grid = tetrahedron_grid(REGULAR_TET, 0.05)
    for k in SWEEP_SHEARS:
        L = Rz @ np.array([[1.0, -k, 0], [0, 1, 0], [0, 0, 1]])
        P = REGULAR_TET[None]
        Q = (REGULAR_TET @ L.T + [2.5, 0.0, 0.0])[None]
        per = {}
        for method in METHODS:
            X, ok = interpolate_elements(P, Q, TIMES, method=method)
            ara = float(average_relative_acceleration(map_path(P, Q, method), grid)[0]) if ok[0] else None
            vol = volume_ratio(map_path(P, Q, method)(np.linspace(0, 1, 21)))[:, 0] if ok[0] else None
            per[method] = {"exists": bool(ok[0]), "ara": ara, "tets": X[:, 0], "volume": vol}
        out.append({"shear": float(k), "trace_xy": float(np.trace(L[:2, :2])), "P": P[0], "Q": Q[0], "methods": per})
    return out


def _reordering_results():
    P = REGULAR_TET[None]
    rows = []
    for a in (0.0, 0.25, 0.5, 1.0):
        Q = P.copy()
        Q[0, 2, 0] += a
        Q[0, 3, 1] += a
        mx, md = reordering_sensitivity(P, Q)
        rows.append({"case": f"v2 += {a} x, v3 += {a} y", "max": float(mx[0]), "median": float(md[0])})
    c, s = np.cos(1.0), np.sin(1.0)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    for label, Q in (
        ("rigid (rotation 1 rad + translation)", P @ R.T + 1.0),
        ("uniform scaling x2", 2.0 * P),
    ):
        mx, md = reordering_sensitivity(P, Q)
        rows.append({"case": label, "max": float(mx[0]), "median": float(md[0])})
    return rows


def _draw_planar(rows, path: Path) -> None:
    plt = _pyplot()

    names = list(rows)
    fig, axes = plt.subplots(len(METHODS), len(names), figsize=(3.0 * len(names), 2.6 * len(METHODS)))
    for j, name in enumerate(names):
        r = rows[name]
        for i, method in enumerate(METHODS):
            ax = axes[i, j]
            for tri in (r["source"], r["target"]):
                ax.add_patch(Polygon(tri[:, :2], closed=True, fc="#9bd49b", ec="#2e7d32", lw=1.2))
            m = r["methods"][method]
            if m["exists"]:
                for tri in m["triangles"]:
                    ax.add_patch(Polygon(tri[:, :2], closed=True, fc="none", ec=COLOURS[method], lw=1.6))
            else:
                ax.text(0.5, 0.5, "does not exist", transform=ax.transAxes, ha="center", color="red")
            pts = np.concatenate([r["source"], r["target"]] + ([m["triangles"].reshape(-1, 3)] if m["exists"] else []))
            lo, hi = pts[:, :2].min(0) - 0.3, pts[:, :2].max(0) + 0.3
            ax.set_xlim(lo[0], hi[0])
            ax.set_ylim(lo[1], hi[1])
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            if i == 0:
                ax.set_title(f"Example {name}", fontsize=9)
            if j == 0:
                ax.set_ylabel(LABELS[method], fontsize=9)
    fig.suptitle("Planar interpolation (thesis Fig. 2.2): source/target green, t = 0.25, 0.5, 0.75")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _draw_sweep(sweep, path: Path) -> None:
    plt = _pyplot()

    faces = [(0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)]
    fig, axes = plt.subplots(3, 4, figsize=(14, 10))
    for ax, row in zip(axes.flat, sweep, strict=True):
        for tet in (row["P"], row["Q"]):
            for f in faces:
                ax.add_patch(Polygon(tet[list(f), :2], closed=True, fc="#9bd49b55", ec="#2e7d32", lw=0.8))
        for method in ("sam", "lie"):
            m = row["methods"][method]
            if not m["exists"]:
                continue
            for tet in m["tets"]:
                for f in faces:
                    ax.add_patch(Polygon(tet[list(f), :2], closed=True, fc="none", ec=COLOURS[method], lw=1.2))
        sam_ok = row["methods"]["sam"]["exists"]
        ax.set_title(f"shear {row['shear']:.2f}" + ("" if sam_ok else "  (SAM does not exist)"), fontsize=9)
        ax.set_xlim(-1.6, 5.0)
        ax.set_ylim(-3.2, 2.4)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle(
        f"Rotation {SWEEP_ANGLE_DEG:.0f} deg about z with growing shear (thesis Fig. 2.3): "
        "SAM red, Lie group gold, xy projection"
    )
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def _extrapolation_cases():
    """Fig. 2.4's three maps applied to a regular tetrahedron."""
    c, s = np.cos(np.radians(70)), np.sin(np.radians(70))
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    shear = np.array([[1.0, 0.8, 0], [0, 1, 0], [0, 0, 1]])
    return {
        "rotation + scale + translation": (1.4 * R, [2.0, 0.5, 0.0]),
        "shear + translation": (shear, [2.0, 0.0, 0.0]),
        "rotation + shear + translation": (R @ shear, [2.0, 0.5, 0.0]),
    }


def _draw_extrapolation(_, path: Path) -> None:
    plt = _pyplot()

    t = np.linspace(-0.75, 1.75, 51)
    edges = [(0, 1), (1, 2), (2, 0)]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for ax, (name, (L, d)) in zip(axes, _extrapolation_cases().items(), strict=True):
        P = REGULAR_TET[None]
        Q = (REGULAR_TET @ L.T + d)[None]
        for method, style in (("sam", "--"), ("lie", "-")):
            X, ok = interpolate_elements(P, Q, t, method=method)
            if not ok[0]:
                continue
            X = X[:, 0]
            for a, b in edges:
                ax.plot(t, np.linalg.norm(X[:, a] - X[:, b], axis=-1), style, color=COLOURS[method], lw=1.4)
            n = np.cross(X[:, 1] - X[:, 0], X[:, 2] - X[:, 0])
            height = np.einsum("ki,ki->k", X[:, 3] - X[:, 0], n) / np.linalg.norm(n, axis=-1)
            ax.plot(t, height, style, color=COLOURS[method], lw=2.4, alpha=0.5)
        ax.axvspan(0, 1, color="#eeeeee", zorder=0)
        ax.set_title(name)
        ax.set_xlabel("t (grey: interpolation, outside: extrapolation)")
    axes[0].set_ylabel("base edge lengths (thin), height of v3 (thick)")
    axes[0].plot([], [], "-", color=COLOURS["lie"], label=LABELS["lie"])
    axes[0].plot([], [], "--", color=COLOURS["sam"], label=LABELS["sam"])
    axes[0].legend(fontsize=8)
    fig.suptitle("Extrapolation (thesis Fig. 2.4, bottom row): edge lengths along t in [-0.75, 1.75]")
    fig.tight_layout()
    fig.savefig(path, dpi=85)
    plt.close(fig)


def _draw_metrics(sweep, path: Path) -> None:
    plt = _pyplot()

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.2))
    shears = [r["shear"] for r in sweep]
    for method in METHODS:
        ara = [r["methods"][method]["ara"] for r in sweep]
        a1.semilogy(shears, [np.nan if v is None else max(v, 1e-16) for v in ara], "o-", color=COLOURS[method],
                    label=LABELS[method])  # fmt: skip
        vol = sweep[-3]["methods"][method]["volume"]
        if vol is not None:
            a2.plot(np.linspace(0, 1, 21), vol, "o-", ms=3, color=COLOURS[method], label=LABELS[method])
    a1.set_xlabel("shear")
    a1.set_ylabel("ARA (0 = steady)")
    a1.set_title("Average relative acceleration along the sweep")
    a1.legend(fontsize=8)
    a2.set_xlabel("t")
    a2.set_ylabel("volume ratio det M(t)")
    a2.set_title(f"Volume along the path, shear {sweep[-3]['shear']:.2f} (det = 1: Lemma 2.4.2)")
    a2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _spline_keyframes() -> np.ndarray:
    """Five keyframe maps with rotation, shear, scale and translation (in the spirit of Fig. 2.6)."""
    poses = [(0, 0, 1), (70, 0.6, 1.3), (160, -0.4, 0.8), (220, 0.9, 1.1), (300, 0, 1)]
    return np.stack([_planar_map(a, k, s, (2.2 * i, 1.5 * np.sin(1.3 * i))) for i, (a, k, s) in enumerate(poses)])


def _draw_spline(_, path: Path) -> None:
    plt = _pyplot()

    from ..affine.lie import lie_path
    from ..affine.spline import affine_spline

    K = _spline_keyframes()
    u = np.linspace(0, len(K) - 1, 161)
    seg = np.minimum(np.floor(u).astype(int), len(K) - 2)
    geo = np.stack([lie_path(K[i : i + 1], K[i + 1 : i + 2], [x - i])[0][0, 0] for i, x in zip(seg, u, strict=True)])
    curves = {"piecewise geodesic (C0)": geo, "thesis C1 (eq. 2.5-2.6)": affine_spline(K, u, scheme="thesis"),
              "thesis C1, subdivided once": affine_spline(K, u, 1, scheme="thesis"),
              "geodesic Bezier C1 (default)": affine_spline(K, u)}  # fmt: skip
    fig, axes = plt.subplots(1, 4, figsize=(18, 4.2), sharey=True)
    tri = SOURCE_TRIANGLE
    for ax, (name, C) in zip(axes, curves.items(), strict=True):
        for M in C[::8]:
            ax.add_patch(Polygon(_apply(M, tri)[:, :2], closed=True, fc="none", ec="#1f77b4", lw=0.6))
        for M in K:
            ax.add_patch(Polygon(_apply(M, tri)[:, :2], closed=True, fc="#d62728aa", ec="#8b0000", lw=1))
        centre = np.einsum("kij,j->ki", C[:, :3, :3], tri.mean(0)) + C[:, :3, 3]
        ax.plot(centre[:, 0], centre[:, 1], "-", color="#d4a017", lw=2)
        ax.set_title(name)
        ax.set_aspect("equal")
        ax.autoscale_view()
    fig.suptitle("Keyframes (red) interpolated: every 8th sample in blue, centroid path in gold (sec. 2.4.1)")
    fig.tight_layout()
    fig.savefig(path, dpi=85)
    plt.close(fig)


def _fmt(v) -> str:
    return "does not exist" if v is None else f"{v:.3e}"


def write_report(out_dir, progress: bool = False) -> Path:
    """Run the experiments and write report.md, report.json and the PNGs into ``out_dir``; returns report.md."""
    out = Path(out_dir)
    make_folder(out)
    say = stage if progress else (lambda name: None)
    t0 = time.perf_counter()
    say("[1/4] planar examples (Fig. 2.2, Table 2.1)")
    planar = _planar_results()
    say("[2/4] rotation + growing shear sweep (Fig. 2.3)")
    sweep = _sweep_results()
    say("[3/4] vertex reordering (sec. 2.5.2)")
    reorder = _reordering_results()
    say("[4/4] pictures")
    for name, draw, data in (
        ("planar.png", _draw_planar, planar),
        ("sweep.png", _draw_sweep, sweep),
        ("metrics.png", _draw_metrics, sweep),
        ("spline.png", _draw_spline, None),
        ("extrapolation.png", _draw_extrapolation, None),
    ):
        atomic_write(out / name, lambda tmp, d=data, f=draw: f(d, Path(tmp)))

    lines = [
        "# lieshape: affine interpolation compared (thesis ch. 2)",
        "",
        "Methods: " + ", ".join(f"`{m}` = {LABELS[m]}" for m in METHODS) + ".",
        "",
        "ARA: mean over 50 poses t_k = (k + 0.5)/50 and the sample points x of ||W'(t) M(t) x||, W = M' M^-1",
        "(see `lieshape.affine.metrics.average_relative_acceleration`); 0 means steady.",
        "",
        "## Planar examples (Fig. 2.2) and ARA (Table 2.1)",
        "",
        "![planar](planar.png)",
        "",
        "| example | " + " | ".join(METHODS) + " |",
        "|---|" + "---|" * len(METHODS),
    ]
    for name, r in planar.items():
        lines.append(f"| {name} | " + " | ".join(_fmt(r["methods"][m]["ara"]) for m in METHODS) + " |")
    lines += [
        "",
        f"## Rotation {SWEEP_ANGLE_DEG:.0f} deg about z with growing shear (Fig. 2.3)",
        "",
        "SAM and Alexa exist only while the xy block has no negative real eigenvalues (trace > -2 here).",
        "",
        "![sweep](sweep.png)",
        "",
        "![metrics](metrics.png)",
        "",
        "| shear | trace xy | " + " | ".join(f"{m} ARA" for m in METHODS) + " |",
        "|---|---|" + "---|" * len(METHODS),
    ]
    for r in sweep:
        lines.append(
            f"| {r['shear']:.2f} | {r['trace_xy']:.3f} | "
            + " | ".join(_fmt(r["methods"][m]["ara"]) for m in METHODS)
            + " |"
        )
    lines += [
        "",
        "## Vertex reordering (sec. 2.5.2): max_t ||M_O1(t) - M_O2(t)||_F over the 66 pairs of the 12 orderings",
        "",
        "| deformation | max | median |",
        "|---|---|---|",
    ]
    lines += [f"| {r['case']} | {r['max']:.3e} | {r['median']:.3e} |" for r in reorder]
    lines += [
        "",
        "Rigid maps are ordering-invariant to rounding, as sec. 2.5.2 says. Uniform scaling is *not*: G_S scales",
        "about the aligned first vertex, so the path's translation depends on which vertex comes first.",
        "",
        "## Extrapolation (Fig. 2.4)",
        "",
        "![extrapolation](extrapolation.png)",
        "",
        "Rotation + scale: the edge lengths agree (the paths differ only in translation). Rotation + shear: SAM's",
        "steady path turns the tetrahedron back towards a regular one for t > 1, the Lie path keeps it growing more",
        "irregular, as the thesis observes. Shear + translation: the thesis' example agrees for both because its",
        "shear is a pure G_A element in the tetrahedron's own frame (Lemma 2.4.1); a world-frame shear of this regular",
        "tetrahedron is not, so here the two differ slightly.",
        "",
        "## Keyframes (sec. 2.4.1, Fig. 2.6-2.7)",
        "",
        "![spline](spline.png)",
        "",
        "The quadratic segments of eq. 2.5-2.6 carry each segment's end tangent into the next",
        "(B_{i+1} = Ad B_i + 2 C_i, B_0 = log(K_0^-1 K_1)), so a sharp turn can make a later segment overshoot",
        "(second panel), and over long sequences B_i grows geometrically until the segments miss their keyframes",
        "(lieshape then refuses). Subdividing first helps here (third). The default scheme is a cubic geodesic Bezier",
        "per segment with Catmull-Rom tangents (fourth): C1, local, and stable for any number of keyframes.",
        "",
        f"Generated in {time.perf_counter() - t0:.1f} s by `lieshape affine compare`.",
    ]
    report = out / "report.md"
    atomic_write(report, lambda tmp: Path(tmp).write_text("\n".join(lines) + "\n"))

    def _json(tmp):
        data = {
            "planar": {n: {m: {k: v for k, v in d.items() if k in ("exists", "ara")} for m, d in r["methods"].items()}
                       for n, r in planar.items()},
            "sweep": [{"shear": r["shear"], "trace_xy": r["trace_xy"],
                       **{m: {"exists": d["exists"], "ara": d["ara"]} for m, d in r["methods"].items()}}
                      for r in sweep],
            "reordering": reorder,
        }  # fmt: skip
        Path(tmp).write_text(json.dumps(data, indent=1))

    atomic_write(out / "report.json", _json)
    say(f"done in {time.perf_counter() - t0:.1f} s")
    return report


__all__ = ["map_path", "triangle_fourth_vertex", "write_report"]
