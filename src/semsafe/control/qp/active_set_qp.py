"""A dense dual active-set QP solver (Goldfarb and Idnani, 1983), compiled, for the filter's
small problems:

    minimise 1/2 x^T H x + f^T x   s.t.   G x >= b  (k rows),   lb <= x <= ub,

given L^-1 (H = L L^T) and the unconstrained minimiser c = -H^-1 f (``qp_setup`` computes both).
The bounds are the constraints k + j (x_j >= lb_j) and k + n + j (-x_j >= -ub_j).

From x = c and an empty active set A, each outer iteration adds the most violated constraint
p (slack s_p = a_p x - b_p < -``tol``). With B = L^-1 N_A = Q R (the active normals, a thin QR)
and v = L^-1 a_p, the primal direction is z = L^-T (v - Q Q^T v) and the dual one r = R^-1 Q^T v.
The step is the smaller of t2 = -s_p / ||v - Q Q^T v||^2 (p becomes active) and
t1 = min_{r_j > 0} u_j / r_j (an active multiplier reaches 0 and that constraint leaves):
x += t z, u_A -= t r, u_p += t. When a_p depends on the active normals (z = 0) only the dual
step is taken; when neither step exists the problem is infeasible. The optimum is unique (H
is positive definite), so this answers what daqp answers (``tests/test_active_set_qp.py``).

Returns (x, status): status 1 optimal, -1 infeasible, -2 iteration limit (callers then ask
daqp). An optimal x is clipped into the bounds: an active bound can drift by rounding on
ill-conditioned problems (7.8e-9 rad/s past a speed limit was seen on a recovery QP with its
penalised slacks), and the bounds are the joint limits, held exactly.
"""

from __future__ import annotations

import numpy as np

from semsafe.compiled import kernel

OPTIMAL, INFEASIBLE, ITERATION_LIMIT = 1, -1, -2


@kernel(inline="always")
def _normal(ci, G, k, n, out):
    """The normal a of constraint ``ci`` into ``out`` (n,)."""
    if ci < k:
        for j in range(n):
            out[j] = G[ci, j]
    else:
        for j in range(n):
            out[j] = 0.0
        out[(ci - k) % n] = 1.0 if ci < k + n else -1.0


@kernel(inline="always")
def _slack(ci, x, G, b, lb, ub, k, n):
    """a_ci x - b_ci."""
    if ci < k:
        s = -b[ci]
        for j in range(n):
            s += G[ci, j] * x[j]
        return s
    if ci < k + n:
        return x[ci - k] - lb[ci - k]
    return ub[ci - k - n] - x[ci - k - n]


@kernel
def solve_dense_qp(L_inv, c, G, b, lb, ub, tol, max_iter):
    """(x (n,), status) of the module doc's problem; L_inv (n, n) lower triangular."""
    n, k = c.size, b.size
    m = k + 2 * n
    x = c.copy()
    active = np.empty(n, np.int64)
    u = np.zeros(n)
    B = np.zeros((n, n))  # column i: L^-1 a of active constraint i
    Q = np.zeros((n, n))
    R = np.zeros((n, n))
    is_active = np.zeros(m, np.bool_)
    a_p = np.empty(n)
    v = np.empty(n)
    w = np.empty(n)
    r = np.empty(n)
    zt = np.empty(n)
    z = np.empty(n)
    na = 0
    iterations = 0
    while True:
        p, worst = -1, -tol
        for ci in range(k):  # the rows, then the bounds
            s = -b[ci]
            for j in range(n):
                s += G[ci, j] * x[j]
            if s < worst and not is_active[ci]:
                p, worst = ci, s
        for j in range(n):
            if x[j] - lb[j] < worst and not is_active[k + j]:
                p, worst = k + j, x[j] - lb[j]
            if ub[j] - x[j] < worst and not is_active[k + n + j]:
                p, worst = k + n + j, ub[j] - x[j]
        if p < 0:
            for j in range(n):  # bounds held exactly (an active one can drift by rounding)
                x[j] = min(max(x[j], lb[j]), ub[j])
            return x, OPTIMAL
        _normal(p, G, k, n, a_p)
        vv = 0.0
        for i in range(n):
            acc = 0.0
            for q in range(i + 1):
                acc += L_inv[i, q] * a_p[q]
            v[i] = acc
            vv += acc * acc
        u_p = 0.0
        while True:
            iterations += 1
            if iterations > max_iter:
                return x, ITERATION_LIMIT
            for col in range(na):  # thin QR of B (modified Gram-Schmidt)
                for i in range(n):
                    Q[i, col] = B[i, col]
                for prev in range(col):
                    d = 0.0
                    for i in range(n):
                        d += Q[i, prev] * Q[i, col]
                    R[prev, col] = d
                    for i in range(n):
                        Q[i, col] -= d * Q[i, prev]
                norm = 0.0
                for i in range(n):
                    norm += Q[i, col] * Q[i, col]
                norm = np.sqrt(norm)
                R[col, col] = norm
                for i in range(n):
                    Q[i, col] /= norm
            for col in range(na):
                d = 0.0
                for i in range(n):
                    d += Q[i, col] * v[i]
                w[col] = d
            for col in range(na - 1, -1, -1):  # r = R^-1 w
                d = w[col]
                for nxt in range(col + 1, na):
                    d -= R[col, nxt] * r[nxt]
                r[col] = d / R[col, col]
            zz = 0.0
            for i in range(n):
                d = v[i]
                for col in range(na):
                    d -= Q[i, col] * w[col]
                zt[i] = d
                zz += d * d
            t1, drop = np.inf, -1
            for col in range(na):
                if r[col] > 1e-12 and u[col] / r[col] < t1:
                    t1, drop = u[col] / r[col], col
            independent = zz > 1e-14 * vv
            t2 = -_slack(p, x, G, b, lb, ub, k, n) / zz if independent else np.inf
            if t1 == np.inf and t2 == np.inf:
                return x, INFEASIBLE
            t = min(t1, t2)
            if independent:
                for i in range(n):  # z = L^-T zt
                    d = 0.0
                    for q in range(i, n):
                        d += L_inv[q, i] * zt[q]
                    z[i] = d
                for i in range(n):
                    x[i] += t * z[i]
            for col in range(na):
                u[col] -= t * r[col]
            u_p += t
            if t2 <= t1:  # p joins the active set
                active[na], u[na], is_active[p] = p, u_p, True
                for i in range(n):
                    B[i, na] = v[i]
                na += 1
                break
            is_active[active[drop]] = False  # the blocking constraint leaves
            for col in range(drop, na - 1):
                active[col], u[col] = active[col + 1], u[col + 1]
                for i in range(n):
                    B[i, col] = B[i, col + 1]
            na -= 1
