"""The filter QP's cost and joint bounds at one state, in one compiled call.

Cost  1/2 u^T H u + f^T u  with  H = 2 I + H_rot,  f = -2 u_cmd' + f_rot,  where u_cmd' is the
command scaled down, its direction kept, when max |u_cmd_j| > cap (``COMMAND_SCALE_CAP`` times
the largest speed limit) and (H_rot, f_rot) the rotation cost (``rotation_cost``) when it is on.

H >= 2 I (``H_MIN_EIGENVALUE``): the rotation cost adds a positive semi-definite term.

Bounds  max(-v, g (q_lo - q)) <= u <= min(v, g (q_hi - q)),  each clipped to [-v, v] and
lb <= ub kept (outside a limit the joint heads back at most at v, whatever the gain asks).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from semsafe.compiled import kernel
from semsafe.control.qp.row_reduction import optimum_ellipsoid
from semsafe.geometry.rotations import rotation_log

H_MIN_EIGENVALUE = 2.0
"""A lower bound on the smallest eigenvalue of H (its tracking term 2 I)."""


class CostSettings(NamedTuple):
    """What ``cost_and_bounds`` reads besides the state, fixed when a filter is built: the
    command ``cap`` [rad/s], the speed limits ``v`` (n,) [rad/s], the joint range ``q_lo``,
    ``q_hi`` (n,) [rad] less its margin, the joint-limit ``gain`` [1/s], and the rotation
    cost: ``rotation_on``, its weights ``w1``, ``w2`` [1/s^2] and ``horizon`` [s]."""

    cap: float
    v: np.ndarray
    q_lo: np.ndarray
    q_hi: np.ndarray
    gain: float
    rotation_on: bool
    w1: float
    w2: float
    horizon: float


class QPSetup(NamedTuple):
    """What ``cost_and_bounds`` returns: the cost (H (n, n), f (n,)), the bounds (lb, ub (n,))
    [rad/s] and the cost's optimum ellipsoid (c (n,), L_inv (n, n), r)."""

    H: np.ndarray
    f: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    c: np.ndarray
    L_inv: np.ndarray
    r: float

    @property
    def zero_in_bounds(self) -> bool:
        """Whether u = 0 satisfies the bounds (the ellipsoid then holds the optimum if every
        row has h >= 0)."""
        return self.lb.max() <= 0.0 <= self.ub.min()


@kernel
def cost_and_bounds(q, u_cmd, R_des, R_tcp, J_rot, settings):
    """(H (n, n), f (n,), lb (n,), ub (n,), c, L_inv, r) at q (n,) [rad] for u_cmd (n,) [rad/s]
    (module doc), with the optimum ellipsoid (c, L_inv, r) of the cost (``row_reduction``).

    ``settings`` is a ``CostSettings``: ``rotation_on`` adds the rotation cost of weights (w1,
    w2) over ``horizon`` between R_des and R_tcp (3, 3), with the TCP's rotational Jacobian
    J_rot (3, n).
    """
    cap, v, q_lo, q_hi, gain, rotation_on, w1, w2, horizon = settings
    n = q.size
    largest = 0.0
    for j in range(n):
        largest = max(largest, abs(u_cmd[j]))
    scale = cap / largest if largest > cap else 1.0
    H = 2.0 * np.eye(n)
    f = np.empty(n)
    lb = np.empty(n)
    ub = np.empty(n)
    for j in range(n):
        f[j] = -2.0 * (u_cmd[j] * scale)
        hi = min(max(gain * (q_hi[j] - q[j]), -v[j]), v[j])
        lo = min(max(gain * (q_lo[j] - q[j]), -v[j]), v[j])
        ub[j] = hi
        lb[j] = min(lo, hi)
    if rotation_on:
        e = rotation_log(R_des @ R_tcp.T)
        k_h = 2.0 * (w1 + w2) * horizon * horizon
        k_f = -2.0 * w1 * horizon
        for a in range(n):
            for b in range(n):
                jtj = J_rot[0, a] * J_rot[0, b] + J_rot[1, a] * J_rot[1, b] + J_rot[2, a] * J_rot[2, b]
                H[a, b] += k_h * jtj
            f[a] += k_f * (J_rot[0, a] * e[0] + J_rot[1, a] * e[1] + J_rot[2, a] * e[2])
    c, L_inv, r = optimum_ellipsoid(H, f)
    return H, f, lb, ub, c, L_inv, r
