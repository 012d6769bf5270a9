"""The relative size tests of mesh validation and of element encoding are scale-invariant without overflow or
underflow (issue 15: well-shaped tets scaled by 1e150 or 1e-150 were refused as degenerate)."""

from __future__ import annotations

import numpy as np
import pytest

from lieshape.elements import encode
from lieshape.errors import DegenerateElementError
from lieshape.io.validate import validate_mesh
from lieshape.shapes.boundary_faces import boundary_faces
from lieshape.shapes.tet_bar import tet_bar


@pytest.mark.parametrize("scale", [1e150, 1e-150, 1e300, 1e-300])
def test_well_shaped_meshes_are_not_degenerate_at_any_scale(scale):
    V, T = tet_bar()
    validate_mesh(V * scale, T)
    validate_mesh(V * scale, boundary_faces(T))
    e = encode(V[T] * scale)
    np.testing.assert_allclose(e.s * scale, encode(V[T]).s, rtol=1e-14)


@pytest.mark.parametrize("scale", [1.0, 1e150, 1e-150])
def test_degenerate_and_inverted_still_refused_at_any_scale(scale):
    V, T = tet_bar()
    flat = V.copy()
    flat[:, 2] *= 1e-14  # squashed flat: zero volume relative to the edges
    with pytest.raises(DegenerateElementError, match="degenerate"):
        validate_mesh(flat * scale, T)
    with pytest.raises(DegenerateElementError):
        encode(flat[T] * scale)
    with pytest.raises(DegenerateElementError, match="inverted"):
        validate_mesh(V * scale, T[:, [1, 0, 2, 3]])
