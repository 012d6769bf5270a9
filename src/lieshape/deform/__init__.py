"""Interactive and data-driven deformation (thesis ch. 3).

- ``handles``: handles (element sets) and their motions, the ``--handles`` JSON;
- ``weights`` / ``bbw``: biharmonic and bounded biharmonic weights of the handles on the dual graph (sec. 3.3.2);
- ``deformer``: ``Deformer``, Alg. 1 (one-step deformation blended in the Lie algebra), set up once, per pose;
- ``data_driven``: ``DeformationSpace``, Alg. 2 (PCA of example poses in the Lie algebra);
- ``arap``: libigl's as-rigid-as-possible deformation, the baseline; ``metrics``: how good a deformation is.

>>> import numpy as np
>>> from lieshape import shapes
>>> from lieshape.deform import Deformer, Motion
>>> V, F = shapes.bar()
>>> z = V[F].mean(axis=1)[:, 2]
>>> bottom, top = np.flatnonzero(z < 0.1), np.flatnonzero(z > z.max() - 0.1)
>>> deformer = Deformer(V, F, [bottom, top], weights="biharmonic")  # set up once
>>> X = deformer.update([Motion(fixed=True), Motion(translation=np.array([0, 0, 0.5]))])  # per pose
>>> bool(abs(X[:, 2].max() - V[:, 2].max() - 0.5) < 1e-9)
True
"""

from .arap import ArapDeformer, arap_deform
from .data_driven import DeformationSpace
from .deformer import Deformer, deform
from .handles import Handle, Motion, handle_targets, parse_handles, read_handles
from .weights import bbw_dual, biharmonic_dual, biharmonic_energy

__all__ = [
    "ArapDeformer",
    "DeformationSpace",
    "Deformer",
    "Handle",
    "Motion",
    "arap_deform",
    "bbw_dual",
    "biharmonic_dual",
    "biharmonic_energy",
    "deform",
    "handle_targets",
    "parse_handles",
    "read_handles",
]
