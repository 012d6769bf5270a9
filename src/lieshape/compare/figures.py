"""Pictures of a comparison: renders of meshes next to matplotlib plots of their metrics, one PNG per case."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io.arrays import atomic_write
from ..io.staging import make_folder, scratch


def report_folder(out) -> Path:
    """The report folder ``out``, made when missing (and removed again if the command's outputs roll back)."""
    return make_folder(out)


def write_report_files(out, summary: dict, lines: list[str], **json_options) -> None:
    """``out/report.json`` (``summary``) and ``out/report.md`` (``lines``), each written atomically."""
    import json

    text = json.dumps(summary, indent=1, **json_options) + "\n"
    atomic_write(Path(out) / "report.json", lambda tmp: Path(tmp).write_text(text))
    atomic_write(Path(out) / "report.md", lambda tmp: Path(tmp).write_text("\n".join(lines) + "\n"))


def renders_beside_plots(path, meshes, titles, plots, *, view=(20.0, -60.0), suptitle=None) -> Path:
    """One PNG: the meshes rendered side by side on top, a row of metric plots below.

    ``plots``: list of (title, labels, values, ylabel) bar charts, one bar per method.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..render import render_meshes

    with scratch() as tmp:
        shot = Path(tmp) / "render.png"
        render_meshes(meshes, shot, titles=titles, view=view, size=(360 * len(meshes), 320))
        image = plt.imread(shot)
    fig = plt.figure(figsize=(max(3.6 * len(meshes), 3.2 * len(plots)), 6.4))
    grid = fig.add_gridspec(2, max(len(plots), 1), height_ratios=[1.15, 1.0])
    top = fig.add_subplot(grid[0, :])
    top.imshow(image)
    top.axis("off")
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, (title, labels, values, ylabel) in enumerate(plots):
        ax = fig.add_subplot(grid[1, k])
        vals = np.asarray(values, dtype=float)
        ax.bar(range(len(vals)), np.nan_to_num(vals), color=colours[: len(vals)])
        ax.set_xticks(range(len(vals)), labels, rotation=20, fontsize=8)
        ax.set_title(title, fontsize=9)
        ax.set_ylabel(ylabel, fontsize=8)
        for i, v in enumerate(vals):
            ax.text(i, np.nan_to_num(v), f"{v:.3g}", ha="center", va="bottom", fontsize=7)
    if suptitle:
        fig.suptitle(suptitle, fontsize=11)
    fig.tight_layout()
    atomic_write(path, lambda tmp: fig.savefig(tmp, format="png", dpi=90))
    plt.close(fig)
    return Path(path)


def line_plot(path, series: dict, xlabel: str, ylabel: str, title: str, *, logy: bool = False) -> Path:
    """One PNG with a line per method: ``series`` maps a label to (x, y)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.0, 3.8))
    for label, (x, y) in series.items():
        ax.plot(x, y, marker="o", label=label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    if logy:
        ax.set_yscale("log")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    atomic_write(path, lambda tmp: fig.savefig(tmp, format="png", dpi=100))
    plt.close(fig)
    return Path(path)


def markdown_table(header: list[str], rows: list[list]) -> str:
    def cell(v):
        return f"{v:.4g}" if isinstance(v, float) else str(v)

    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cell(v) for v in r) + " |" for r in rows]
    return "\n".join(lines)


def render_sheet(path, rows, *, view=(20.0, -60.0), row_size=(1200, 330), colors=None) -> Path:
    """One PNG of several rendered rows stacked: ``rows`` is a list of (meshes, titles)."""
    from ..render import render_rows

    return render_rows(path, [dict(meshes=m, titles=t, view=view, size=row_size, colors=colors) for m, t in rows])
