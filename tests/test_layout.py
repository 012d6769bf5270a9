"""The package's layout: imports form no cycle, packages import only downward, and every module imports on its own.

The import graph is read from the source with ``ast``: every ``import`` and ``from ... import`` statement, at module
level and inside functions alike (a function-level import is still a dependency, only a later one), relative imports
resolved against the importing module's package, and ``from package import name`` taken as an edge to the submodule
``package.name`` when there is one, else to the package itself. Imports by computed name (``importlib.import_module``
in ``bench`` and ``cli.compare``, both downward) are not statements and are not seen here.
"""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import lieshape

ROOT = Path(lieshape.__file__).resolve().parent.parent  # the folder holding the lieshape package

# Layers, bottom first: a module may import modules of its own layer (package) and of lower ranks only. Packages of
# one rank are independent of each other. The root package ``lieshape`` (its __init__, the public API) sits just
# below the command line.
RANKS = {
    "errors": 0,
    "registry": 1,  # method names and descriptions: data read by every layer
    "linalg": 2,  # sparse Cholesky and selected inverses
    "groups": 2,
    "shapes": 2,  # generated meshes (numpy only)
    "elements": 3,
    "io": 3,  # files; reads shapes.boundary_faces
    "affine": 4,
    "meshes": 5,
    "deform": 6,
    "transfer": 7,  # marker correspondence uses deform's weights
    "gui": 8,
    "batch": 8,  # Dask jobs over transfer; imports dask and zarr inside functions only
    "render": 8,
    "bench": 9,  # ``bench gui`` times the browser app
    "compare": 10,  # reports over bench's scenarios and render's pictures
    "lieshape": 11,
    "cli": 12,
}


def all_modules() -> dict[str, Path]:
    """Dotted module name -> file, for every module of the package (packages by their __init__.py)."""
    out = {}
    for path in sorted((ROOT / "lieshape").rglob("*.py")):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


MODULES = all_modules()


def imports_of(name: str, path: Path, modules=MODULES) -> dict[str, int]:
    """The lieshape modules ``name`` imports (anywhere in the file), each with the line of its first import."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: dict[str, int] = {}
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        targets = []
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[: len(parts) - node.level + 1] + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            submodules = [f"{base}.{alias.name}" for alias in node.names if f"{base}.{alias.name}" in modules]
            targets = submodules + ([base] if len(submodules) < len(node.names) else [])
        for target in targets:
            if (target == "lieshape" or target.startswith("lieshape.")) and target != name:
                found.setdefault(target, node.lineno)
    return found


def import_graph(modules=MODULES) -> dict[str, dict[str, int]]:
    return {name: imports_of(name, path, modules) for name, path in modules.items()}


def layer(name: str) -> str:
    """``lieshape.meshes.winding`` -> ``meshes``; ``lieshape.errors`` -> ``errors``; ``lieshape`` -> ``lieshape``."""
    parts = name.split(".")
    return parts[1] if len(parts) > 1 else parts[0]


def cycles(graph: dict[str, dict[str, int]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def violations(graph: dict[str, dict[str, int]]) -> list[str]:
    """One line per import of a module of a higher or equal rank in another layer, naming both modules."""
    out = []
    for name, targets in sorted(graph.items()):
        for target, line in sorted(targets.items()):
            a, b = layer(name), layer(target)
            if a != b and RANKS[b] >= RANKS[a]:
                out.append(f"{name} (line {line}, layer {a}, rank {RANKS[a]}) imports {target} (layer {b}, rank "
                           f"{RANKS[b]})")  # fmt: skip
    return out


def test_every_import_resolves_to_a_module():
    graph = import_graph()
    missing = sorted(f"{name} imports {target}" for name, ts in graph.items() for target in ts if target not in graph)
    assert not missing, missing


def test_every_layer_has_a_rank():
    assert {layer(name) for name in MODULES} == set(RANKS)


def test_no_import_cycle():
    found = cycles(import_graph())
    assert not found, "import cycles: " + "; ".join(" <-> ".join(c) for c in found)


def test_layers_import_only_downward():
    bad = violations(import_graph())
    assert not bad, "\n".join(bad)


def test_the_checks_see_cycles_and_upward_imports(tmp_path):
    """The graph reader on a made-up package: a relative cycle, a function-level import and an upward import."""
    pkg = tmp_path / "lieshape"
    (pkg / "meshes").mkdir(parents=True)
    (pkg / "groups").mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "meshes" / "__init__.py").write_text("")
    (pkg / "groups" / "__init__.py").write_text("")
    (pkg / "meshes" / "a.py").write_text("from .b import x\n")
    (pkg / "meshes" / "b.py").write_text("def f():\n    from . import a\n")
    (pkg / "groups" / "c.py").write_text("from ..meshes import a\n")
    modules = {}
    for path in sorted(pkg.rglob("*.py")):
        parts = list(path.relative_to(tmp_path).with_suffix("").parts)
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    graph = import_graph(modules)
    assert graph["lieshape.groups.c"] == {"lieshape.meshes.a": 1}
    assert cycles(graph) == [["lieshape.meshes.a", "lieshape.meshes.b"]]
    assert violations(graph) == [
        "lieshape.groups.c (line 1, layer groups, rank 2) imports lieshape.meshes.a (layer meshes, rank 5)"
    ]


ISOLATED = """
import importlib, sys, traceback
failed = []
for name in sys.argv[1:]:
    for loaded in [m for m in sys.modules if m == "lieshape" or m.startswith("lieshape.")]:
        del sys.modules[loaded]
    try:
        importlib.import_module(name)
    except Exception:
        failed.append(name + ": " + traceback.format_exc(limit=-1).strip().splitlines()[-1])
print("\\n".join(failed))
sys.exit(1 if failed else 0)
"""


def test_every_module_imports_on_its_own():
    """Each module imported first, with no lieshape module loaded before it (one interpreter for all: the heavy
    third-party modules stay loaded, lieshape's are dropped before each import)."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    command = [sys.executable, "-c", ISOLATED, *sorted(MODULES)]
    run = subprocess.run(command, capture_output=True, text=True, timeout=600, env=env)
    assert run.returncode == 0, run.stdout + run.stderr
