"""The groups' closed forms on scalars, for numba kernels (thesis App. A): SO(3), SE(3), quaternions and decode;
G_A's (divided differences, shear exp / log / compose) are in ``groups.shear_kernels``, as the numpy groups are
split (``groups.se3``; ``groups.shear`` and ``groups.triangular_functions``).

Each helper is an ``@njit`` function of scalars returning scalars (tuples), so a kernel that calls it in a loop
keeps every intermediate in registers; LLVM inlines them into the caller. They mirror the numpy reference
operation by operation and branch by branch, with the reference's series coefficients and thresholds:

- SO(3) / SE(3) (``groups.se3``, App. A.3.1-A.3.2): Rodrigues' coefficients a = sin(th)/th, b = (1 - cos th)/th^2,
  c = (th - sin th)/th^3 by their Taylor series below th = ``RODRIGUES_SERIES`` (1), the V^-1 coefficient
  e = (1 - (th/2) cot(th/2))/th^2 below ``VINV_SERIES`` (0.1), Shepperd's quaternion with the largest component,
  the quaternion's rotation-vector ratio by its series below |v| = ``ROTVEC_SERIES`` (1e-4); above th = 1 exp
  applies the coefficients to the unit axis (no th^2 |v| term, no overflow at large angles, ``se3``'s
  docstring). Unit quaternions (``groups.quaternions``) are built from the same coefficients:
  exp(w / 2) = (sin(th/2)/th w, cos(th/2)).
- G_S (``groups.scale``): s = exp(sigma), applied by the callers as a factor.
- decode (``elements.encode.decode``, eq. 2.1): the aligned edge matrix V_m = upper_inverse(A s) @ C of a composed
  shear, the element's edges R^T V_m and its corners u0 = -R^T d, u0 + edges.
- rigid compose: [Ra da] [Rb db] on scalars.

Every helper but ``sin_cos1`` is ``inline="always"``: numba inlines it into the calling kernel's own IR (a call
into another compiled function is otherwise not inlined, and a loop with a call in it does not vectorise). A
helper takes at most 30 arguments, the most CPython passes without packing them into a tuple, which numba cannot
inline.

The numpy code stays the specification; ``tests/affine/test_fast.py`` and ``tests/meshes/test_fast_frames.py`` hold
the kernels to it (1e-12), at and across every threshold above. The deviations are rounding-level: libm vs numpy
transcendentals, scalar vs BLAS summation order.

Two variants trade the reference's form for speed, each documented where it is defined: ``sinc_cos1`` (a
shorter series below a smaller angle, for sines per element and per corner) and ``so3_coefficients_polynomial``
(its own sines: a branch-free polynomial, musl's kernels after a Cody-Waite reduction, within 3e-16 of libm while
th / 2 < ``POLYNOMIAL_MAX_HALF_ANGLE``, so that a loop computing it for a chunk of elements vectorises; the rigid
kernel of ``deform._fast_update`` uses it).

numba's cache of a kernel is keyed on the kernel's own file only; ``kernel_cache.guard`` (run at the end of every
kernel module, this one included) discards cached machine code built from an older version of this module or
of ``groups.shear_kernels``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .kernel_cache import guard
from .se3 import _A, _B, _C, _E, _HUGE

# the reference's series coefficients (frozen into the kernels as constants) and thresholds (groups.se3)
_SA = np.array(_A)
_SB = np.array(_B)
_SC = np.array(_C)
_SE = np.array(_E)
HUGE_COMPONENT = float(_HUGE)  # |w| by the scaled norm above this component (se3.rotation_angle)
RODRIGUES_SERIES = 1.0  # a, b, c by their series below this angle (se3.rodrigues_coefficients)
VINV_SERIES = 0.1  # e by its series below this angle (SE3.log)
ROTVEC_SERIES = 1e-4  # |quaternion vector part| below which quaternion_to_rotvec takes its series
SIN_COS_SERIES, SIN_COS_TERMS = 0.5, 7  # sin_cos1: the short series below this angle
_SA_SHORT = tuple(_A[:SIN_COS_TERMS])
_SB_SHORT = tuple(_B[:SIN_COS_TERMS])

# musl's __sin / __cos on [-pi/4, pi/4] and the Cody-Waite reduction by pi/2 (n * _PIO2_1 exact for n < 2^20)
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11
_INVPIO2, _PIO2_1, _PIO2_1T = 6.36619772367581382433e-01, 1.57079632673412561417e00, 6.07710050650619224932e-11
POLYNOMIAL_MAX_HALF_ANGLE = 1e5


@njit(cache=True, inline="always")
def horner(x, c):
    """groups.se3._series: sum_k c[k] x^k by Horner from the top coefficient."""
    out = 0.0
    for k in range(len(c) - 1, -1, -1):
        out = out * x + c[k]
    return out


# ---- SO(3) and SE(3) (groups.se3, App. A.3.1-A.3.2) -------------------------------------------------------------


@njit(cache=True, inline="always")
def so3_coefficients(theta):
    """Rodrigues' (a, b, c) at theta >= 0 (se3.rodrigues_coefficients)."""
    if theta < RODRIGUES_SERIES:
        t2 = theta * theta
        return horner(t2, _SA), horner(t2, _SB), horner(t2, _SC)
    st = math.sin(theta)
    sh = math.sin(0.5 * theta)
    return st / theta, 2.0 * (sh * sh) / (theta * theta), (theta - st) / (theta * theta * theta)


