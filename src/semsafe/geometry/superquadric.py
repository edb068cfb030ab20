"""Superquadrics: the inside-outside function, its gauge (a well-scaled barrier) and gradients.

A superquadric with centre ``c`` [m], rotation ``R`` (columns are its axes in the world frame),
scales ``a = (a_x, a_y, a_z)`` [m] and shape exponents ``(eps1, eps2)`` has, at the local point
``x = R^T (p - c) / a`` (component-wise division), the inside-outside function of the paper

    g(p) = (|x_1|^(2/eps2) + |x_2|^(2/eps2))^(eps2/eps1) + |x_3|^(2/eps1).

``g`` spans many orders of magnitude across a workspace (1e7 and more for sharp exponents),
which ruins QP conditioning. semsafe therefore works with the *gauge* (Minkowski functional)

    F(p) = g(p)^(eps1/2),

which is positively homogeneous of degree one in ``p - c`` (``F = t`` on the surface scaled by
``t``) and, for ``eps1, eps2 <= 2``, convex. ``F - 1`` grows like a distance divided by the
scale, and its zero level set is the same surface as ``g - 1``. Convexity is what makes the
discrete-time barrier condition of the filter hold between samples
(see ``semsafe.control.discrete_margin``).

Homogeneity also gives overflow-free evaluation: with ``m = max_i |x_i|`` we evaluate at
``x / m`` (all components in [-1, 1]) and multiply back, ``F(x) = m F(x / m)``, and the gradient
is homogeneous of degree zero, ``grad F(x) = grad F(x / m)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from semsafe.exceptions import InvalidInputError

EPSILON_MIN = 0.02
"""Smallest shape exponent accepted: sharper shapes gain nothing and lose precision."""
EPSILON_MAX = 2.0
"""Largest shape exponent accepted: above 2 a superquadric is no longer convex."""
_TINY = 1e-300


@njit(cache=True, inline="always")
def _power(x: float, k: float) -> float:
    """x^k for x >= 0 (0^k = 0 for k > 0, 1 for k = 0); integral k in [0, 64] by repeated
    squaring (the common shapes: eps = 0.1 gives k = 19, eps = 1 gives k = 1), any other k as
    exp(k log x). (Numba's ``**`` on floats keeps a loop from being optimised even when the
    branch that holds it is not taken, hence no ``**`` here.)"""
    ki = int(k)
    if ki == k and 0 <= ki <= 64:
        result = 1.0
        base = x
        while ki > 0:
            if ki & 1:
                result *= base
            base *= base
            ki >>= 1
        return result
    if x <= 0.0:
        return 0.0 if k > 0.0 else (1.0 if k == 0.0 else np.inf)
    return math.exp(k * math.log(x))


PACKED_WIDTH = 19
"""Columns of a packed superquadric row: centre (3), rotation row-major (9), inverse scales
(3), then 2/eps1 - 1, 2/eps2 - 1, eps2/eps1 - 1 and eps1/2 - 1."""


def pack(centers: np.ndarray, rotations: np.ndarray, scales: np.ndarray, epsilons: np.ndarray) -> np.ndarray:
    """Packed rows (M, PACKED_WIDTH) of M superquadrics, with every division done once."""
    e1, e2 = epsilons[:, 0], epsilons[:, 1]
    return np.ascontiguousarray(
        np.column_stack(
            [
                centers,
                rotations.reshape(-1, 9),
                1.0 / scales,
                2.0 / e1 - 1.0,
                2.0 / e2 - 1.0,
                e2 / e1 - 1.0,
                0.5 * e1 - 1.0,
            ]
        )
    )


@njit(cache=True, inline="always")
def gauge_point(
    px: float, py: float, pz: float, packed: np.ndarray, s: int
) -> tuple[float, float, float, float]:
    """Gauge F and world gradient (dF/dx, dF/dy, dF/dz) of one point; see the module doc.

    The superquadric is row ``s`` of ``packed`` (see ``pack``). At the exact centre F < 1e-12 with
    a zero gradient (a documented degenerate value: the point is deep inside; a zero gradient
    makes a barrier row infeasible and the filter stops).
    """
    P = packed
    dx, dy, dz = px - P[s, 0], py - P[s, 1], pz - P[s, 2]
    ia0, ia1, ia2 = P[s, 12], P[s, 13], P[s, 14]
    x0 = (P[s, 3] * dx + P[s, 6] * dy + P[s, 9] * dz) * ia0
    x1 = (P[s, 4] * dx + P[s, 7] * dy + P[s, 10] * dz) * ia1
    x2 = (P[s, 5] * dx + P[s, 8] * dy + P[s, 11] * dz) * ia2
    m = max(abs(x0), abs(x1), abs(x2), 1e-12)
    inv_m = 1.0 / m
    u0, u1, u2 = abs(x0) * inv_m, abs(x1) * inv_m, abs(x2) * inv_m
    k1, k2, ratio, ge = P[s, 15], P[s, 16], P[s, 17], P[s, 18]
    # Exponents 2/eps - 1 >= 0, so u^k is safe at u = 0.
    u0k, u1k, u2k = _power(u0, k2), _power(u1, k2), _power(u2, k1)
    a_xy = max(u0k * u0 + u1k * u1, _TINY)
    a_pow_m1 = _power(a_xy, ratio)
    big_g = max(a_pow_m1 * a_xy + u2k * u2, _TINY)
    g_pow_m1 = 1.0 / math.sqrt(big_g) if ge == -0.5 else _power(big_g, ge)
    f_value = m * g_pow_m1 * big_g
    common = g_pow_m1 * a_pow_m1
    g0 = math.copysign(common * u0k * ia0, x0)
    g1 = math.copysign(common * u1k * ia1, x1)
    g2 = math.copysign(g_pow_m1 * u2k * ia2, x2)
    gx = P[s, 3] * g0 + P[s, 4] * g1 + P[s, 5] * g2
    gy = P[s, 6] * g0 + P[s, 7] * g1 + P[s, 8] * g2
    gz = P[s, 9] * g0 + P[s, 10] * g1 + P[s, 11] * g2
    return f_value, gx, gy, gz


@njit(cache=True)
def _gauge_kernel(points, packed, point_idx, sq_idx):
    k = point_idx.size
    f_out = np.empty(k)
    grad_out = np.empty((k, 3))
    for r in range(k):
        p, s = point_idx[r], sq_idx[r]
        f_out[r], grad_out[r, 0], grad_out[r, 1], grad_out[r, 2] = gauge_point(
            points[p, 0], points[p, 1], points[p, 2], packed, s
        )
    return f_out, grad_out


@njit(cache=True)
def gauge_jacobian_rows(points, point_jacobians, point_idx, packed):
    """F - 1 (K,) and d(F - 1)/dq (K, n) for K (point, superquadric) pairs, by the chain rule.

    Row k pairs point ``point_idx[k]`` of ``points`` (P, 3) [m], whose Jacobian is
    ``point_jacobians[point_idx[k]]`` (3, n), with packed superquadric k (``pack``). Kept in
    this module so numba's cache is rebuilt whenever the gauge changes.
    """
    m = point_idx.size
    n = point_jacobians.shape[2]
    h = np.empty(m)
    G = np.empty((m, n))
    for r in range(m):
        s = point_idx[r]
        f, gx, gy, gz = gauge_point(points[s, 0], points[s, 1], points[s, 2], packed, r)
        h[r] = f - 1.0
        for j in range(n):
            G[r, j] = (
                gx * point_jacobians[s, 0, j] + gy * point_jacobians[s, 1, j] + gz * point_jacobians[s, 2, j]
            )
    return h, G


@njit(cache=True)
def shifted_gauges(points, point_idx, packed, shifts):
    """Gauge F (C, K) of K (point, superquadric) pairs, every point moved by each of C shifts.

    Row k pairs point ``point_idx[k]`` of ``points`` (P, 3) [m] with packed superquadric k;
    ``shifts`` (C, 3) [m] are translations of all points together (a held object moved).
    """
    c_count, k_count = shifts.shape[0], point_idx.size
    f = np.empty((c_count, k_count))
    for c in range(c_count):
        for r in range(k_count):
            s = point_idx[r]
            f[c, r] = gauge_point(
                points[s, 0] + shifts[c, 0],
                points[s, 1] + shifts[c, 1],
                points[s, 2] + shifts[c, 2],
                packed,
                r,
            )[0]
    return f


@njit(cache=True)
def packed_from_parameters(x):
    """Packed row (1, PACKED_WIDTH) from x = (centre, rotation vector, log scales, eps1, eps2)."""
    theta = math.sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5])
    R = np.eye(3)
    if theta > 1e-12:
        k0, k1, k2 = x[3] / theta, x[4] / theta, x[5] / theta
        K = np.array([[0.0, -k2, k1], [k2, 0.0, -k0], [-k1, k0, 0.0]])
        R = R + math.sin(theta) * K + (1.0 - math.cos(theta)) * (K @ K)
    packed = np.empty((1, PACKED_WIDTH))
    packed[0, :3] = x[:3]
    for i in range(3):
        for j in range(3):
            packed[0, 3 + 3 * i + j] = R[i, j]
        packed[0, 12 + i] = math.exp(-x[6 + i])
    e1, e2 = x[9], x[10]
    packed[0, 15], packed[0, 16] = 2.0 / e1 - 1.0, 2.0 / e2 - 1.0
    packed[0, 17], packed[0, 18] = e2 / e1 - 1.0, 0.5 * e1 - 1.0
    return packed


@njit(cache=True)
def taubin_distances(x, points, capped=True):
    """First-order distances (F - 1) / ||grad F|| [m] (N,) of points (N, 3) to the
    superquadric with parameters x = (centre (3), rotation vector (3), log scales (3), eps1,
    eps2): the residual of ``superquadric_fit`` (argument order of scipy's least_squares).

    ``capped``: inside (F < 1) the first-order distance follows the axis that dominates the
    gauge, not the nearest face: 15 mm for a point 7 mm under the top of a long bar, near its
    end. There it is capped by the distance to the surface along the nearest local axis
    (``_axis_depth``), an upper bound of the Euclidean one, exact near a box's faces (near a
    sphere's surface, where (F - 1) / ||grad F|| is exact, the cap does not bind)."""
    packed = packed_from_parameters(x)
    a0, a1, a2 = math.exp(x[6]), math.exp(x[7]), math.exp(x[8])
    out = np.empty(points.shape[0])
    for i in range(points.shape[0]):
        f, gx, gy, gz = gauge_point(points[i, 0], points[i, 1], points[i, 2], packed, 0)
        d = (f - 1.0) / max(math.sqrt(gx * gx + gy * gy + gz * gz), 1e-9)
        if capped and f < 1.0:
            dx, dy, dz = points[i, 0] - x[0], points[i, 1] - x[1], points[i, 2] - x[2]
            lx = abs(packed[0, 3] * dx + packed[0, 6] * dy + packed[0, 9] * dz) / a0
            ly = abs(packed[0, 4] * dx + packed[0, 7] * dy + packed[0, 10] * dz) / a1
            lz = abs(packed[0, 5] * dx + packed[0, 8] * dy + packed[0, 11] * dz) / a2
            d = max(d, -_axis_depth(lx, ly, lz, a0, a1, a2, x[9], x[10]))
        out[i] = d
    return out


@njit(cache=True, inline="always")
def _axis_depth(lx, ly, lz, a0, a1, a2, e1, e2):
    """Smallest distance [m] from an inside point, local |coordinates| / scales (lx, ly, lz),
    to the surface along a local axis: along z the surface is at (1 - h)^(eps1/2) a_z with
    h = (lx^(2/eps2) + ly^(2/eps2))^(eps2/eps1); along x at q^(eps2/2) a_x with
    q = (1 - lz^(2/eps1))^(eps1/eps2) - ly^(2/eps2) (y alike)."""
    px, py = math.pow(lx, 2.0 / e2), math.pow(ly, 2.0 / e2)
    pz = math.pow(lz, 2.0 / e1)
    depth = a2 * (math.pow(max(1.0 - math.pow(px + py, e2 / e1), 0.0), e1 / 2.0) - lz)
    band = math.pow(max(1.0 - pz, 0.0), e1 / e2)
    depth = min(depth, a0 * (math.pow(max(band - py, 0.0), e2 / 2.0) - lx))
    depth = min(depth, a1 * (math.pow(max(band - px, 0.0), e2 / 2.0) - ly))
    return max(depth, 0.0)


@njit(cache=True, inline="always")
def _log_power(u, k):
    """(log u, u^k) for u >= 0, k > 0 (log 0 stands as 0: every term it enters is multiplied by
    a power of u that vanishes)."""
    if u > 0.0:
        lu = math.log(u)
        return lu, math.exp(k * lu)
    return 0.0, 0.0


@njit(cache=True)
def _axis_depth_gradient(local, scale, e1, e2, grad):
    """``_axis_depth`` of the point with local coordinates ``local`` (3,) [m] (unscaled, signed)
    in a superquadric of scales ``scale`` (3,) [m], and its gradient ``grad`` (8,) over (local,
    log scales, eps1, eps2), filled in place (zero where the depth is clipped at 0)."""
    l0, l1, l2 = local[0], local[1], local[2]
    a0, a1, a2 = scale[0], scale[1], scale[2]
    sx, sy, sz = math.copysign(1.0, l0), math.copysign(1.0, l1), math.copysign(1.0, l2)
    X, Y, Z = abs(l0) / a0, abs(l1) / a1, abs(l2) / a2
    p, q, r, t, k, h = 2.0 / e2, 2.0 / e1, e2 / e1, e1 / 2.0, e1 / e2, e2 / 2.0
    dp = (0.0, -p / e2)
    dq = (-q / e1, 0.0)
    dr = (-r / e1, 1.0 / e1)
    dt = (0.5, 0.0)
    dk = (1.0 / e2, -k / e2)
    dh = (0.0, 0.5)
    lX, px = _log_power(X, p)
    lY, py = _log_power(Y, p)
    lZ, pz = _log_power(Z, q)
    # d(px)/d l0 = p X^(p - 1) sx / a0, zero on the axis (p >= 1).
    dpx = p * px / X * sx / a0 if X > 0.0 else 0.0
    dpy = p * py / Y * sy / a1 if Y > 0.0 else 0.0
    dpz = q * pz / Z * sz / a2 if Z > 0.0 else 0.0
    # Along z: a2 W^t - |l2|, W = 1 - S^r, S = px + py.
    grad[:] = 0.0
    grad[2] = -sz
    best = -abs(l2)
    S = px + py
    lS, Sr = _log_power(S, r)
    W = 1.0 - Sr
    if W > 0.0:
        lW = math.log(W)
        Wt = math.exp(t * lW)
        best += a2 * Wt
        dz_dS = -a2 * t * Wt / W * r * Sr / S if S > 0.0 else 0.0
        grad[0], grad[1] = dz_dS * dpx, dz_dS * dpy
        grad[3], grad[4], grad[5] = -dz_dS * p * px, -dz_dS * p * py, a2 * Wt
        for m in range(2):
            dS = dp[m] * (px * lX + py * lY)
            dW = -Sr * (dr[m] * lS + r * dS / S) if S > 0.0 else 0.0
            grad[6 + m] = a2 * Wt * (dt[m] * lW + t * dW / W)
    # Along x (y alike): a0 V^h - |l0|, V = B - py, B = U^k, U = 1 - pz.
    U = 1.0 - pz
    lU, B = _log_power(U, k)
    dB_dl2 = k * B / U * (-dpz) if U > 0.0 else 0.0
    dB_db2 = k * B / U * (q * pz) if U > 0.0 else 0.0
    g = np.empty(8)
    for axis in range(2):
        ax, la, s_own = (a0, l0, sx) if axis == 0 else (a1, l1, sy)
        other_p, other_dp, other_l = (py, dpy, lY) if axis == 0 else (px, dpx, lX)
        V = B - other_p
        value = -abs(la)
        g[:] = 0.0
        g[axis] = -s_own
        if V > 0.0:
            lV = math.log(V)
            Vh = math.exp(h * lV)
            value += ax * Vh
            fac = ax * h * Vh / V
            g[1 - axis] = fac * (-other_dp)
            g[2] = fac * dB_dl2
            g[3 + axis] = ax * Vh
            g[4 - axis] = fac * (p * other_p)
            g[5] = fac * dB_db2
            for m in range(2):
                dU = -pz * dq[m] * lZ
                dBm = B * (dk[m] * lU + k * dU / U) if U > 0.0 else 0.0
                dV = dBm - other_p * dp[m] * other_l
                g[6 + m] = ax * Vh * (dh[m] * lV + h * dV / V)
        if value < best:
            best = value
            grad[:] = g
    if best <= 0.0:
        grad[:] = 0.0
        return 0.0
    return best


@njit(cache=True, inline="always")
def _gauge_derivatives(xs, e1, e2, G, H, dG, dF):
    """Gauge F of the local scaled point ``xs`` (3,); filled in place, its gradient G (3,) and
    Hessian H (3, 3) in xs, dG/d(eps1, eps2) (3, 2) and dF/d(eps1, eps2) (2,).

    With s_i = |xs_i|, p = 2/eps2, q = 2/eps1, r = eps2/eps1, t = eps1/2: A = s_1^p + s_2^p,
    g = A^r + s_3^q, F = g^t, so |G_i| = g^(t-1) A^(r-1) s_i^(p-1) (i = 1, 2),
    |G_3| = g^(t-1) s_3^(q-1); the derivatives in eps by differentiating the logarithms.
    Evaluated at u = xs / m, m = max s_i (homogeneity: F = m F(u), G = G(u), H = H(u) / m)."""
    p, q, r, t = 2.0 / e2, 2.0 / e1, e2 / e1, e1 / 2.0
    m = max(abs(xs[0]), abs(xs[1]), abs(xs[2]), 1e-12)
    sg = (math.copysign(1.0, xs[0]), math.copysign(1.0, xs[1]), math.copysign(1.0, xs[2]))
    powers = (p, p, q)
    lu0, pw0 = _log_power(abs(xs[0]) / m, p)
    lu1, pw1 = _log_power(abs(xs[1]) / m, p)
    lu2, pw2 = _log_power(abs(xs[2]) / m, q)
    lu = (lu0, lu1, lu2)
    # u^(power - 1) and u^(power - 2), 0 at u = 0 (power > 1)
    pm1 = (
        math.exp((p - 1.0) * lu0) if pw0 > 0.0 else 0.0,
        math.exp((p - 1.0) * lu1) if pw1 > 0.0 else 0.0,
        math.exp((q - 1.0) * lu2) if pw2 > 0.0 else 0.0,
    )
    pm2 = (
        math.exp((p - 2.0) * lu0) if pw0 > 0.0 else 0.0,
        math.exp((p - 2.0) * lu1) if pw1 > 0.0 else 0.0,
        math.exp((q - 2.0) * lu2) if pw2 > 0.0 else 0.0,
    )
    A = max(pw0 + pw1, _TINY)
    lA = math.log(A)
    Ar = math.exp(r * lA)
    g = max(Ar + pw2, _TINY)
    lg = math.log(g)
    Fu = math.exp(t * lg)
    P, Q = Fu / g, Ar / A  # g^(t-1), A^(r-1)
    c = (Q * pm1[0], Q * pm1[1], pm1[2])  # |G| = P c
    # H_ij = dP/du_j c_i + P dc_i/du_j, dP/du_j = (t - 1) P q c_j / g; dc_i/du_j is zero
    # between z and the cross-section, and so is every cross-section term on the z axis
    # (u_1 = u_2 = 0, where A is floored and Q / A could overflow).
    cross = Q * (r - 1.0) * p / A if pw0 + pw1 > 0.0 else 0.0
    for i in range(3):
        G[i] = P * c[i] * sg[i]
        for j in range(3):
            dc = cross * pm1[i] * pm1[j] if i < 2 and j < 2 else 0.0
            if i == j:
                dc += (powers[i] - 1.0) * pm2[i] * (Q if i < 2 else 1.0)
            H[i, j] = ((t - 1.0) * P * q * c[i] * c[j] / g + P * dc) * sg[i] * sg[j] / m
    # d/deps1 and d/deps2 of p, q, r, t.
    dp, dq, dr, dt = (0.0, -p / e2), (-q / e1, 0.0), (-r / e1, 1.0 / e1), (0.5, 0.0)
    for e in range(2):
        dA = dp[e] * (pw0 * lu0 + pw1 * lu1)
        dg = Ar * (dr[e] * lA + r * dA / A) + pw2 * dq[e] * lu2
        common = dt[e] * lg + (t - 1.0) * dg / g
        for i in range(2):
            dG[i, e] = G[i] * (common + dr[e] * lA + (r - 1.0) * dA / A + dp[e] * lu[i])
        dG[2, e] = G[2] * (common + dq[e] * lu2)
        dF[e] = m * Fu * (dt[e] * lg + t * dg / g)
    return m * Fu


@njit(cache=True)
def taubin_jacobian(x, points):
    """Jacobian (N, 11) of ``taubin_distances`` (capped) at x, analytic, in one compiled call.

    With local points l = R^T (p - c), scaled x_i = l_i / a_i, the gauge F(x), its gradient G
    and Hessian H in x (at u = x / max|x_i|, by homogeneity: F = m F(u), G = G(u),
    H = H(u) / m), the local gradient q_i = G_i / a_i and N = ||q||, d = (F - 1) / N and

        dd/dtheta = dF/dtheta / N - d dN/dtheta / N,   dN/dtheta = (q . dq/dtheta) / N,

    with dF/dl_j = q_j, dq_i/dl_j = H_ij / (a_i a_j); dF/dlog a_k = -G_k x_k,
    dq_i/dlog a_k = -H_ik x_k / a_i - delta_ik q_i; dq_i/deps_m = (dG_i/deps_m) / a_i,

    the exponent derivatives by logarithmic differentiation of the powers; dd/dc = -R dd/dl, and
    the rotation columns by ``fill_rotation_columns``. Where the cap binds inside, the row is
    minus the gradient of ``_axis_depth`` (``_axis_depth_gradient``). It costs about 2.8
    distance evaluations (98 against 35 us at 300 points); forward differences took 8."""
    packed = packed_from_parameters(x)
    J = np.empty((points.shape[0], x.size))
    a = np.exp(x[6:9])
    local, xs, q, dd_dl = np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    G, H, dG, dF, depth_grad = np.empty(3), np.empty((3, 3)), np.empty((3, 2)), np.empty(2), np.empty(8)
    for i in range(points.shape[0]):
        v0, v1, v2 = points[i, 0] - x[0], points[i, 1] - x[1], points[i, 2] - x[2]
        for k in range(3):
            local[k] = packed[0, 3 + k] * v0 + packed[0, 6 + k] * v1 + packed[0, 9 + k] * v2
            xs[k] = local[k] / a[k]
        F = _gauge_derivatives(xs, x[9], x[10], G, H, dG, dF)
        for k in range(3):
            q[k] = G[k] / a[k]
        norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2])
        keep = 1.0 if norm > 1e-9 else 0.0  # as taubin_distances: a floored norm is constant
        norm = max(norm, 1e-9)
        d = (F - 1.0) / norm
        scale = keep * d / (norm * norm)  # dd = dF / N - d dN / N with dN = (q . dq) / N
        for j in range(3):
            q_dq = 0.0
            for k in range(3):
                q_dq += q[k] * H[k, j] / (a[k] * a[j])
            dd_dl[j] = q[j] / norm - scale * q_dq
        for k in range(3):
            q_dq = -q[k] * q[k]
            for j in range(3):
                q_dq -= q[j] * H[j, k] * xs[k] / a[j]
            J[i, 6 + k] = -G[k] * xs[k] / norm - scale * q_dq
        for e in range(2):
            q_dq = q[0] * dG[0, e] / a[0] + q[1] * dG[1, e] / a[1] + q[2] * dG[2, e] / a[2]
            J[i, 9 + e] = dF[e] / norm - scale * q_dq
        if F < 1.0:
            depth = _axis_depth_gradient(local, a, x[9], x[10], depth_grad)
            if -depth > d:  # the cap binds (taubin_distances)
                dd_dl[:] = -depth_grad[:3]
                J[i, 6:11] = -depth_grad[3:]
        for k in range(3):  # dd/dc = -R dd/dl
            row = 3 + 3 * k
            J[i, k] = -(
                packed[0, row] * dd_dl[0] + packed[0, row + 1] * dd_dl[1] + packed[0, row + 2] * dd_dl[2]
            )
    fill_rotation_columns(J, x, points)
    return J


