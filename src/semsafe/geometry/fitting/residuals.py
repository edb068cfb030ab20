"""The superquadric fit's residuals and their Jacobians, compiled.

A fit's parameter vector is x = (centre (3) [m], rotation vector (3), log scales (3), eps1,
eps2). The residual of a point is its first-order (Taubin) distance (F - 1) / ||grad F|| [m]
to the surface, capped inside by the distance along the nearest local axis; the Jacobians are
analytic (``taubin_jacobian``) or, with the scale norm fixed, by differences
(``taubin_jacobian_fixed_norm``). The gauge F is ``superquadric.gauge_point`` (inlined; an edit of it
recompiles these kernels: ``semsafe.compiled``).
"""

from __future__ import annotations

import math

import numpy as np

from semsafe.compiled import kernel
from semsafe.geometry.shapes.superquadric import PACKED_WIDTH, TINY, gauge_point


@kernel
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


@kernel
def taubin_distances(x, points, capped=True):
    """First-order distances (F - 1) / ||grad F|| [m] (N,) of points (N, 3) to the
    superquadric with parameters x = (centre (3), rotation vector (3), log scales (3), eps1,
    eps2): the residual of ``fitting.single_fit`` (argument order of scipy's least_squares).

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


@kernel(inline="always")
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


@kernel(inline="always")
def _log_power(u, k):
    """(log u, u^k) for u >= 0, k > 0 (log 0 stands as 0: every term it enters is multiplied by
    a power of u that vanishes)."""
    if u > 0.0:
        lu = math.log(u)
        return lu, math.exp(k * lu)
    return 0.0, 0.0


@kernel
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


@kernel(inline="always")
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
    A = max(pw0 + pw1, TINY)
    lA = math.log(A)
    Ar = math.exp(r * lA)
    g = max(Ar + pw2, TINY)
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


@kernel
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


@kernel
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


@kernel
def _left_jacobian(x):
    """Left Jacobian (3, 3) of SO(3) at the rotation vector w = x[3:6]: R(w + dw) = exp(J_l dw) R(w)
    to first order."""
    theta = math.sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5])
    K = np.array([[0.0, -x[5], x[4]], [x[5], 0.0, -x[3]], [-x[4], x[3], 0.0]])
    if theta > 1e-8:
        c1, c2 = (1.0 - math.cos(theta)) / theta**2, (theta - math.sin(theta)) / theta**3
        return np.eye(3) + c1 * K + c2 * (K @ K)
    return np.eye(3) + 0.5 * K


@kernel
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
