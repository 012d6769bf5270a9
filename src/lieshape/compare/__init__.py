"""``lieshape compare NAME -o DIR``: the benchmark comparisons as a report with pictures.

Each writes ``DIR/report.md`` and ``DIR/report.json`` with the metrics, and for every case one PNG that puts the
renders of the methods (``lieshape.render``) next to matplotlib plots of their metrics:

- ``deform``: the chapter 3 scenarios, lie / lie-refined against libigl's ARAP (10 iterations, same handles);
- ``interpolate``: analytic twists and bends, max error against the true in-between per method and angle;
- ``transfer``: horse to camel through markers, lie against Sumner's, per pose.

``affine`` (``lieshape affine compare``) is the chapter 2 report: the planar examples, the grids and the spline.
"""

from __future__ import annotations

COMPARISONS = ("deform", "interpolate", "transfer")