@njit(cache=True, error_model="numpy", inline="always")
def so3_coefficients_polynomial(theta):
    """Rodrigues' (a, b) at theta >= 0 without a branch or a libm call: both the series and the closed form
    (sin(th) = 2 sin(th/2) cos(th/2), sines by ``sin_cos_polynomial``) are evaluated and one is selected."""
    t2 = theta * theta
    ha = horner(t2, _SA)
    hb = horner(t2, _SB)
    sh, ch = sin_cos_polynomial(0.5 * theta)
    sa = 2.0 * sh * ch / theta
    sb = 2.0 * (sh * sh) / (theta * theta)
    a = ha if theta < RODRIGUES_SERIES else sa
    b = hb if theta < RODRIGUES_SERIES else sb
    return a, b


@njit(cache=True, error_model="numpy", inline="always")
def sin_cos_polynomial(x):
    """sin(x) and cos(x) for |x| < POLYNOMIAL_MAX_HALF_ANGLE, branch-free (musl's kernels, quadrant by select)."""
    n = math.floor(x * _INVPIO2 + 0.5)
    r = (x - n * _PIO2_1) - n * _PIO2_1T
    z = r * r
    sr = r + z * r * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
    hz = 0.5 * z
    v = 1.0 - hz
    cr = v + (((1.0 - v) - hz) + z * (z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))))
    q = n - 4.0 * math.floor(0.25 * n)  # the quadrant as a float: an integer here stops the vectoriser
    s = sr if q == 0.0 else (cr if q == 1.0 else (-sr if q == 2.0 else -cr))
    c = cr if q == 0.0 else (-sr if q == 1.0 else (-cr if q == 2.0 else sr))
    return s, c


@njit(cache=True, inline="always")
def sinc_cos1(x):
    """sin(x) / x and cos(x) - 1 (exact as x -> 0): a(x) and -x^2 b(x) by the first ``SIN_COS_TERMS`` terms of
    Rodrigues' series below |x| = ``SIN_COS_SERIES`` (truncation < 1e-16 there), libm beyond. The cheaper
    companion of ``so3_coefficients`` for kernels that need sines per element and per corner (unit quaternions,
    the winding kernel's chords)."""
    if abs(x) >= SIN_COS_SERIES:
        return math.sin(x) / x, math.cos(x) - 1.0
    y = x * x
    return horner(y, _SA_SHORT), -y * horner(y, _SB_SHORT)


@njit(cache=True)
def sin_cos1(x):
    """sin(x) and cos(x) - 1 (``sinc_cos1``). A call, not inlined: the winding kernel evaluates it twice per corner
    and its corner loop runs faster with the smaller body."""
    s, c = sinc_cos1(x)
    return x * s, c


