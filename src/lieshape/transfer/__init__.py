"""Deformation transfer and pose transfer (thesis ch. 4): registered meshes, or different meshes through markers.

- ``markers``: marker pairs (``.cons`` / ``.json``), vertex markers on the dual graph;
- ``correspondence``: Alg. 4, a dense face correspondence by matching bounded biharmonic weights, or Sumner &
  Popovic 2004's closest-point correspondence (``registration``: the source registered onto the target);
- ``frame_relative``: the closed forms of Alg. 3 and pose transfer for registered meshes, and their fused kernel;
- ``deformation_transfer``: ``DeformationTransfer`` (methods ``lie``, ``rotation-only``), setup once, per pose;
- ``sumner``: Sumner & Popovic 2004, the baseline;
- ``make_transfer``: one factory for all methods.
"""

from __future__ import annotations

from ..errors import LieshapeError
from ..registry import TRANSFER
from .correspondence import (
    Correspondence,
    closest_point_correspondence,
    dense_correspondence,
    marker_correspondence,
    match_weights,
)
from .deformation_transfer import DeformationTransfer
from .markers import Markers, read_markers, vertex_faces
from .sumner import SumnerTransfer

__all__ = [
    "METHODS",
    "Correspondence",
    "DeformationTransfer",
    "Markers",
    "SumnerTransfer",
    "closest_point_correspondence",
    "dense_correspondence",
    "make_transfer",
    "marker_correspondence",
    "match_weights",
    "read_markers",
    "vertex_faces",
]

METHODS = TRANSFER.names


def make_transfer(
    method, source_ref, source_faces, target_ref, target_faces, *, correspondence=None, pose=False, align=False
):
    """A transfer object for ``method`` (a name of ``registry.TRANSFER``): call it with a source pose (n_P, 3),
    get target vertices.

    ``align`` (markers only, lie methods): carry the deformation through the rotation that best maps the source
    markers onto the target's, for a target that stands turned. Pose transfer (``pose=True``) moves the difference
    between the references onto each source pose; with ``sumner`` it is Sumner's transfer with the roles swapped
    (one factorisation per pose).

    >>> import numpy as np
    >>> from lieshape import shapes
    >>> V, F = shapes.bar(segments=(6, 2, 2))
    >>> Q = 2.0 * V + 1.0                            # the target: a scaled, moved copy
    >>> tr = make_transfer("lie", V, F, Q, F)
    >>> P1 = shapes.twist(V, np.pi / 2)
    >>> bool(np.allclose(tr(P1), 2.0 * P1 + 1.0))
    True
    """
    TRANSFER.check(method)
    if method == "sumner":
        if align:
            raise LieshapeError("align is for the lie methods; Sumner's transfer works in world coordinates")
        if pose:
            return _SumnerPose(source_ref, source_faces, target_ref, target_faces, correspondence)
        return SumnerTransfer(source_ref, source_faces, target_ref, target_faces, correspondence=correspondence)
    return DeformationTransfer(
        source_ref,
        source_faces,
        target_ref,
        target_faces,
        correspondence=correspondence,
        method=method,
        pose=pose,
        align=align,
    )


class _SumnerPose:
    """Sumner pose transfer: the gradients from source reference to target reference applied on each pose."""

    def __init__(self, source_ref, source_faces, target_ref, target_faces, correspondence):
        import numpy as np

        if correspondence is not None or not np.array_equal(source_faces, target_faces):
            raise LieshapeError("pose transfer needs registered meshes (one connectivity, no markers)")
        self.P0, self.F, self.Q0 = source_ref, source_faces, target_ref

    def __call__(self, source_pose):
        return SumnerTransfer(self.P0, self.F, source_pose, self.F)(self.Q0)
