"""Orientation-preserving affine maps <-> points of M (thesis sec. 2.3.3, Theorem 2.3.1 part 3).

T = A S E with E rigid and A S upper triangular is an RQ decomposition of the linear part: L = (s A) R. We take
R's rows by Gram-Schmidt from the bottom row up, re-orthogonalised once (the first row by a cross product, so R
is orthonormal to rounding and right-handed), then s A = L R^T and the translation of E is (s A)^-1 t.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ArrayShapeError, DegenerateElementError
from ..groups import TET, Element
from ..groups.triangular_functions import upper_inverse
from ..groups.vectors import cross, dot
from .encode import split_scale_shear


def as_map_stack(T: ArrayLike) -> np.ndarray:
    """One 4x4 map or an (n, 4, 4) stack -> (n, 4, 4) floats. Only the shape is checked (ArrayShapeError)."""
    T = np.asarray(T, dtype=float)
    if T.shape == (4, 4):
        T = T[None]
    if T.ndim != 3 or T.shape[1:] != (4, 4):
        raise ArrayShapeError(f"expected one 4x4 map or an (n, 4, 4) stack, got shape {T.shape}")
    return T


def check_affine(T: ArrayLike, what: str = "maps") -> np.ndarray:
    """Validate a stack of 4x4 affine maps: shape, finite, last row [0 0 0 1], det > 0 (relative to the rows'
    norms, see below). Returns (n, 4, 4)."""
    T = as_map_stack(T)
    finite = np.isfinite(T).all(axis=(1, 2))
    if not finite.all():
        raise DegenerateElementError(f"{what} contain NaN or inf", np.flatnonzero(~finite), len(T))
    last = np.abs(T[:, 3] - [0, 0, 0, 1]).max(axis=-1) > 1e-12
    if last.any():
        raise DegenerateElementError(f"{what} have a last row other than [0 0 0 1]", np.flatnonzero(last), len(T))
    # Scale-invariant: each row of L scaled by a power of 2 (exact) to a largest entry in [0.5, 1), then the
    # Hadamard ratio det / prod(row norms) in (0, 1] against 1e-14: no overflow or underflow at any scale (a map
    # times 1e200 is accepted), and a det = 1 shear with entries up to 1e14 is orientation-preserving.
    _, ex = np.frexp(np.abs(T[:, :3, :3]).max(axis=2, keepdims=True))
    L = np.ldexp(T[:, :3, :3], -ex)
    det = np.linalg.det(L)
    rows = np.prod(np.linalg.norm(L, axis=2), axis=1)
    bad = ~(det > 1e-14 * rows)
    if bad.any():
        raise DegenerateElementError(
            f"{what} are not orientation-preserving (det <= 0 or singular)", np.flatnonzero(bad), len(T)
        )
    return T


def decompose_affine(T: ArrayLike, validate: bool = True) -> Element:
    """Affine maps (n, 4, 4) with det > 0 -> Element(E, A, s) with T = A S E (3x3 shear, tet layout)."""
    T = check_affine(T) if validate else np.asarray(T, dtype=float)
    # L and t scaled by one power of 2 (exact) to a largest entry in [0.5, 1): the row norms cannot overflow or
    # underflow at any scale of T; s is scaled back at the end.
    _, ex = np.frexp(np.abs(T[..., :3, :3]).max(axis=(-2, -1)))
    L = np.ldexp(T[..., :3, :3], -ex[..., None, None])
    r1, r2, r3 = L[..., 0, :], L[..., 1, :], L[..., 2, :]
    n3 = np.linalg.norm(r3, axis=-1)
    q3 = r3 / n3[..., None]
    u23 = dot(r2, q3)
    p2 = r2 - u23[..., None] * q3
    again = dot(p2, q3)  # re-orthogonalise once ("twice is enough"): q2 orthogonal to q3 to eps, not eps cond
    p2 = p2 - again[..., None] * q3
    u23 = u23 + again
    n2 = np.linalg.norm(p2, axis=-1)
    q2 = p2 / n2[..., None]
    q1 = cross(q2, q3)
    U = np.zeros(L.shape)
    U[..., 0, 0] = dot(r1, q1)
    U[..., 0, 1] = dot(r1, q2)
    U[..., 0, 2] = dot(r1, q3)
    U[..., 1, 1] = n2
    U[..., 1, 2] = u23
    U[..., 2, 2] = n3
    E = np.zeros(T.shape)
    E[..., :3, :3] = np.stack([q1, q2, q3], axis=-2)
    E[..., :3, 3] = np.einsum("...ij,...j->...i", upper_inverse(U), np.ldexp(T[..., :3, 3], -ex[..., None]))
    E[..., 3, 3] = 1.0
    A, s = split_scale_shear(U)
    return Element(E, A, np.ldexp(s, ex))


def compose_affine(element: Element) -> np.ndarray:
    """Element(E, A, s) -> T = A S E (..., 4, 4)."""
    return TET.to_matrix4(element)
