"""The page script's text: the field -> button table and the lasso field as JSON, nothing that ends the script
early."""

from __future__ import annotations

import json
import re

from lieshape.gui.page_script import PRESS_DELAY_MS, page_script


def test_page_script_carries_the_tables_as_json():
    text = page_script({"Angle (deg)": "Apply motion", "x</script>": "y"}, lasso_field="Lasso")
    assert text.startswith("<script>") and text.endswith("</script>") and text.count("</script>") == 1
    buttons = re.search(r"const BUTTONS = (.*);", text).group(1)
    assert json.loads(buttons) == {"Angle (deg)": "Apply motion", "x</script>": "y"}
    assert re.search(r"const LASSO = (.*);", text).group(1) == '"Lasso"'
    assert f"button.click(), {PRESS_DELAY_MS})" in text
    assert PRESS_DELAY_MS > 50  # longer than viser's throttle of typed values
    assert re.search(r"const LASSO = (.*);", page_script({})).group(1) == "null"
