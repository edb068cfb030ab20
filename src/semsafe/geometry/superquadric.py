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


@njit(cache=True)
def taubin_jacobian(x, points, r0):
    """Jacobian (N, 11) of ``taubin_distances`` in one compiled call; ``r0`` (N,) are the
    distances at x. Forward differences, but for the rotation (``fill_rotation_columns``): 8
    distance evaluations, not 11."""
    J = np.empty((points.shape[0], x.size))
    for j in (0, 1, 2, 6, 7, 8, 9, 10):
        step = 1e-6 * max(1.0, abs(x[j]))
        xp = x.copy()
        xp[j] += step
        J[:, j] = (taubin_distances(xp, points) - r0) / step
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
    about four times cheaper than ``taubin_jacobian``: for screening fit starts.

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
