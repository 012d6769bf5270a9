"""Fused numba kernel for one frame of ``lie-winding`` (``meshes.winding.WindingInterpolation.corners``).

One loop over the elements with scalar intermediates: the twist R_a(t Phi) and the swing exp(t w) (Rodrigues),
the straight stretch (1 - t) I + t U, the chord correction, and the centroid's screw path exp(t xi) (SE(3), with
the V matrix). Self-contained (no helpers from other modules, so numba's per-file cache stays valid); Taylor series
below 0.5 rad agree with ``groups.se3`` to rounding. ``tests/test_winding.py`` compares it with the numpy reference.
"""

from __future__ import annotations

import math

import numpy as np

try:
    from numba import njit

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised only without numba
    HAVE_NUMBA = False


# sin(th)/th, (1 - cos th)/th^2, (th - sin th)/th^3 as series in th^2 (used below 0.5 rad)
_SA = tuple((-1) ** k / math.factorial(2 * k + 1) for k in range(7))
_SB = tuple((-1) ** k / math.factorial(2 * k + 2) for k in range(7))
_SC = tuple((-1) ** k / math.factorial(2 * k + 3) for k in range(7))

if HAVE_NUMBA:

    @njit(cache=True)
    def _series(x, c0, c1, c2, c3, c4, c5, c6):
        return c0 + x * (c1 + x * (c2 + x * (c3 + x * (c4 + x * (c5 + x * c6)))))

    @njit(cache=True)
    def _sin_cos1(x):
        """sin(x) and cos(x) - 1; Taylor polynomials (to x^15, error < 1e-16) for |x| < 0.5, libm beyond."""
        if abs(x) >= 0.5:
            return math.sin(x), math.cos(x) - 1.0
        y = x * x
        s = _series(y, 1.0, -1 / 6, 1 / 120, -1 / 5040, 1 / 362880, -1 / 39916800, 1 / 6227020800)
        c = _series(y, -0.5, 1 / 24, -1 / 720, 1 / 40320, -1 / 3628800, 1 / 479001600, -1 / 87178291200)
        return x * s, y * c

    @njit(cache=True)
    def _coefficients(theta):
        t2 = theta * theta
        if theta < 0.5:
            a = _series(t2, _SA[0], _SA[1], _SA[2], _SA[3], _SA[4], _SA[5], _SA[6])
            b = _series(t2, _SB[0], _SB[1], _SB[2], _SB[3], _SB[4], _SB[5], _SB[6])
            c = _series(t2, _SC[0], _SC[1], _SC[2], _SC[3], _SC[4], _SC[5], _SC[6])
        else:
            s = math.sin(theta)
            h = math.sin(0.5 * theta)
            a = s / theta
            b = 2.0 * h * h / t2
            c = (theta - s) / (t2 * theta)
        return a, b, c

    @njit(cache=True)
    def _rotation(w0, w1, w2, R):
        """R (3, 3) <- exp of the rotation vector (w0, w1, w2)."""
        theta = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
        a, b, _ = _coefficients(theta)
        diag = 1.0 - b * theta * theta
        R[0, 0] = b * w0 * w0 + diag
        R[0, 1] = b * w0 * w1 - a * w2
        R[0, 2] = b * w0 * w2 + a * w1
        R[1, 0] = b * w1 * w0 + a * w2
        R[1, 1] = b * w1 * w1 + diag
        R[1, 2] = b * w1 * w2 - a * w0
        R[2, 0] = b * w2 * w0 - a * w1
        R[2, 1] = b * w2 * w1 + a * w0
        R[2, 2] = b * w2 * w2 + diag

    @njit(cache=True)
    def winding_corners(t, Phi, axis, w_swing, stretched, offsets, rate, r_centre, xi, c0, placed, out, weights,
                        labels, placement):  # fmt: skip
        """Corners (m, k, 3) of every element at t into ``out`` (see ``WindingInterpolation.corners``), and per
        component the placement's weighted corner sum ``sum_i weights_i sum_v corner_iv`` into ``placement``
        (n_components, 3; element i's component ``labels[i]``). The chord terms are rebuilt per corner from
        ``rate`` and ``r_centre`` (cheaper than reading them: the loop is memory-bound); elements not ``placed``
        keep their rest centroid, which the Poisson right-hand side does not see. ``offsets`` (m, k - 1, 3) are the
        first corners' offsets e_v from the centroid and ``stretched`` their images U e_v (the last corner's are
        minus their sums): (1 - t) e_v + t U e_v is the straight stretch, with less to read than U and e."""
        m, k = offsets.shape[0], offsets.shape[1] + 1
        placement[:] = 0.0
        Rc, R = np.empty((3, 3)), np.empty((3, 3))
        o, y, se, su = np.empty(3), np.empty((k, 3)), np.empty(3), np.empty(3)
        s = 1.0 - t
        for i in range(m):
            a0, a1, a2 = axis[i, 0], axis[i, 1], axis[i, 2]
            # R = R_a(t Phi) exp(t w): the product of two unit quaternions, then its matrix
            sh, ch1 = _sin_cos1(0.5 * t * Phi[i])
            ax, ay, az, aw = sh * a0, sh * a1, sh * a2, 1.0 + ch1
            w0, w1, w2 = t * w_swing[i, 0], t * w_swing[i, 1], t * w_swing[i, 2]
            th = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
            hs, hc1 = _sin_cos1(0.5 * th)
            f = 0.5 * (1.0 - th * th / 24.0) if th < 1e-4 else hs / th  # sin(th / 2) / th
            bx, by, bz, bw = f * w0, f * w1, f * w2, 1.0 + hc1
            qx = aw * bx + bw * ax + ay * bz - az * by
            qy = aw * by + bw * ay + az * bx - ax * bz
            qz = aw * bz + bw * az + ax * by - ay * bx
            qw = aw * bw - ax * bx - ay * by - az * bz
            R[0, 0] = 1.0 - 2.0 * (qy * qy + qz * qz)
            R[0, 1] = 2.0 * (qx * qy - qz * qw)
            R[0, 2] = 2.0 * (qx * qz + qy * qw)
            R[1, 0] = 2.0 * (qx * qy + qz * qw)
            R[1, 1] = 1.0 - 2.0 * (qx * qx + qz * qz)
            R[1, 2] = 2.0 * (qy * qz - qx * qw)
            R[2, 0] = 2.0 * (qx * qz - qy * qw)
            R[2, 1] = 2.0 * (qy * qz + qx * qw)
            R[2, 2] = 1.0 - 2.0 * (qx * qx + qy * qy)
            g0, g1, g2 = c0[i, 0], c0[i, 1], c0[i, 2]
            if placed[i]:  # centroid: exp(t xi) applied to c0, xi = (omega, v): R_c c0 + V v
                w0, w1, w2 = t * xi[i, 0], t * xi[i, 1], t * xi[i, 2]
                v0, v1, v2 = t * xi[i, 3], t * xi[i, 4], t * xi[i, 5]
                theta = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
                _, b, c = _coefficients(theta)
                _rotation(w0, w1, w2, Rc)
                x0, x1, x2 = w1 * v2 - w2 * v1, w2 * v0 - w0 * v2, w0 * v1 - w1 * v0
                y0, y1, y2 = w1 * x2 - w2 * x1, w2 * x0 - w0 * x2, w0 * x1 - w1 * x0
                g0 = Rc[0, 0] * c0[i, 0] + Rc[0, 1] * c0[i, 1] + Rc[0, 2] * c0[i, 2] + v0 + b * x0 + c * y0
                g1 = Rc[1, 0] * c0[i, 0] + Rc[1, 1] * c0[i, 1] + Rc[1, 2] * c0[i, 2] + v1 + b * x1 + c * y1
                g2 = Rc[2, 0] * c0[i, 0] + Rc[2, 1] * c0[i, 1] + Rc[2, 2] * c0[i, 2] + v2 + b * x2 + c * y2
            kr = rate[i]
            se[:] = 0.0
            su[:] = 0.0
            for v in range(k):
                if v < k - 1:
                    e0, e1, e2 = offsets[i, v, 0], offsets[i, v, 1], offsets[i, v, 2]
                    u0, u1, u2 = stretched[i, v, 0], stretched[i, v, 1], stretched[i, v, 2]
                    se[0] += e0
                    se[1] += e1
                    se[2] += e2
                    su[0] += u0
                    su[1] += u1
                    su[2] += u2
                else:
                    e0, e1, e2 = -se[0], -se[1], -se[2]
                    u0, u1, u2 = -su[0], -su[1], -su[2]
                o[0] = s * e0 + t * u0
                o[1] = s * e1 + t * u1
                o[2] = s * e2 + t * u2
                if kr != 0.0:
                    along = e0 * a0 + e1 * a1 + e2 * a2
                    d = kr * along
                    r0 = r_centre[i, 0] + e0 - along * a0
                    r1 = r_centre[i, 1] + e1 - along * a1
                    r2 = r_centre[i, 2] + e2 - along * a2
                    st, ct1 = _sin_cos1(t * d)
                    s1, c1 = _sin_cos1(d)
                    f1 = st - t * s1
                    f2 = ct1 - t * c1
                    o[0] += f1 * (a1 * r2 - a2 * r1) + f2 * r0
                    o[1] += f1 * (a2 * r0 - a0 * r2) + f2 * r1
                    o[2] += f1 * (a0 * r1 - a1 * r0) + f2 * r2
                for p in range(3):
                    y[v, p] = R[p, 0] * o[0] + R[p, 1] * o[1] + R[p, 2] * o[2]
            for v in range(k):
                out[i, v, 0] = y[v, 0] + g0
                out[i, v, 1] = y[v, 1] + g1
                out[i, v, 2] = y[v, 2] + g2
            w = weights[i]
            if w != 0.0:
                j = labels[i]
                s0, s1, s2 = k * g0, k * g1, k * g2
                for v in range(k):
                    s0 += y[v, 0]
                    s1 += y[v, 1]
                    s2 += y[v, 2]
                placement[j, 0] += w * s0
                placement[j, 1] += w * s1
                placement[j, 2] += w * s2
        return out