@njit(cache=True)
def fill_rotation_columns(J, x, points):
    """Columns 3-5 of a Jacobian J (N, 11) of distances that depend on the pose only through
    the local points l = R^T (p - c), from its centre columns 0-2: with v = p - c and the
    point gradient grad_p d = -dd/dc,

        dd/dw = (grad_p d x v)^T J_l(w),

    J_l the left Jacobian of SO(3) at the rotation vector w (``_left_jacobian``)."""
    left = _left_jacobian(x)
    for i in range(points.shape[0]):
        g0, g1, g2 = -J[i, 0], -J[i, 1], -J[i, 2]
        v0, v1, v2 = points[i, 0] - x[0], points[i, 1] - x[1], points[i, 2] - x[2]
        c0, c1, c2 = g1 * v2 - g2 * v1, g2 * v0 - g0 * v2, g0 * v1 - g1 * v0
        for k in range(3):
            J[i, 3 + k] = c0 * left[0, k] + c1 * left[1, k] + c2 * left[2, k]


@njit(cache=True)
def _left_jacobian(x):
    """Left Jacobian (3, 3) of SO(3) at the rotation vector w = x[3:6]: R(w + dw) = exp(J_l dw) R(w)
    to first order."""
    theta = math.sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5])
    K = np.array([[0.0, -x[5], x[4]], [x[5], 0.0, -x[3]], [-x[4], x[3], 0.0]])
    if theta > 1e-8:
        c1, c2 = (1.0 - math.cos(theta)) / theta**2, (theta - math.sin(theta)) / theta**3
        return np.eye(3) + c1 * K + c2 * (K @ K)
    return np.eye(3) + 0.5 * K


