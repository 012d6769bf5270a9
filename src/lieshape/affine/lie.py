"""Affine interpolation on M = SE(3) x G_A x G_S (thesis ch. 2, eq. 2.2-2.4).

Each map is decomposed T = A S E (Theorem 2.3.1) and moved along the geodesic of M:
``p(t) = p0 exp(t log(p0^-1 p1))`` (eq. 2.4), whose from-the-identity case is
``T_t = exp(t log A) exp(t log S) exp(t log E)`` (eq. 2.2). Defined for every orientation-preserving map and
every finite real t (extrapolation included). The linear part s(t) A(t) is formed as one exponential
(``ShearGroup.scaled_exp``), so the result is finite wherever the exact one is representable in float64 (at large
|t| the shear and the scale alone may overflow and underflow while their product does not); where it is not
representable the entries are NaN and ``ok`` is False for that map (``finite_or_nan``). t = NaN or inf raises
``NonFiniteError``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..elements import Canonical, as_map_stack, decompose_affine, encode, group_of
from ..elements.canonical import default_canonical
from ..elements.encode import decode_aligned
from ..errors import ArrayShapeError, NonFiniteError
from ..groups import SE3, TET, Element, ProductGroup
from ..groups.product import affine_compose_linear
from ..groups.triangular_functions import EXP, triangular_function, upper_inverse


def _as_times(t: ArrayLike) -> np.ndarray:
    t = np.atleast_1d(np.asarray(t, dtype=float))
    if t.ndim != 1:
        raise ArrayShapeError(f"t must be a scalar or a 1-D array of times, got shape {t.shape}")
    if not np.isfinite(t).all():
        raise NonFiniteError(f"t must be finite numbers, got {t[~np.isfinite(t)][0]}")
    return t


def finite_or_nan(paths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Paths (len(t), n, ...) -> (paths, ok (n,)): every (time, element) with a non-finite entry, i.e. whose exact
    result is not representable in float64, becomes NaN throughout, and ok is False for those n."""
    axes = tuple(range(2, paths.ndim))
    finite = np.isfinite(paths).all(axis=axes)
    if finite.all():
        return paths, np.ones(paths.shape[1], dtype=bool)
    paths = paths.copy()
    paths[~finite] = np.nan
    return paths, finite.all(axis=0)