@njit(cache=True, inline="always")
def so3_matrix(w0, w1, w2, a, b, diag):
    """R = b w w^T + a [w]x + diag I (row-major), diag = 1 - b th^2: so3_exp from its coefficients."""
    return (
        b * (w0 * w0) + diag, b * (w0 * w1) + a * -w2, b * (w0 * w2) + a * w1,
        b * (w1 * w0) + a * w2, b * (w1 * w1) + diag, b * (w1 * w2) + a * -w0,
        b * (w2 * w0) + a * -w1, b * (w2 * w1) + a * w0, b * (w2 * w2) + diag,
    )  # fmt: skip


@njit(cache=True, inline="always")
def cross_twice(w0, w1, w2, v0, v1, v2):
    """W v and W^2 v = w x (w x v), W = [w]x: the terms of V v and V^-1 v."""
    c0 = w1 * v2 - w2 * v1
    c1 = w2 * v0 - w0 * v2
    c2 = w0 * v1 - w1 * v0
    return c0, c1, c2, w1 * c2 - w2 * c1, w2 * c0 - w0 * c2, w0 * c1 - w1 * c0


@njit(cache=True, inline="always")
def rotation_angle(w0, w1, w2):
    """se3.rotation_angle: |w|, by the norm of w scaled by its largest component above ``HUGE_COMPONENT``."""
    big = max(abs(w0), abs(w1), abs(w2))
    if big > HUGE_COMPONENT:
        u0, u1, u2 = w0 / big, w1 / big, w2 / big
        return big * math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
    return math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)


@njit(cache=True, inline="always")
def unit_axis(w0, w1, w2):
    """se3.unit_axis_coefficients: the axis n = w / rho, rho = max(th, 1), and (a rho, b rho^2, c rho^2, th)."""
    theta = rotation_angle(w0, w1, w2)
    if theta < RODRIGUES_SERIES:
        a, b, c = so3_coefficients(theta)
        return w0, w1, w2, a, b, c, 1.0, theta
    st = math.sin(theta)
    sh = math.sin(0.5 * theta)
    return w0 / theta, w1 / theta, w2 / theta, st, 2.0 * (sh * sh), theta - st, theta, theta


@njit(cache=True, inline="always")
def so3_exp(w0, w1, w2):
    """so3_exp of the rotation vector w: R (row-major, 9 scalars), from the unit axis for th >= 1."""
    n0, n1, n2, a, b, _, _, theta = unit_axis(w0, w1, w2)
    m = min(theta, 1.0)
    return so3_matrix(n0, n1, n2, a, b, 1.0 - b * (m * m))


@njit(cache=True, inline="always")
def se3_exp(w0, w1, w2, v0, v1, v2):
    """SE3.exp of (omega, v): R (row-major) and d = V v, V = I + b W + c W^2 (12 scalars), both applied to the
    unit axis for th >= 1 (module docstring of groups.se3)."""
    n0, n1, n2, a, b, c, rho, theta = unit_axis(w0, w1, w2)
    c0, c1, c2, cc0, cc1, cc2 = cross_twice(n0, n1, n2, v0, v1, v2)
    m = min(theta, 1.0)
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = so3_matrix(n0, n1, n2, a, b, 1.0 - b * (m * m))
    bd, cd = b / rho, c / rho
    return (
        r00, r01, r02, r10, r11, r12, r20, r21, r22,
        v0 + bd * c0 + cd * cc0, v1 + bd * c1 + cd * cc1, v2 + bd * c2 + cd * cc2,
    )  # fmt: skip


@njit(cache=True, inline="always")
def rotation_to_quaternion(r00, r01, r02, r10, r11, r12, r20, r21, r22):
    """se3.rotation_to_quaternion (Shepperd): the largest of (m00, m11, m22, tr), first on ties; w >= 0."""
    tr = r00 + r11 + r22
    k, best = 0, r00
    if r11 > best:
        k, best = 1, r11
    if r22 > best:
        k, best = 2, r22
    if tr > best:
        k = 3
    if k == 0:
        s = 2.0 * math.sqrt(max(1 + 2 * r00 - tr, 0.0))
        qx, qy, qz, qw = 0.25 * s, (r01 + r10) / s, (r02 + r20) / s, (r21 - r12) / s
    elif k == 1:
        s = 2.0 * math.sqrt(max(1 + 2 * r11 - tr, 0.0))
        qx, qy, qz, qw = (r01 + r10) / s, 0.25 * s, (r12 + r21) / s, (r02 - r20) / s
    elif k == 2:
        s = 2.0 * math.sqrt(max(1 + 2 * r22 - tr, 0.0))
        qx, qy, qz, qw = (r02 + r20) / s, (r12 + r21) / s, 0.25 * s, (r10 - r01) / s
    else:
        s = 2.0 * math.sqrt(max(1 + tr, 0.0))
        qx, qy, qz, qw = (r21 - r12) / s, (r02 - r20) / s, (r10 - r01) / s, 0.25 * s
    qn = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    qx, qy, qz, qw = qx / qn, qy / qn, qz / qn, qw / qn
    if qw < 0:
        return -qx, -qy, -qz, -qw
    return qx, qy, qz, qw


