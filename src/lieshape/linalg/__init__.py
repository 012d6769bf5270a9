"""Sparse linear algebra under every mesh algorithm: Cholesky factors that factor once and solve many times
(``cholesky``), the supernodal LDL^T factor with its path solves (``supernodal``), the selected Green's functions of
a sparse SPD matrix that the BBW active-set solver needs (``green``) and the dense kernels on their lower-triangle
Gram matrices (``dense``). Nothing here knows about meshes or Lie groups."""

from .cholesky import AmdCholesky, SparseSolver, cholmod_factor

__all__ = ["AmdCholesky", "SparseSolver", "cholmod_factor"]
