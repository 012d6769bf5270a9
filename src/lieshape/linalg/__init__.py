"""Sparse linear algebra under every mesh algorithm: Cholesky factors that factor once and solve many times
(``cholesky``) and the selected Green's functions of a sparse SPD matrix that the BBW active-set solver needs
(``green``). Nothing here knows about meshes or Lie groups."""

from .cholesky import AmdCholesky, SparseSolver, cholmod_factor

__all__ = ["AmdCholesky", "SparseSolver", "cholmod_factor"]