@njit(cache=True)
def taubin_jacobian_fixed_norm(x, points):
    """Approximate Jacobian (N, 11) of the uncapped ``taubin_distances`` d = (F - 1) / ||grad F||,
    1.0-1.5 times cheaper than ``taubin_jacobian``: for screening fit starts.

    Pose and scale columns are analytic with the normalisation held fixed (its derivative
    enters multiplied by F - 1, which vanishes on the surface, but it biases the stationary
    point by O(sigma^2), so final fits use the exact Jacobian): with g = grad F, p - c = v,
    local coordinates l = R^T v and local gradient h = R^T g,

        dF/dc = -g,   dF/dw = (g x v)^T J_l(w),   dF/dlog a_k = -l_k h_k,

    J_l the left Jacobian of SO(3) at the rotation vector w (the rotation columns by
    ``fill_rotation_columns`` from the centre columns). The two exponent columns are forward
    differences of d.
    """
    packed = packed_from_parameters(x)
    R = packed[0, 3:12].reshape(3, 3)
    n = points.shape[0]
    J = np.empty((n, x.size))
    r0 = np.empty(n)
    v = np.empty(3)
    g = np.empty(3)
    for i in range(n):
        f, g[0], g[1], g[2] = gauge_point(points[i, 0], points[i, 1], points[i, 2], packed, 0)
        norm = max(math.sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]), 1e-9)
        r0[i] = (f - 1.0) / norm  # as taubin_distances, uncapped
        inv_norm = 1.0 / norm
        for k in range(3):
            v[k] = points[i, k] - x[k]
            J[i, k] = -g[k] * inv_norm
        for k in range(3):
            local = R[0, k] * v[0] + R[1, k] * v[1] + R[2, k] * v[2]
            grad_local = R[0, k] * g[0] + R[1, k] * g[1] + R[2, k] * g[2]
            J[i, 6 + k] = -local * grad_local * inv_norm
    for j in (9, 10):
        step = 1e-6 * max(1.0, abs(x[j]))
        xp = x.copy()
        xp[j] += step
        J[:, j] = (taubin_distances(xp, points, False) - r0) / step
    fill_rotation_columns(J, x, points)
    return J


