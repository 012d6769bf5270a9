"""Handle weights on the dual graph (thesis sec. 3.4), the entry point the CLI, the GUI, the Deformer and deformation
transfer use: :func:`bbw_dual` (bounded biharmonic weights, the optimum of the coupled QP), :func:`biharmonic_dual`
(the same without the bounds) and :func:`biharmonic_energy`. The solvers are in :mod:`lieshape.deform.bbw`.
"""

from .bbw import CLEANUP_TOL, SOLVERS, bbw_dual, biharmonic_dual, biharmonic_energy

__all__ = ["CLEANUP_TOL", "SOLVERS", "bbw_dual", "biharmonic_dual", "biharmonic_energy"]
