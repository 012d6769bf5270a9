"""``lieshape compare``: the reports, their numbers and their pictures (quick mode)."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from lieshape.cli.main import main

pytestmark = pytest.mark.slow  # whole comparison reports with renders


def _png_ok(path):
    from PIL import Image

    im = np.asarray(Image.open(path).convert("L"), dtype=float)
    return im.shape[0] > 100 and im.std() > 10.0


@pytest.mark.parametrize("name", ["deform", "interpolate"])
def test_compare_quick(tmp_path, name):
    out = tmp_path / name
    assert main(["compare", name, "--quick", "-o", str(out)]) == 0
    text = (out / "report.md").read_text()
    images = re.findall(r"\]\(([^)]+\.png)\)", text)
    assert images and all(_png_ok(out / p) for p in images)
    data = json.loads((out / "report.json").read_text())
    if name == "deform":
        bar = data["bar twist 540"]
        assert bar["lie"]["flipped_pct"] == 0.0 and bar["lie"]["handle_error_rel_bbox"] < 1e-9
        assert bar["arap"]["flipped_pct"] > 0.0  # libigl's ARAP pinches the 540-degree twist
    else:
        twist = data["cylinder_twist"]
        assert twist["lie-unwrap"][-1] < 1.0 < twist["linear"][-1]  # % of the diagonal at pi


def test_compare_unknown_name(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["compare", "nope", "-o", "x"])
    assert exc.value.code == 2
