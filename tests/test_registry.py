"""One registry per kind of method (``lieshape.registry``): the command line, the browser app, the benchmarks and the
comparisons offer exactly the registered names, and every registered name builds a working object."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest

from lieshape import shapes
from lieshape.errors import LieshapeError
from lieshape.registry import (
    AFFINE_INTERPOLATION,
    DEFORMATION,
    HANDLE_WEIGHTS,
    MESH_INTERPOLATION,
    RECONSTRUCTION,
    TRANSFER,
    Registry,
)

# (subcommand path, option dest) -> the registry its choices come from: every option of the command line that
# takes a method, reconstruction or weights name
CLI_OPTIONS = {
    (("affine", "interpolate"), "method"): AFFINE_INTERPOLATION,
    (("affine", "tets"), "method"): AFFINE_INTERPOLATION,
    (("interpolate",), "method"): MESH_INTERPOLATION,
    (("interpolate",), "reconstruct"): RECONSTRUCTION,
    (("morph",), "reconstruct"): RECONSTRUCTION,
    (("deform",), "method"): DEFORMATION,
    (("deform",), "weights"): HANDLE_WEIGHTS,
    (("transfer",), "method"): TRANSFER,
    (("transfer",), "weights"): HANDLE_WEIGHTS,
    (("gui",), "weights"): HANDLE_WEIGHTS,
}
# two-mesh methods that refuse the least squares
POISSON_ONLY = {"lie-adaptive", "lie-winding", "lie-spline", "lie-bodies"}


def _subcommands(parser, path=()):
    """(path, parser) for the parser and every subcommand below it."""
    yield path, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _subcommands(sub, path + (name,))


def test_cli_choices_and_help_are_the_registries():
    from lieshape.cli.main import build_parser

    found = {}
    for path, parser in _subcommands(build_parser()):
        for action in parser._actions:
            if action.dest in ("method", "reconstruct", "weights") and action.choices is not None:
                found[(path, action.dest)] = action
    assert set(found) == set(CLI_OPTIONS)
    for key, registry in CLI_OPTIONS.items():
        action = found[key]
        assert tuple(action.choices) == registry.names, key
        assert action.default in registry.names, key
        for name, description in registry.items():
            assert f"{name}: {description}" in action.help, (key, name)


def test_gui_dropdowns_offer_the_registries(monkeypatch):
    import viser

    from lieshape.gui import extras
    from lieshape.gui.app import GuiApp

    offered = []
    add_dropdown = viser.GuiApi.add_dropdown

    def recording(self, label, options, *args, **kwargs):
        offered.append((label, tuple(options)))
        return add_dropdown(self, label, options, *args, **kwargs)

    monkeypatch.setattr(viser.GuiApi, "add_dropdown", recording)
    V, F = shapes.bar(segments=(2, 1, 1))
    app = GuiApp(V, F, port=0)  # the transfer tab from lieshape.transfer
    try:
        assert app.transfer is not None, app.transfer_why
    finally:
        app.stop()
    options = [o for _, o in offered]
    assert extras.INTERPOLATION_METHODS == MESH_INTERPOLATION.names
    assert MESH_INTERPOLATION.names in options
    assert TRANSFER.names in options
    weights = [o for label, o in offered if label == "Weights"]
    assert len(weights) == 1 and sorted(weights[0]) == sorted(HANDLE_WEIGHTS.names)  # the app's default first


def test_subsets_and_implementations_agree_with_the_registries():
    from lieshape import affine, transfer
    from lieshape.affine.baselines import BASELINES
    from lieshape.bench import interpolate_accuracy
    from lieshape.bench import transfer as bench_transfer
    from lieshape.compare import deform as compare_deform
    from lieshape.compare import interpolate as compare_interpolate
    from lieshape.compare import transfer as compare_transfer
    from lieshape.meshes import interpolate, segmented
    from lieshape.meshes.methods import BUILDERS
    from lieshape.meshes.reconstruct import RECONSTRUCTORS
    from lieshape.transfer import deformation_transfer

    assert set(BUILDERS) == set(MESH_INTERPOLATION)
    assert set(RECONSTRUCTORS) == set(RECONSTRUCTION)
    assert {"lie", *BASELINES} == set(AFFINE_INTERPOLATION)
    assert affine.METHODS == AFFINE_INTERPOLATION.names
    assert transfer.METHODS == TRANSFER.names
    subsets = [
        (compare_interpolate.METHODS, MESH_INTERPOLATION),
        (compare_transfer.METHODS, TRANSFER),
        (compare_deform.METHODS, DEFORMATION),
        (bench_transfer.METHODS, TRANSFER),
        (interpolate.METHODS, MESH_INTERPOLATION),
        (segmented.SUB_METHODS, MESH_INTERPOLATION),
        (deformation_transfer.METHODS, TRANSFER),
    ]
    pairs = interpolate_accuracy.METHODS + interpolate_accuracy.SEGMENTED + interpolate_accuracy.BODIES
    subsets += [(tuple(m for m, _ in pairs), MESH_INTERPOLATION), (tuple(r for _, r in pairs), RECONSTRUCTION)]
    for names, registry in subsets:
        assert names and set(names) <= set(registry), (names, registry)
    assert len(compare_interpolate.METHODS) == 5  # the comparison's chosen five


def test_registry_refuses_unknown_names():
    with pytest.raises(LieshapeError, match="unknown method 'nope'; choose one of lie, sumner, rotation-only"):
        TRANSFER.check("nope")
    with pytest.raises(LieshapeError, match="unknown weights 'nope'"):
        HANDLE_WEIGHTS.subset("bbw", "nope")
    with pytest.raises(LieshapeError, match="choose one of lie, lie-unwrap$"):
        MESH_INTERPOLATION.check("linear", among=("lie", "lie-unwrap"))
    assert isinstance(RECONSTRUCTION, Registry) and RECONSTRUCTION.check("ls") == "ls"


@pytest.mark.parametrize("shape", ["bar", "tet_bar"])
@pytest.mark.parametrize("reconstruct", RECONSTRUCTION.names)
@pytest.mark.parametrize("method", MESH_INTERPOLATION.names)
def test_every_mesh_interpolation_builds(method, reconstruct, shape):
    from lieshape.meshes.methods import interpolation

    V, F = shapes.bar(segments=(8, 2, 2)) if shape == "bar" else shapes.tet_bar()
    V1 = shapes.twist(V, np.pi / 2)
    if reconstruct == "ls" and method in POISSON_ONLY:
        with pytest.raises(LieshapeError, match="poisson"):
            interpolation(V, V1, F, method, reconstruct)
        return
    path = interpolation(V, V1, F, method, reconstruct)
    diag = np.linalg.norm(np.ptp(V, axis=0))
    np.testing.assert_allclose(path(0.0), V, atol=1e-10 * diag)
    np.testing.assert_allclose(path(1.0), V1, atol=1e-10 * diag)
    assert np.abs(path(0.5) - shapes.twist(V, np.pi / 4)).max() < 0.05 * diag


@pytest.mark.parametrize("method", AFFINE_INTERPOLATION.names)
def test_every_affine_method_builds(method):
    from lieshape.affine import interpolate_maps

    T = np.diag([2.0, 1.5, 1.0, 1.0])
    T[:3, 3] = [0.1, -0.2, 0.3]
    paths, ok = interpolate_maps(T, [0.0, 1.0], method=method)
    assert ok.all()
    np.testing.assert_allclose(paths[0, 0], np.eye(4), atol=1e-12)
    np.testing.assert_allclose(paths[1, 0], T, atol=1e-12)


@pytest.mark.parametrize("method", TRANSFER.names)
def test_every_transfer_method_builds(method):
    from lieshape.transfer import make_transfer

    V, F = shapes.bar(segments=(6, 2, 2))
    Q = 2.0 * V + 1.0
    tr = make_transfer(method, V, F, Q, F)
    np.testing.assert_allclose(tr(V), Q, atol=1e-9)  # the source at rest: the target at rest


@pytest.mark.parametrize("weights", HANDLE_WEIGHTS.names)
@pytest.mark.parametrize("method", DEFORMATION.names)
def test_every_deformation_method_and_weights_build(method, weights, tmp_path):
    from lieshape.cli.main import main
    from lieshape.io.meshes import read_mesh, write_mesh

    V, F = shapes.bar(segments=(8, 2, 2))
    write_mesh(tmp_path / "bar.obj", V, F)
    z = V[F].mean(axis=1)[:, 2]
    bottom, top = np.flatnonzero(z < 0.3), np.flatnonzero(z > 3.7)
    spec = {"handles": [{"faces": bottom.tolist(), "fixed": True},
                        {"faces": top.tolist(), "translate": [0.2, 0.0, 0.1]}]}  # fmt: skip
    (tmp_path / "h.json").write_text(json.dumps(spec))
    args = ["deform", str(tmp_path / "bar.obj"), "--handles", str(tmp_path / "h.json"), "--method", method]
    assert main(args + ["--weights", weights, "-o", str(tmp_path / "out.obj")]) == 0
    X, _ = read_mesh(tmp_path / "out.obj")
    fixed, moved = np.unique(F[bottom]), np.unique(F[top])
    np.testing.assert_allclose(X[fixed], V[fixed], atol=1e-9)  # handles land where asked, whatever the method
    np.testing.assert_allclose(X[moved], V[moved] + [0.2, 0.0, 0.1], atol=1e-9)