@njit(cache=True, inline="always")
def quaternion_to_rotvec(qx, qy, qz, qw):
    """se3.quaternion_to_rotvec of a unit quaternion with w >= 0: (w0, w1, w2, theta)."""
    n = math.sqrt(qx * qx + qy * qy + qz * qz)
    theta = 2.0 * math.atan2(n, qw)
    if n < ROTVEC_SERIES:
        nw = n / qw
        ratio = 2.0 / qw * (1.0 - nw * nw / 3.0)
    else:
        ratio = theta / n
    return qx * ratio, qy * ratio, qz * ratio, theta


@njit(cache=True, inline="always")
def se3_log(r00, r01, r02, r10, r11, r12, r20, r21, r22, d0, d1, d2):
    """SE3.log: omega from Shepperd's quaternion, v = V^-1 d, V^-1 = I - W/2 + e W^2 (6 scalars)."""
    qx, qy, qz, qw = rotation_to_quaternion(r00, r01, r02, r10, r11, r12, r20, r21, r22)
    w0, w1, w2, theta = quaternion_to_rotvec(qx, qy, qz, qw)
    if theta < VINV_SERIES:
        e = horner(theta * theta, _SE)
    else:
        half = 0.5 * theta
        e = (1.0 - half / math.tan(half)) / (theta * theta)
    c0, c1, c2, cc0, cc1, cc2 = cross_twice(w0, w1, w2, d0, d1, d2)
    return w0, w1, w2, d0 - 0.5 * c0 + e * cc0, d1 - 0.5 * c1 + e * cc1, d2 - 0.5 * c2 + e * cc2


@njit(cache=True, inline="always")
def rigid_compose(
    a00, a01, a02, a10, a11, a12, a20, a21, a22, ad0, ad1, ad2,
    b00, b01, b02, b10, b11, b12, b20, b21, b22, bd0, bd1, bd2,
):  # fmt: skip
    """[Ra da] @ [Rb db] = [Ra Rb, Ra db + da], all entries as scalars (SE3.compose)."""
    return (
        a00 * b00 + a01 * b10 + a02 * b20, a00 * b01 + a01 * b11 + a02 * b21, a00 * b02 + a01 * b12 + a02 * b22,
        a10 * b00 + a11 * b10 + a12 * b20, a10 * b01 + a11 * b11 + a12 * b21, a10 * b02 + a11 * b12 + a12 * b22,
        a20 * b00 + a21 * b10 + a22 * b20, a20 * b01 + a21 * b11 + a22 * b21, a20 * b02 + a21 * b12 + a22 * b22,
        a00 * bd0 + a01 * bd1 + a02 * bd2 + ad0,
        a10 * bd0 + a11 * bd1 + a12 * bd2 + ad1,
        a20 * bd0 + a21 * bd1 + a22 * bd2 + ad2,
    )  # fmt: skip


# ---- unit quaternions (groups.quaternions) ----------------------------------------------------------------------


@njit(cache=True, inline="always")
def quaternion_exp(w0, w1, w2):
    """The unit quaternion (x, y, z, w) of the rotation vector w: (sin(th/2)/th w, cos(th/2)), th = |w|."""
    h = 0.5 * math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    s, c = sinc_cos1(h)
    f = 0.5 * s  # sin(h) / (2 h)
    return f * w0, f * w1, f * w2, 1.0 + c


