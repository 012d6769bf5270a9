"""Horse to camel (Sumner & Popovic 2004's data): the gallop and the ten poses carried onto the camel, lie vs
Sumner, with per-pose flips / area ratios / times and pictures (the same as ``lieshape compare transfer -o OUT``).

Run: .venv/bin/python examples/transfer_horse_camel.py [OUT_DIR]   (needs ../shared/data/sumner)
"""

import sys

from lieshape.compare.transfer import compare_transfer

out = sys.argv[1] if len(sys.argv) > 1 else "transfer-output"
compare_transfer(out)
print(f"report and pictures in {out}/report.md")
