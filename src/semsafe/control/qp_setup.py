"""The filter QP's cost and joint bounds at one state, in one compiled call.

Cost  1/2 u^T H u + f^T u  with  H = 2 I + H_rot,  f = -2 u_cmd' + f_rot,  where u_cmd' is the
command scaled down, its direction kept, when max |u_cmd_j| > cap (``COMMAND_SCALE_CAP`` times
the largest speed limit) and (H_rot, f_rot) the rotation cost (``rotation_cost``) when it is on.

Bounds  max(-v, g (q_lo - q)) <= u <= min(v, g (q_hi - q)),  each clipped to [-v, v] and
lb <= ub kept (outside a limit the joint heads back at most at v, whatever the gain asks).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from semsafe.control.rotation_cost import rotation_log


@njit(cache=True)
def cost_and_bounds(q, u_cmd, cap, v, q_lo, q_hi, gain, rotation_on, R_des, R_tcp, J_rot, w1, w2, horizon):
    """(H (n, n), f (n,), lb (n,), ub (n,)) at q (n,) [rad] for u_cmd (n,) [rad/s] (module doc).

    ``rotation_on`` adds the rotation cost of weights (w1, w2) [1/s^2] over ``horizon`` [s]
    between R_des and R_tcp (3, 3), with the TCP's rotational Jacobian J_rot (3, n).
    """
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
    return H, f, lb, ub