@njit(cache=True, inline="always")
def quaternion_about(angle, a0, a1, a2):
    """The unit quaternion of the rotation by ``angle`` about the unit axis a: (sin(angle/2) a, cos(angle/2))."""
    s, c = sin_cos1(0.5 * angle)
    return s * a0, s * a1, s * a2, 1.0 + c


@njit(cache=True, inline="always")
def quaternion_multiply(ax, ay, az, aw, bx, by, bz, bw):
    """Hamilton product a b of quaternions (x, y, z, w)."""
    return (
        aw * bx + bw * ax + ay * bz - az * by,
        aw * by + bw * ay + az * bx - ax * bz,
        aw * bz + bw * az + ax * by - ay * bx,
        aw * bw - ax * bx - ay * by - az * bz,
    )


@njit(cache=True, inline="always")
def quaternion_matrix(qx, qy, qz, qw):
    """Rotation matrix (row-major) of a unit quaternion."""
    return (
        1.0 - 2.0 * (qy * qy + qz * qz), 2.0 * (qx * qy - qz * qw), 2.0 * (qx * qz + qy * qw),
        2.0 * (qx * qy + qz * qw), 1.0 - 2.0 * (qx * qx + qz * qz), 2.0 * (qy * qz - qx * qw),
        2.0 * (qx * qz - qy * qw), 2.0 * (qy * qz + qx * qw), 1.0 - 2.0 * (qx * qx + qy * qy),
    )  # fmt: skip


# ---- decode: V_m = upper_inverse(K s) @ C, edges R^T V_m, corners (elements.encode.decode) ------------------


@njit(cache=True, inline="always")
def decode_tri(k00, k01, k11, sc, c00, c01, c10, c11):
    """V_m (2 x 2, row-major) of an upper-triangular K = [[k00, k01], [0, k11]] scaled by sc."""
    x00, x11 = 1.0 / (k00 * sc), 1.0 / (k11 * sc)
    x01 = -(k01 * sc) * x00 * x11
    return x00 * c00 + x01 * c10, x00 * c01 + x01 * c11, x11 * c10, x11 * c11


@njit(cache=True, inline="always")
def decode_tet(k00, k01, k02, k11, k12, k22, sc, c00, c01, c02, c10, c11, c12, c20, c21, c22):
    """V_m (3 x 3, row-major) of an upper-triangular K (entries k_ij, i <= j) scaled by sc."""
    u01, u02, u12 = k01 * sc, k02 * sc, k12 * sc
    x00, x11, x22 = 1.0 / (k00 * sc), 1.0 / (k11 * sc), 1.0 / (k22 * sc)
    x01 = -u01 * x00 * x11
    x12 = -u12 * x11 * x22
    x02 = -(u01 * x12 + u02 * x22) * x00
    return (
        x00 * c00 + x01 * c10 + x02 * c20,
        x00 * c01 + x01 * c11 + x02 * c21,
        x00 * c02 + x01 * c12 + x02 * c22,
        x11 * c10 + x12 * c20,
        x11 * c11 + x12 * c21,
        x11 * c12 + x12 * c22,
        x22 * c20,
        x22 * c21,
        x22 * c22,
    )


@njit(cache=True, inline="always")
def rotate_edges_tri(v00, v01, v10, v11, r00, r01, r02, r10, r11, r12):
    """A triangle's two edges (e1, e2 as 6 scalars) R^T[:, :2] V_m for V_m (2 x 2, row-major); only R's first two
    rows are read."""
    return (
        r00 * v00 + r10 * v10, r01 * v00 + r11 * v10, r02 * v00 + r12 * v10,
        r00 * v01 + r10 * v11, r01 * v01 + r11 * v11, r02 * v01 + r12 * v11,
    )  # fmt: skip


@njit(cache=True, inline="always")
def rotate_edges_tet(v00, v01, v02, v10, v11, v12, v20, v21, v22, r00, r01, r02, r10, r11, r12, r20, r21, r22):
    """A tet's three edges (e1, e2, e3 as 9 scalars) R^T V_m for V_m (3 x 3, row-major)."""
    return (
        r00 * v00 + r10 * v10 + r20 * v20, r01 * v00 + r11 * v10 + r21 * v20, r02 * v00 + r12 * v10 + r22 * v20,
        r00 * v01 + r10 * v11 + r20 * v21, r01 * v01 + r11 * v11 + r21 * v21, r02 * v01 + r12 * v11 + r22 * v21,
        r00 * v02 + r10 * v12 + r20 * v22, r01 * v02 + r11 * v12 + r21 * v22, r02 * v02 + r12 * v12 + r22 * v22,
    )  # fmt: skip


