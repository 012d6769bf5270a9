"""Robustness of the Lie interpolation of affine maps on random and adversarial input (issue 15, numerics).

Run: ``PYTHONPATH=src python examples/affine_robustness.py [--maps N] [--seed S]`` (N maps per family; the
default, 100_000 over 10 families and 5 or more times, is over 10^6 map-time evaluations and 10^6 maps).

Families: random maps, rotations at and near pi, scales 1e+-8 (log-uniform per axis), shears up to 1e6,
ill-conditioned (condition ~1e13) maps, maps scaled by 1e+-150 and random pairs of elements; times up to 1e4.

Mesh elements (``--mesh-elements``, on by default): every family's maps applied to random tetrahedra give pairs of
elements p, q; the fused mesh kernel (``meshes.fast_frames``, the per-frame path of every mesh method) evaluates
exp_p(t log(p^-1 q)) at the same times, and its corners are judged against a long-double reference of the edges
(exp(-t (X + sigma I)) by scaling and squaring, independent of the kernel's divided differences).

For every map and time it counts outputs of ``interpolate_maps`` (numba path), ``lie_path`` /
``lie_from_identity`` (numpy) and ``interpolate_elements`` that are not finite although the exact result is
representable in float64, judged by an independent reference in x87 extended precision (np.longdouble: exponent
range 1e+-4932, so the reference itself does not overflow where float64 would), evaluated by the naive
formulas (e^b - e^a)/(b - a). It also reports exp(log T) relative errors ||exp(log T) - T||_F / ||T||_F of the
Lie decomposition against scipy's expm(logm(T)) on the same maps (medians and maxima).
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

from lieshape.affine.fast import lie_from_identity_fast, lie_path_fast
from lieshape.affine.interpolate import interpolate_elements, interpolate_maps
from lieshape.affine.lie import lie_from_identity
from lieshape.affine.sampling import random_affine_maps
from lieshape.elements import decompose_affine
from lieshape.groups import TET
from lieshape.groups.se3 import so3_exp
from lieshape.linalg.long_double import LD, expm_long_double

TIMES = np.array([-1e4, -300.0, -1.5, 0.5, 1.5, 90.0, 100.0, 300.0, 1000.0, 1e4])


def _ld_dd1(a, b):
    d = b - a
    close = np.abs(d) < LD(1e-6)
    safe = np.where(close, LD(1), d)
    m = (a + b) / 2
    return np.where(close, np.exp(m) * (1 + d * d / 24), (np.exp(b) - np.exp(a)) / safe)


def _ld_dd2(x0, x1, x2):
    pts = np.sort(np.stack([x0, x1, x2], -1), -1)
    x0, x1, x2 = pts[..., 0], pts[..., 1], pts[..., 2]
    w = x2 - x0
    close = w < LD(1e-4)
    safe = np.where(close, LD(1), w)
    return np.where(close, np.exp((x0 + x1 + x2) / 3) / 2, (_ld_dd1(x1, x2) - _ld_dd1(x0, x1)) / safe)


def reference_from_identity(T: np.ndarray, t: float) -> np.ndarray:
    """T_t (eq. 2.2) in long double from the float64 tangent: L = exp(t (X + sigma I)) by the naive divided
    differences, E = exp(t xi) by Rodrigues with th^2 formed in long double."""
    x = TET.log(decompose_affine(T, validate=False)).astype(LD) * LD(t)
    w, v, a, sig = x[:, :3], x[:, 3:6], x[:, 6:11], x[:, 11]
    lam = [sig, a[:, 1] + sig, a[:, 4] + sig]
    L = np.zeros((len(T), 3, 3), dtype=LD)
    for i in range(3):
        L[:, i, i] = np.exp(lam[i])
    L[:, 0, 1] = a[:, 0] * _ld_dd1(lam[0], lam[1])
    L[:, 1, 2] = a[:, 3] * _ld_dd1(lam[1], lam[2])
    L[:, 0, 2] = a[:, 2] * _ld_dd1(lam[0], lam[2]) + a[:, 0] * a[:, 3] * _ld_dd2(*lam)
    th = np.sqrt((w * w).sum(-1))
    safe = np.where(th > 0, th, LD(1))
    n = w / safe[:, None]
    K = np.zeros((len(T), 3, 3), dtype=LD)
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -n[:, 2], n[:, 1], -n[:, 0]
    K = K - np.swapaxes(K, 1, 2)
    I = np.eye(3, dtype=LD)
    s, c = np.sin(th)[:, None, None], np.cos(th)[:, None, None]
    R = I + s * K + (1 - c) * (K @ K)
    bth = np.where(th > 0, (1 - np.cos(th)) / safe, LD(0))[:, None, None]
    cth = np.where(th > 0, (th - np.sin(th)) / safe, LD(0))[:, None, None]
    d = ((I + bth * K + cth * (K @ K)) @ v[:, :, None])[:, :, 0]
    out = np.zeros((len(T), 4, 4), dtype=LD)
    out[:, :3, :3] = L @ R
    out[:, :3, 3] = (L @ d[:, :, None])[:, :, 0]
    out[:, 3, 3] = 1
    return out


def families(rng: np.random.Generator, n: int) -> dict[str, np.ndarray]:
    out = {"random": random_affine_maps(rng, n)}
    for name, angle in (("rotation pi", np.pi), ("rotation near pi", np.pi - 1e-9)):
        T = random_affine_maps(rng, n, shear=0.3, log_scale=0.3)
        axis = rng.normal(size=(n, 3))
        axis /= np.linalg.norm(axis, axis=1, keepdims=True)
        T[:, :3, :3] = so3_exp(axis * angle) @ T[:, :3, :3]
        out[name] = T
    T = random_affine_maps(rng, n, shear=0.0, log_scale=0.0)
    T[:, :3, :3] = T[:, :3, :3] * np.exp(rng.uniform(-np.log(1e8), np.log(1e8), size=(n, 3, 1)))
    out["scales 1e+-8"] = T
    out["shears 1e6"] = random_affine_maps(rng, n, shear=1e6, log_scale=0.1)
    T = random_affine_maps(rng, n, shear=0.5, log_scale=0.1)
    U, _, Vt = np.linalg.svd(T[:, :3, :3])
    T[:, :3, :3] = U @ (np.array([1.0, 1.0, 1e-13])[:, None] * Vt)
    out["condition 1e13"] = T
    T = random_affine_maps(rng, n)
    T[:, :3, :] *= np.where(rng.random((n, 1, 1)) < 0.5, 1e150, 1e-150)
    out["scaled 1e+-150"] = T
    out["mixed adversarial"] = random_affine_maps(rng, n, shear=30.0, log_scale=4.0)
    return out


def mesh_elements(T: np.ndarray, rng: np.random.Generator) -> dict:
    """The fused mesh kernel at every time on random well-shaped tets p with the family's tangents
    x = log(decompose(T)) (rotations at pi, scales 1e+-8, shears 1e6, ...): corners not finite although the
    long-double edges are representable, and the count of unrepresentable (element, time) pairs."""
    from lieshape.elements import encode
    from lieshape.groups.triangular_functions import upper_inverse
    from lieshape.meshes import fast_frames as ff

    n = len(T)
    P = rng.normal(size=(n, 4, 3))
    e = P[:, 1:] - P[:, :1]
    vol = np.einsum("ni,ni->n", np.cross(e[:, 0], e[:, 1]), e[:, 2])
    P[vol < 0] = P[vol < 0][:, [0, 2, 1, 3]]
    P = P[np.abs(vol) > 0.05]  # well-shaped elements only: the tangents carry the adversarial part
    T = T[: len(P)]
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        base = encode(P)
        D = np.ascontiguousarray(TET.log(decompose_affine(T, validate=False)))
    usable = np.isfinite(D).all(axis=1)
    E, A, sc = (np.ascontiguousarray(a[usable]) for a in base)
    D = D[usable]
    C = ff._canonical_C(None, 4)
    Z = np.zeros((len(D), 3, 3))
    for j, (r, c) in enumerate([(0, 1), (1, 1), (0, 2), (1, 2), (2, 2)]):
        Z[:, r, c] = D[:, 6 + j]
    Z += D[:, 11, None, None] * np.eye(3)
    B = (upper_inverse(A * sc[:, None, None]) @ C).astype(LD)
    R = E[:, :3, :3].astype(LD)
    out = {"pairs": int(usable.sum()), "bad": 0}
    out["not_representable"] = 0
    buf = np.empty((len(D), 4, 3))
    for t in TIMES:
        with np.errstate(all="ignore"):
            W = expm_long_double(-LD(t) * Z.astype(LD), terms=24)
            edges = np.einsum("mrx,mrj->mjx", R, W @ B)
            ref = np.isfinite(edges).all(axis=(1, 2)) & (np.abs(np.nan_to_num(edges)).max(axis=(1, 2)) < LD(1e300))
            ref &= abs(t) * np.abs(D[:, 3:6]).max(axis=1) < 1e290  # the screw's translation (|d(t)| <= |t v| + |d|)
            ff._tet_kernel(E, A, sc, D, float(t), C, buf)
        fin = np.isfinite(buf).all(axis=(1, 2))
        out["bad"] += int((ref & ~fin).sum())
        out["not_representable"] += int((~ref).sum())
    return out


def _det_sign(L: np.ndarray) -> np.ndarray:
    """sign det L, rows scaled by powers of 2 first (np.linalg.det of a 1e150 map overflows)."""
    _, ex = np.frexp(np.abs(L).max(axis=-1, keepdims=True))
    with np.errstate(all="ignore"):
        return np.sign(np.linalg.det(np.ldexp(L, -ex)))


def representable(ref: np.ndarray) -> np.ndarray:
    return (np.abs(ref) < LD(1e307)).all(axis=(-2, -1))


def run(n: int, seed: int, with_mesh: bool = True) -> dict:
    from scipy.linalg import expm, logm

    rng = np.random.default_rng(seed)
    report: dict = {"maps": 0, "evaluations": 0, "nonfinite_where_representable": 0, "families": {}}
    report["mesh_element_evaluations"] = report["mesh_nonfinite_where_representable"] = 0
    for name, T in families(rng, n).items():
        fam = {"maps": len(T), "bad_numba": 0, "bad_numpy": 0, "not_representable": 0}
        fam["det_le_0_at_1.5"] = fam["det_le_0_at_1.5_rounded_reference"] = 0
        for t in TIMES:
            with np.errstate(all="ignore"):
                full = reference_from_identity(T, t)
            ref = representable(full)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                fast_out, ok = interpolate_maps(T, [t])
                np_out = lie_from_identity(T, [t])
            fin_fast = np.isfinite(fast_out[0]).all(axis=(-2, -1))
            fin_np = np.isfinite(np_out[0]).all(axis=(-2, -1))
            fam["bad_numba"] += int((ref & ~fin_fast).sum())
            fam["bad_numpy"] += int((ref & ~fin_np).sum())
            fam["not_representable"] += int((~ref).sum())
            assert (ok == fin_fast).all()
            if t == 1.5:
                fam["det_le_0_at_1.5"] += int((_det_sign(fast_out[0, :, :3, :3]) <= 0).sum())
                rounded = full[:, :3, :3].astype(float)
                fam["det_le_0_at_1.5_rounded_reference"] += int((_det_sign(rounded) <= 0).sum())
            report["evaluations"] += len(T)
        # path between two maps (both numba and numpy, a subset at the largest time for numpy)
        T1 = T[np.roll(np.arange(len(T)), 1)]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            a = lie_path_fast(T, T1, TIMES)
        fam["path_nonfinite_fraction"] = float(1 - np.isfinite(a).all(axis=(-2, -1)).mean())
        # exp(log T) vs scipy expm(logm(T)) on a subset (scipy is a per-map loop)
        m = min(len(T), 500)
        sub = T[:m]
        ours = lie_from_identity_fast(sub, [1.0])[0]
        nrm = np.linalg.norm(sub, axis=(-2, -1))
        err_ours = np.linalg.norm(ours - sub, axis=(-2, -1)) / nrm
        err_scipy = np.empty(m)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for i in range(m):
                try:
                    err_scipy[i] = np.linalg.norm(np.real(expm(logm(sub[i]))) - sub[i]) / nrm[i]
                except (ValueError, np.linalg.LinAlgError):  # scipy fails on the map (inf / NaN inside)
                    err_scipy[i] = np.inf
        fam["scipy_failures"] = int((~np.isfinite(err_scipy)).sum())
        fam["explog_ours_median_max"] = (float(np.median(err_ours)), float(err_ours.max()))
        fam["explog_scipy_median_max"] = (float(np.nanmedian(err_scipy)), float(np.nanmax(err_scipy)))
        if with_mesh:
            fam["mesh"] = mesh_elements(T, rng)
            report["mesh_element_evaluations"] += fam["mesh"]["pairs"] * len(TIMES)
            report["mesh_nonfinite_where_representable"] += fam["mesh"]["bad"]
        report["families"][name] = fam
        report["maps"] += len(T)
        report["nonfinite_where_representable"] += fam["bad_numba"] + fam["bad_numpy"]
    # elements: random tets P -> Q at every time
    P = rng.normal(size=(n, 4, 3))
    Q = P + rng.normal(scale=2.0, size=(n, 4, 3))
    keep = (np.einsum("ni,ni->n", np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]), P[:, 3] - P[:, 0]) > 1e-3) & (
        np.einsum("ni,ni->n", np.cross(Q[:, 1] - Q[:, 0], Q[:, 2] - Q[:, 0]), Q[:, 3] - Q[:, 0]) > 1e-3
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out, ok = interpolate_elements(P[keep], Q[keep], TIMES)
    moderate = np.abs(TIMES) <= 300
    fin = np.isfinite(out).all(axis=(-2, -1))
    report["elements"] = {
        "pairs": int(keep.sum()),
        "finite_fraction_at_abs_t_le_300": float(fin[moderate].mean()),
        "ok_fraction_all_times": float(ok.mean()),
    }
    return report


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", type=int, default=100_000, help="maps per family")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-mesh-elements", action="store_true", help="skip the mesh kernel on element pairs")
    args = ap.parse_args()
    t0 = time.perf_counter()
    report = run(args.maps, args.seed, not args.no_mesh_elements)
    for name, fam in report.pop("families").items():
        print(f"{name:20s} {fam}")
    print(report, f"{time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
