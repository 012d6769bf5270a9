"""The error classes: bad input (LieshapeError, ArrayShapeError) vs numerical failure (NumericalError), and how the
CLI reports each (one line; exit 2 vs exit 3)."""

from __future__ import annotations

import argparse

import numpy as np
import pytest
import scipy.sparse as sp

from lieshape.affine.lie import interpolate_elements, lie_from_identity, lie_path
from lieshape.cli import main as cli_main
from lieshape.errors import ArrayShapeError, DegenerateElementError, LieshapeError, NumericalError
from lieshape.groups.triangular_functions import EXP, triangular_function
from lieshape.gui.picking import surface_of
from lieshape.linalg.cholesky import AmdCholesky
from lieshape.linalg.green import GreenFunctions


def test_hierarchy():
    """Every lieshape error is a LieshapeError (and so a ValueError, as before); a numerical failure is not bad
    input of any narrower kind."""
    for cls in (ArrayShapeError, DegenerateElementError, NumericalError):
        assert issubclass(cls, LieshapeError)
    assert issubclass(LieshapeError, ValueError)
    assert not issubclass(NumericalError, (ArrayShapeError, DegenerateElementError))


@pytest.mark.parametrize(
    "call, needle",
    [
        (lambda: triangular_function(np.eye(4), EXP), r"\(\.\.\., 2, 2\) or \(\.\.\., 3, 3\), got \(4, 4\)"),
        (lambda: triangular_function(np.zeros((3, 2)), EXP), r"got \(3, 2\)"),
        (lambda: surface_of(np.zeros((5, 2), dtype=int)), r"\(m, 3\) or tetrahedra \(m, 4\), got shape \(5, 2\)"),
        (lambda: lie_path(np.eye(4), np.eye(4), np.zeros((2, 2))), r"1-D array of times, got shape \(2, 2\)"),
        (lambda: lie_from_identity(np.eye(3), [0.5]), r"one 4x4 map or an \(n, 4, 4\) stack, got shape \(3, 3\)"),
        (lambda: interpolate_elements(np.zeros((1, 4, 3)), np.zeros((1, 4, 3)), [[0.5]]), r"got shape \(1, 1\)"),
    ],
)
def test_bad_shapes_are_array_shape_errors(call, needle):
    with pytest.raises(ArrayShapeError, match=needle):
        call()


@pytest.mark.parametrize("factor", [AmdCholesky, GreenFunctions])
def test_indefinite_matrix_is_a_numerical_failure(factor):
    with pytest.raises(NumericalError, match="not positive definite"):
        factor(sp.csr_matrix(np.array([[1.0, 2.0], [2.0, 1.0]])))


def _parser_raising(exc: Exception) -> argparse.ArgumentParser:
    def run(args):
        raise exc

    parser = argparse.ArgumentParser()
    parser.set_defaults(func=run)
    return parser


@pytest.mark.parametrize(
    "exc, code, line",
    [
        (LieshapeError("maps.npy: bad"), cli_main.EXIT_BAD_INPUT, "lieshape: error: maps.npy: bad"),
        (ArrayShapeError("t: wrong shape"), cli_main.EXIT_BAD_INPUT, "lieshape: error: t: wrong shape"),
        (
            NumericalError("did not converge"),
            cli_main.EXIT_NUMERICAL,
            "lieshape: error: numerical failure: did not converge",
        ),
    ],
)
def test_cli_reports_one_line_with_its_exit_code(monkeypatch, capsys, exc, code, line):
    monkeypatch.setattr(cli_main, "build_parser", lambda: _parser_raising(exc))
    assert cli_main.main([]) == code
    assert capsys.readouterr().err.splitlines() == [line]
    assert (cli_main.EXIT_BAD_INPUT, cli_main.EXIT_NUMERICAL) == (2, 3)
