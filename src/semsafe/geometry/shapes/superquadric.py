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
(see ``semsafe.control.barriers.discrete_margin``).

Homogeneity also gives overflow-free evaluation: with ``m = max_i |x_i|`` we evaluate at
``x / m`` (all components in [-1, 1]) and multiply back, ``F(x) = m F(x / m)``, and the gradient
is homogeneous of degree zero, ``grad F(x) = grad F(x / m)``.

The barrier rows on the gauge are in ``control.barriers.envelope``, the fit's residuals and
Jacobians in ``fitting.residuals``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from semsafe.compiled import kernel
from semsafe.exceptions import InvalidInputError

EPSILON_MIN = 0.02
"""Smallest shape exponent accepted: sharper shapes gain nothing and lose precision."""
EPSILON_MAX = 2.0
"""Largest shape exponent accepted: above 2 a superquadric is no longer convex."""
TINY = 1e-300
"""Floor of the gauge's intermediate sums (keeps powers and logs finite at the centre)."""


@kernel(inline="always")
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


@kernel(inline="always")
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
    a_xy = max(u0k * u0 + u1k * u1, TINY)
    a_pow_m1 = _power(a_xy, ratio)
    big_g = max(a_pow_m1 * a_xy + u2k * u2, TINY)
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


@kernel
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
        if (np.abs(r.T @ r - _EYE) > _ORTHONORMAL_TOL).any() or _det3(r) < 0:
            raise InvalidInputError("rotation must be a proper rotation matrix (R^T R = I, det +1)")
        if (a <= 0).any():
            raise InvalidInputError(f"scale must be positive, got {a.tolist()}")
        if (e < EPSILON_MIN).any() or (e > EPSILON_MAX).any():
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
        return float(np.prod(self.scale)) * volume_factor(float(self.epsilon[0]), float(self.epsilon[1]))

    @staticmethod
    def enclosing_box(
        center: np.ndarray, rotation: np.ndarray, half_extents: np.ndarray, epsilon: float = 0.1
    ) -> Superquadric:
        """Smallest superquadric with exponents (e, e) and the box's axes containing the box.

        g at a corner of the box scaled by s is 3 s^(-2/e), so s = 3^(e/2) puts every corner on
        or inside the surface (5.6 % per axis for e = 0.1).
        """
        s = Superquadric.box_enclosure_scale(epsilon)
        return Superquadric(
            center, rotation, np.asarray(half_extents, float) * s, np.array([epsilon, epsilon])
        )

    @staticmethod
    def box_enclosure_scale(epsilon: float = 0.1) -> float:
        """``enclosing_box``'s scale per half extent, 3^(e/2)."""
        return 3.0 ** (epsilon / 2.0)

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


@functools.lru_cache(maxsize=4096)
def volume_factor(e1: float, e2: float) -> float:
    """A superquadric's volume per a_x a_y a_z: 2 eps1 eps2 B(eps1/2 + 1, eps1) B(eps2/2, eps2/2)."""
    from scipy.special import beta

    return float(2.0 * e1 * e2 * beta(e1 / 2 + 1, e1) * beta(e2 / 2, e2 / 2))


_EYE = np.eye(3)
_ORTHONORMAL_TOL = 1e-6 + 1e-5 * _EYE
"""|R^T R - I| allowed per entry (np.allclose's atol 1e-6 and rtol 1e-5)."""


def _det3(r: np.ndarray) -> float:
    """det of a (3, 3) matrix (np.linalg.det costs more than the rest of a superquadric's check)."""
    return float(
        r[0, 0] * (r[1, 1] * r[2, 2] - r[1, 2] * r[2, 1])
        - r[0, 1] * (r[1, 0] * r[2, 2] - r[1, 2] * r[2, 0])
        + r[0, 2] * (r[1, 0] * r[2, 1] - r[1, 1] * r[2, 0])
    )


def _finite_array(value: object, shape: tuple[int, ...], name: str) -> np.ndarray:
    arr = np.array(value, dtype=float)
    if arr.shape != shape:
        raise InvalidInputError(f"{name} must have shape {shape}, got {arr.shape}")
    if not np.isfinite(arr).all():
        raise InvalidInputError(f"{name} must be finite, got {arr.tolist()}")
    return arr
