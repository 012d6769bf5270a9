"""Fused numba kernel for one pose of the marker transfer (``DeformationTransfer``, Alg. 4) with one source face per
target face: ``DeformationTransfer._general_corners_reference``'s single-face branch in one parallel loop.

Target face i with source face j: the source's edge frame F_P1,j (edges and the unit normal; tets the third edge)
from the pose, the target's edges E_i = (R F_P1,j) B_i with B_i = F_P0,j^-1 R^T E_Q0,i (precomputed), the centroid
c_i = c_Q0,i + sigma R (c_P1,j - c_P0,j), corners u0 = c_i - sum(E_i) / k, u0 + E_i. Each element writes only its
own corners, so any thread count gives the same bits; the products are summed in another order than numpy's
matmul (rounding-level differences, tested to 1e-12).
"""

from __future__ import annotations

import math

from numba import njit, prange

from ..groups.kernel_cache import guard


@njit(cache=True, parallel=True)
def single_face_corners(V1, FP, j_of, B, R, sigma, cP0, cQ0, out):
    """Corners (m, k, 3) into ``out``: target face i from source face ``j_of[i]`` of the pose V1 (n_P, 3), FP the
    source faces (m_P, k), B (m, 3, k - 1), R (3, 3), cP0 (m_P, 3) and cQ0 (m, 3) the reference centroids."""
    k = FP.shape[1]
    d = k - 1
    for i in prange(out.shape[0]):
        j = j_of[i]
        q0, q1, q2 = FP[j, 0], FP[j, 1], FP[j, 2]
        x0, y0, z0 = V1[q0, 0], V1[q0, 1], V1[q0, 2]
        # the source's edge frame columns: e1, e2 and the unit normal (edge_frames, normal="unit") or e3
        a0, a1, a2 = V1[q1, 0] - x0, V1[q1, 1] - y0, V1[q1, 2] - z0
        b0, b1, b2 = V1[q2, 0] - x0, V1[q2, 1] - y0, V1[q2, 2] - z0
        c0 = x0 + V1[q1, 0] + V1[q2, 0]
        c1 = y0 + V1[q1, 1] + V1[q2, 1]
        c2 = z0 + V1[q1, 2] + V1[q2, 2]
        if k == 4:
            q3 = FP[j, 3]
            n0, n1, n2 = V1[q3, 0] - x0, V1[q3, 1] - y0, V1[q3, 2] - z0
            c0 += V1[q3, 0]
            c1 += V1[q3, 1]
            c2 += V1[q3, 2]
        else:
            n0 = a1 * b2 - a2 * b1
            n1 = a2 * b0 - a0 * b2
            n2 = a0 * b1 - a1 * b0
            length = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
            if not length > 0.0:
                length = 1.0
            n0, n1, n2 = n0 / length, n1 / length, n2 / length
        g0, g1, g2 = c0 / k - cP0[j, 0], c1 / k - cP0[j, 1], c2 / k - cP0[j, 2]
        for x in range(3):  # row x of the target edges R F B, their sum, the centroid, the corners
            r0, r1, r2 = R[x, 0], R[x, 1], R[x, 2]
            f0 = r0 * a0 + r1 * a1 + r2 * a2  # (R F)[x, :]
            f1 = r0 * b0 + r1 * b1 + r2 * b2
            f2 = r0 * n0 + r1 * n1 + r2 * n2
            s = 0.0
            for a in range(d):
                s += f0 * B[i, 0, a] + f1 * B[i, 1, a] + f2 * B[i, 2, a]
            u0 = cQ0[i, x] + sigma * (g0 * r0 + g1 * r1 + g2 * r2) - s / k
            out[i, 0, x] = u0
            for a in range(d):
                out[i, a + 1, x] = u0 + (f0 * B[i, 0, a] + f1 * B[i, 1, a] + f2 * B[i, 2, a])
    return out


guard(__name__)