def gauge_rows(
    points: np.ndarray,
    centers: np.ndarray,
    rotations: np.ndarray,
    scales: np.ndarray,
    epsilons: np.ndarray,
    point_idx: np.ndarray,
    sq_idx: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Gauge ``F`` and world gradient for K (point, superquadric) pairs in one compiled call.

    Args:
        points: Points, shape (N, 3) [m].
        centers, rotations, scales, epsilons: M superquadrics, shapes (M, 3), (M, 3, 3)
            (columns = axes in the world), (M, 3) [m] and (M, 2).
        point_idx, sq_idx: Row k pairs point ``point_idx[k]`` with superquadric ``sq_idx[k]``.

    Returns:
        ``F`` (K,) (1 on the surface) and ``dF/dp`` (K, 3) [1/m].
    """
    return _gauge_kernel(
        np.ascontiguousarray(points, float),
        pack(centers, rotations, scales, epsilons),
        np.ascontiguousarray(point_idx, np.int64),
        np.ascontiguousarray(sq_idx, np.int64),
    )


@dataclass(frozen=True)
class Superquadric:
    """One superquadric: centre [m], rotation (3, 3), scales [m] and exponents (eps1, eps2)."""

    center: np.ndarray
    rotation: np.ndarray
    scale: np.ndarray
    epsilon: np.ndarray

    def __post_init__(self) -> None:
        c = _finite_array(self.center, (3,), "center")
        r = _finite_array(self.rotation, (3, 3), "rotation")
        a = _finite_array(self.scale, (3,), "scale")
        e = _finite_array(self.epsilon, (2,), "epsilon")
        if not np.allclose(r.T @ r, np.eye(3), atol=1e-6) or np.linalg.det(r) < 0:
            raise InvalidInputError("rotation must be a proper rotation matrix (R^T R = I, det +1)")
        if np.any(a <= 0):
            raise InvalidInputError(f"scale must be positive, got {a.tolist()}")
        if np.any(e < EPSILON_MIN) or np.any(e > EPSILON_MAX):
            raise InvalidInputError(
                f"epsilon must lie in [{EPSILON_MIN}, {EPSILON_MAX}] (convex shapes), got {e.tolist()}"
            )
        for name, value in (("center", c), ("rotation", r), ("scale", a), ("epsilon", e)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    def gauge(self, p_world: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``F`` (shape (N,)) and ``dF/dp`` (shape (N, 3)) at points of shape (N, 3) [m]."""
        p = np.atleast_2d(np.asarray(p_world, dtype=float))
        n = p.shape[0]
        return gauge_rows(
            p,
            self.center[None],
            self.rotation[None],
            self.scale[None],
            self.epsilon[None],
            np.arange(n),
            np.zeros(n, dtype=np.int64),
        )

    def value(self, p_world: np.ndarray) -> np.ndarray:
        """The paper's inside-outside function ``g = F^(2/eps1)``, shape (N,); may be +inf far away."""
        f_value, _ = self.gauge(p_world)
        with np.errstate(over="ignore"):
            return np.power(f_value, 2.0 / self.epsilon[0])

    def value_and_gradient(self, p_world: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``g`` (N,) and ``dg/dp`` (N, 3), from ``dg = (2/eps1) F^(2/eps1 - 1) dF``."""
        f_value, grad_f = self.gauge(p_world)
        k = 2.0 / self.epsilon[0]
        with np.errstate(over="ignore", invalid="ignore"):
            g = np.power(f_value, k)
            dg = (k * np.power(f_value, k - 1.0))[:, None] * grad_f
        return g, np.nan_to_num(dg, nan=0.0, posinf=np.finfo(float).max, neginf=-np.finfo(float).max)

    def contains(self, p_world: np.ndarray) -> np.ndarray:
        """Boolean mask (N,) of points strictly inside (F < 1)."""
        return self.gauge(p_world)[0] < 1.0

    def volume(self) -> float:
        """Volume [m^3]: 2 a_x a_y a_z eps1 eps2 B(eps1/2 + 1, eps1) B(eps2/2, eps2/2)."""
        from scipy.special import beta

        e1, e2 = self.epsilon
        return float(2.0 * np.prod(self.scale) * e1 * e2 * beta(e1 / 2 + 1, e1) * beta(e2 / 2, e2 / 2))

    @staticmethod
    def enclosing_box(
        center: np.ndarray, rotation: np.ndarray, half_extents: np.ndarray, epsilon: float = 0.1
    ) -> Superquadric:
        """Smallest superquadric with exponents (e, e) and the box's axes containing the box.

        g at a corner of the box scaled by s is 3 s^(-2/e), so s = 3^(e/2) puts every corner on
        or inside the surface (5.6 % per axis for e = 0.1).
        """
        s = 3.0 ** (epsilon / 2.0)
        return Superquadric(
            center, rotation, np.asarray(half_extents, float) * s, np.array([epsilon, epsilon])
        )

    @staticmethod
    def enclosing_cylinder(
        center: np.ndarray,
        rotation: np.ndarray,
        radius: float,
        half_height: float,
        epsilon: float = 0.1,
    ) -> Superquadric:
        """Smallest superquadric with exponents (e, 1), axis = local z, containing the cylinder.

        g on the rim of the cylinder scaled by s is 2 s^(-2/e), so s = 2^(e/2).
        """
        s = 2.0 ** (epsilon / 2.0)
        scale = np.array([radius, radius, half_height], float) * s
        return Superquadric(center, rotation, scale, np.array([epsilon, 1.0]))

    @staticmethod
    def sphere(center: np.ndarray, radius: float) -> Superquadric:
        """A sphere: exponents (1, 1), equal scales."""
        return Superquadric(center, np.eye(3), np.full(3, float(radius)), np.array([1.0, 1.0]))


def _finite_array(value: object, shape: tuple[int, ...], name: str) -> np.ndarray:
    arr = np.array(value, dtype=float)
    if arr.shape != shape:
        raise InvalidInputError(f"{name} must have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{name} must be finite, got {arr.tolist()}")
    return arr
