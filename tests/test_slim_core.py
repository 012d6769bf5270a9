"""The slim core: the library imports no GUI or rendering stack, and a command whose extra is missing says which
extra to install, in one line, exit code 2 (pyproject's [render], [gui], [all])."""

from __future__ import annotations

import builtins
import subprocess
import sys

import pytest

from lieshape.cli.main import EXTRAS, main
from test_layout import MODULES

# the layers below the command line that make up the library (render, gui, compare: the extras' own packages)
CORE = sorted(
    name for name in MODULES if name.split(".")[1:2] not in (["render"], ["gui"], ["compare"], ["cli"], ["bench"])
)


def test_the_core_imports_no_extra():
    # a fresh interpreter: every core module imported, then none of the extras' packages may be loaded; the
    # command line's parser is built too (``lieshape --help`` must work on a core install)
    code = (
        "import importlib, sys\n"
        f"for name in {CORE!r}: importlib.import_module(name)\n"
        "from lieshape.cli.main import build_parser\n"
        "build_parser()\n"
        f"print(sorted(m for m in sys.modules if m.partition('.')[0] in {sorted(EXTRAS)!r}))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout
    assert len(CORE) > 50  # every layer is in the list (groups ... transfer, io, shapes, batch)


def _without(monkeypatch, *missing: str) -> None:
    """Imports of ``missing`` (and their submodules) fail as they do when the package is not installed."""
    real = builtins.__import__

    def fake(name, globals=None, locals=None, fromlist=(), level=0):
        if level == 0 and name.partition(".")[0] in missing:
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return real(name, globals, locals, fromlist, level)

    for mod in list(sys.modules):
        if mod.partition(".")[0] in missing or mod.startswith(("lieshape.render", "lieshape.gui.app")):
            monkeypatch.delitem(sys.modules, mod)
    monkeypatch.setattr(builtins, "__import__", fake)


@pytest.mark.parametrize(
    ("missing", "argv", "extra"),
    [
        (("pyvista", "vtkmodules", "vtk"), ["render", "{bar}", "-o", "{out}/bar.png"], "render"),
        (("viser",), ["gui", "{bar}", "--up", "+z", "--no-browser", "--port", "0"], "gui"),
    ],
)
def test_a_missing_extra_is_one_line_and_exit_2(monkeypatch, tmp_path, capsys, missing, argv, extra):
    from lieshape import shapes
    from lieshape.io import write_mesh

    bar = tmp_path / "bar.obj"
    write_mesh(bar, *shapes.bar(segments=(4, 1, 1)))
    _without(monkeypatch, *missing)
    code = main([a.format(bar=bar, out=tmp_path) for a in argv])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("lieshape: error: ")
    assert f"pip install 'lieshape[{extra}]'" in err
    assert not (tmp_path / "bar.png").exists()


def test_a_missing_module_of_no_extra_is_not_hidden(monkeypatch, tmp_path):
    # only the extras' packages get the one-line hint: a broken core install still shows its traceback
    from lieshape import shapes
    from lieshape.io import write_mesh

    bar = tmp_path / "bar.obj"
    write_mesh(bar, *shapes.bar(segments=(4, 1, 1)))
    _without(monkeypatch, "pyvista", "vtkmodules", "vtk")
    monkeypatch.setattr("lieshape.cli.main.EXTRAS", {"viser": "gui"})  # as if the render stack were a core need
    with pytest.raises(ModuleNotFoundError):
        main(["render", str(bar), "-o", str(tmp_path / "bar.png")])