@njit(cache=True, inline="always")
def upper_times_tri(w00, w01, w11, v00, v01, v10, v11):
    """W @ V (row-major 2 x 2) for an upper-triangular W."""
    return w00 * v00 + w01 * v10, w00 * v01 + w01 * v11, w11 * v10, w11 * v11


@njit(cache=True, inline="always")
def upper_times_tet(w00, w01, w02, w11, w12, w22, v00, v01, v02, v10, v11, v12, v20, v21, v22):
    """W @ V (row-major 3 x 3) for an upper-triangular W."""
    return (
        w00 * v00 + w01 * v10 + w02 * v20, w00 * v01 + w01 * v11 + w02 * v21, w00 * v02 + w01 * v12 + w02 * v22,
        w11 * v10 + w12 * v20, w11 * v11 + w12 * v21, w11 * v12 + w12 * v22,
        w22 * v20, w22 * v21, w22 * v22,
    )  # fmt: skip


@njit(cache=True, inline="always")
def edges_tri(k00, k01, k11, sc, c00, c01, c10, c11, r00, r01, r02, r10, r11, r12):
    """A triangle's two edges (e1, e2 as 6 scalars) R^T[:, :2] V_m, V_m = upper_inverse(K sc) @ C, K the composed
    shear (``shear_compose_tri``); only R's first two rows are read."""
    v00, v01, v10, v11 = decode_tri(k00, k01, k11, sc, c00, c01, c10, c11)
    return rotate_edges_tri(v00, v01, v10, v11, r00, r01, r02, r10, r11, r12)


@njit(cache=True, inline="always")
def edges_tet(
    k00, k01, k02, k11, k12, k22, sc, c00, c01, c02, c10, c11, c12, c20, c21, c22,
    r00, r01, r02, r10, r11, r12, r20, r21, r22,
):  # fmt: skip
    """A tet's three edges (e1, e2, e3 as 9 scalars) R^T V_m, V_m = upper_inverse(K sc) @ C, K the composed shear
    (``shear_compose_tet``)."""
    v00, v01, v02, v10, v11, v12, v20, v21, v22 = decode_tet(
        k00, k01, k02, k11, k12, k22, sc, c00, c01, c02, c10, c11, c12, c20, c21, c22
    )
    return rotate_edges_tet(v00, v01, v02, v10, v11, v12, v20, v21, v22, r00, r01, r02, r10, r11, r12, r20, r21, r22)


@njit(cache=True, inline="always")
def aligned_axes(e1x, e1y, e1z, e2x, e2y, e2z):
    """The aligned frame of an element with first edges e1, e2 (elements.frames.aligned_frame, Gram-Schmidt): its
    first two axes x = e1 / |e1| and y (e2 without its x part, normalised), and V_m's entries l1 = |e1|,
    dx = e2 . x, l2 = |e2 - dx x| (9 scalars: x, y, l1, dx, l2)."""
    l1 = math.sqrt(e1x * e1x + e1y * e1y + e1z * e1z)
    xx, xy, xz = e1x / l1, e1y / l1, e1z / l1
    dx = e2x * xx + e2y * xy + e2z * xz
    gx, gy, gz = e2x - dx * xx, e2y - dx * xy, e2z - dx * xz
    l2 = math.sqrt(gx * gx + gy * gy + gz * gz)
    return xx, xy, xz, gx / l2, gy / l2, gz / l2, l1, dx, l2


@njit(cache=True, inline="always")
def first_corner(r00, r01, r02, r10, r11, r12, r20, r21, r22, d0, d1, d2):
    """u0 = -R^T d: the corner the element's frame places at the canonical origin."""
    return -(r00 * d0 + r10 * d1 + r20 * d2), -(r01 * d0 + r11 * d1 + r21 * d2), -(r02 * d0 + r12 * d1 + r22 * d2)


guard(__name__)
