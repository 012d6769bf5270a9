"""The deformation scenarios of the thesis' chapter 3 next to libigl's ARAP (10 iterations, same handles): metrics
table and side-by-side pictures (the same as ``lieshape compare deform -o OUT_DIR``).

Run: .venv/bin/python examples/deform_scenarios.py [OUT_DIR]   (survey / armadillo cases need ../shared/data)
"""

import sys

from lieshape.compare.deform import compare_deform

out = sys.argv[1] if len(sys.argv) > 1 else "deform-output"
compare_deform(out)
print(f"report and pictures in {out}/report.md")
