"""Errors lieshape raises. The CLI turns each into one line on stderr: exit code 2 for bad input, 3 for a numerical
failure (see ``lieshape.cli.main``).

- :class:`LieshapeError`: bad input; the message says what is wrong (and, from the CLI, in which file).
  :class:`ArrayShapeError` and :class:`DegenerateElementError` narrow it down.
- :class:`NonFiniteError`: a number that must be finite (an interpolation time t, ...) is NaN or infinite.
- :class:`NumericalError`: the input was valid but a factorisation or an iterative solver failed on it (a matrix
  that should be positive definite was not, a solver did not converge). It is a :class:`LieshapeError` too, so
  every caller that reports lieshape's errors reports it; the CLI tells the two apart.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from numpy.typing import ArrayLike


class LieshapeError(ValueError):
    """Bad input: the message says what is wrong (and, from the CLI, in which file)."""


class ArrayShapeError(LieshapeError):
    """An array argument has the wrong shape: the message names it, the shape expected and the shape given."""


class DegenerateElementError(LieshapeError):
    """Zero-volume / zero-area or inverted elements, or affine maps with det <= 0."""

    def __init__(self, what: str, indices: ArrayLike, total: int):
        import numpy as np  # here, so that importing lieshape.errors (and lieshape) does not import numpy

        self.indices = np.asarray(indices, dtype=int)
        shown = ", ".join(str(i) for i in self.indices[:10])
        more = f", ... ({len(self.indices) - 10} more)" if len(self.indices) > 10 else ""
        super().__init__(f"{len(self.indices)} of {total} {what}: indices [{shown}{more}]")


class NonFiniteError(LieshapeError):
    """A number that must be finite (an interpolation time t, a weight, ...) is NaN or infinite: the message names
    it."""


class NumericalError(LieshapeError):
    """A numerical failure on valid input: a factorisation or a solver failed (not positive definite, did not
    converge). The message says which computation failed and, where there is one, what to try instead."""


class UnrepresentableError(NumericalError):
    """Valid input whose exact result is not representable in float64 (a path extrapolated so far, or a tangent so
    large, that element sizes or positions overflow): the message says what overflowed and for which parameter."""