def nearer_end(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(late, tau): late where 1/2 < t < 3/2, there the geodesic is evaluated from its end point q as
    q exp((t - 1) x) (= p exp(t x), q = p exp(x)), tau = t - 1; elsewhere from p, tau = t.

    Why: the tangent of an ill-conditioned map can be far larger than the map (a shear with entries 1e6 has a log
    with entries ~1e12 whose exp cancels back to 1e6; an L with a tiny singular value has a huge rigid
    translation d = L^-1 tau), so p exp(t x) near t = 1 carries an error eps |x| that the result does not
    have: exp(log T) would be 1e4 to 1e10 times worse than scipy's expm(logm(T)). From the nearer end the error
    vanishes at both ends and, in between, is eps relative to the result. Beyond 3/2 (or below 1/2) from p:
    exp((t - 1) x) could overflow where q exp((t - 1) x) does not.
    """
    late = (t > 0.5) & (t < 1.5)
    return late, np.where(late, t - 1.0, t)


def affine_geodesic(
    G: ProductGroup, p: Element | None, q: Element, tau_q: np.ndarray, x: np.ndarray, t: np.ndarray
) -> np.ndarray:
    """The affine maps (len(t), n, 4, 4) of the geodesic p exp(t x) from p to q = p exp(x) of M (eq. 2.4; p = None:
    the identity, eq. 2.2); tau_q (n, 3) is the translation of q's map, which is also its start late.

    Three stable forms: the scale and the shear are one exponential (``ShearGroup.scaled_exp``); the geodesic is
    evaluated from its nearer end (``nearer_end``); and late its translation is not L(t) (R_q d_g + d_q), with
    g = exp((t - 1) x) = (E_g, Y), but ``tau_q + L_q (Y - I) d_q + L(t) R_q d_g`` (L_q d_q = tau_q; Y - I with
    expm1 on its diagonal), and from the identity, where Y commutes with L_q, ``Y tau_q + L(t) R_q d_g``: d_q =
    L_q^-1 tau_q is huge on ill-conditioned maps and L_q d_q would cost eps cond(L_q) |tau_q|.
    """
    xE, xA, xs = (x[..., sl] for sl in G.slices)
    late, tau = nearer_end(t)
    tt = tau.reshape(t.shape + (1,) * x.ndim)
    Eg = SE3.exp(tt * xE)
    M = G.shear.hat(tt * xA)
    for i in range(M.shape[-1]):
        M[..., i, i] += (tt * xs)[..., 0]
    Y = triangular_function(M, EXP)
    lt = late.reshape(t.shape + (1,) * (x.ndim + 1))
    E0, L0 = (Eg, Y) if p is None else (p.E @ Eg, _linear(p) @ Y)
    E, L = np.where(lt, q.E @ Eg, E0), np.where(lt, _linear(q) @ Y, L0)
    T = affine_compose_linear(L, E)
    if late.any():
        Ym = Y.copy()
        idx = np.arange(Y.shape[-1])
        Ym[..., idx, idx] = np.expm1(M[..., idx, idx])  # Y - I
        rigid = L @ np.einsum("...ij,...j->...i", q.E[..., :3, :3], Eg[..., :3, 3])[..., None]
        if p is None:
            start = (Y @ tau_q[..., None])[..., 0]
        else:
            start = tau_q + (_linear(q) @ (Ym @ q.E[..., :3, 3, None]))[..., 0]
        T[..., :3, 3] = np.where(lt[..., 0], start + rigid[..., 0], T[..., :3, 3])
    return T


def _linear(p: Element) -> np.ndarray:
    """L = s A of an element."""
    return p.A * np.asarray(p.s)[..., None, None]


def lie_path(T0: ArrayLike, T1: ArrayLike, t: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Maps (n, 4, 4) -> paths (len(t), n, 4, 4) and ok (n,): eq. 2.4 between decompositions (ok False, and NaN,
    where the result is not representable).

    >>> T = np.diag([2.0, 2.0, 2.0, 1.0])
    >>> float(lie_path(np.eye(4)[None], T[None], [0.5])[0][0, 0, 0, 0])  # sqrt(2)
    1.414213562373095
    """
    t = _as_times(t)
    T0, T1 = as_map_stack(T0), as_map_stack(T1)
    p0 = decompose_affine(T0, validate=False)
    p1 = decompose_affine(T1, validate=False)
    x = TET.between(p0, p1)
    with np.errstate(over="ignore", invalid="ignore"):  # not representable: NaN and ok False below
        return finite_or_nan(affine_geodesic(TET, p0, p1, T1[:, :3, 3], x, t))


def lie_from_identity(T: ArrayLike, t: ArrayLike) -> np.ndarray:
    """T_t of eq. 2.2 for maps (n, 4, 4): (len(t), n, 4, 4); NaN where the result is not representable."""
    t = _as_times(t)
    T = as_map_stack(T)
    q = decompose_affine(T, validate=False)
    x = TET.log(q)
    with np.errstate(over="ignore", invalid="ignore"):
        return finite_or_nan(affine_geodesic(TET, None, q, T[:, :3, 3], x, t))[0]


def interpolate_elements(P: ArrayLike, Q: ArrayLike, t: ArrayLike, canonical: Canonical | None = None) -> np.ndarray:
    """Tetrahedra (n, 4, 3) or triangles (n, 3, 3) P -> Q along eq. 2.4: vertices (len(t), n, k, 3).

    Invariant to the choice of canonical element (Theorem 2.5.1), reversible (Lemma 2.4.5).
    """
    t = _as_times(t)
    P = np.asarray(P, dtype=float)
    G = group_of(P.shape[1])
    p, q = encode(P, canonical), encode(Q, canonical)
    x = G.between(p, q)
    xE, xA, xs = (x[..., sl] for sl in G.slices)
    late, tau = nearer_end(t)
    tt = tau.reshape(t.shape + (1,) * x.ndim)
    late = late.reshape(t.shape + (1,) * (x.ndim + 1))
    C = (canonical or default_canonical(P.shape[1])).C
    with np.errstate(over="ignore", invalid="ignore"):
        E = np.where(late, q.E, p.E) @ SE3.exp(tt * xE)
        # aligned edges V_m(t) = L(t)^-1 C = exp(-tau (X + sigma I)) V_m(end): no inverse of an overflowing L(t)
        V0 = np.where(late, upper_inverse(_linear(q)) @ C, upper_inverse(_linear(p)) @ C)
        Vm = G.shear.scaled_exp(-tt * xA, (-tt * xs)[..., 0]) @ V0
        return finite_or_nan(decode_aligned(E, Vm))[0]
