"""What every mesh path shares (thesis ch. 5): the pair check, the placement weights and the reference frame.

The path modules (``interpolate``, ``segmented``, ``winding``) and the fused frames (``fast_frames``) import this
module; it imports none of them, so imports inside ``lieshape.meshes`` run one way: this module, then the methods,
then ``methods`` (the factory over all of them).

Placement: a Poisson reconstruction fixes a mesh's shape from the elements' linear parts; its translation comes from
the elements' own positions along their paths, weighted towards the elements that turn least,
w_i = r_i exp(-(theta_i / PLACEMENT_ANGLE)^2) with theta_i the element's rotation angle and r_i a reliability
(1 unless the method knows better). A nearly still element's path is nearly a translation, which every method
agrees on, while a strongly turning element's screw path is the least trustworthy.
"""

from __future__ import annotations

import numpy as np

from ..elements import decode, element_maps
from ..errors import LieshapeError, NonFiniteError, UnrepresentableError
from .encoding import MeshTangent
from .reconstruct import LeastSquaresReconstructor

__all__ = [
    "PLACEMENT_ANGLE",
    "check_pair",
    "check_time",
    "finite_result",
    "placement_weights",
    "reconstruct_at",
    "reconstruct_elements",
]

PLACEMENT_ANGLE = 0.5  # radians: elements turning much more than this hardly place the mesh


def check_pair(V0, V1, F) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(V0, V1, F)`` as float, float and int64 arrays; LieshapeError when the meshes differ in vertex count."""
    V0 = np.asarray(V0, dtype=float)
    V1 = np.asarray(V1, dtype=float)
    if V0.shape != V1.shape:
        raise LieshapeError(f"the two meshes differ in vertex count: {V0.shape[0]} vs {V1.shape[0]}")
    return V0, V1, np.asarray(F, dtype=np.int64)


def check_time(t) -> float:
    """t as a float; NonFiniteError when it is NaN or infinite (a path is defined for every real t only)."""
    t = float(t)
    if not np.isfinite(t):
        raise NonFiniteError(f"t must be a finite number, got {t}")
    return t


def finite_result(X: np.ndarray, t: float, what: str = "vertices", hint: str = "use a smaller |t|") -> np.ndarray:
    """X itself when every entry is finite; UnrepresentableError otherwise. The kernels compute the scaled shears
    as one exponential each, so a non-finite entry means that the exact result overflows float64 (not a NaN of
    the method): say so rather than return it."""
    if not np.isfinite(X).all():
        raise UnrepresentableError(
            f"the path at t = {t:g} is not representable in float64: its {what} overflow ({hint})"
        )
    return X


def placement_weights(turning: np.ndarray, reliability=1.0) -> np.ndarray:
    """Per-element translation weights ``reliability * exp(-(turning / PLACEMENT_ANGLE)^2)`` (module docstring).

    >>> [round(float(w), 4) for w in placement_weights(np.array([0.0, 0.5, 1.0]))]
    [1.0, 0.3679, 0.0183]
    """
    return reliability * np.exp(-((turning / PLACEMENT_ANGLE) ** 2))


def reconstruct_at(tangent: MeshTangent, reconstructor, t: float, canonical=None, weights=None) -> np.ndarray:
    """Vertices of exp_{base}(t D) (Alg. 5 at t): decode each element, then reconstruct; the reference that the
    fused ``fast_frames.FastFrames`` reproduces."""
    return reconstruct_elements(tangent.at(t), reconstructor, canonical, weights)


def reconstruct_elements(elements, reconstructor, canonical=None, weights=None) -> np.ndarray:
    """Vertices from every element's point of M: decode each element, then reconstruct (Poisson placed by
    ``weights``, or the least squares with the elements' linear parts)."""
    corners = decode(elements, canonical)
    if isinstance(reconstructor, LeastSquaresReconstructor):
        return reconstructor(corners, linear=element_maps(elements, canonical)[:, :3, :3])
    return reconstructor(corners, translation_weights=weights)
