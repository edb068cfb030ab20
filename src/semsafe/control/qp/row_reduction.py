"""Preparing barrier rows for the QP in one compiled pass.

Row i of the filter is  G_i u >= b_i  (``barriers.row_pass``), with joint-velocity bounds
lb <= u <= ub. A row is

* dropped when no u in the box can violate it:  sum_j min(G_ij lb_j, G_ij ub_j) >= b_i;
* dropped when no u in the optimum ellipsoid E can violate it (below);
* scaled to unit norm otherwise (same feasible set, better conditioned);
* infeasible when its gradient vanishes (||G_i|| < MIN_ROW_NORM) and it was not dropped.

The optimum ellipsoid. The cost is 1/2 u^T H u + f^T u with H = L L^T, minimiser
c = -H^-1 f, and cost(u) - cost(c) = 1/2 (u - c)^T H (u - c). When u = 0 is feasible (every
h_i >= 0 and lb <= 0 <= ub), the optimum of the problem with any rows dropped costs at most
cost(0), so lies in  E = {c + L^-T z : ||z|| <= r},  r = ||L^T c||.  On E,
min G_i u = G_i c - r ||L^-1 G_i^T||.  Rows that
hold on all of E are satisfied by that optimum, so dropping them changes nothing.
"""

from __future__ import annotations

import numpy as np

from semsafe.compiled import kernel

MIN_ROW_NORM = 1e-9


@kernel
def optimum_ellipsoid(H, f):
    """(c (n,), L^-1 (n, n), r) of the ellipsoid E for the cost (H, f)."""
    L = np.linalg.cholesky(H)
    L_inv = np.linalg.inv(L)
    c = -(L_inv.T @ (L_inv @ f))
    r = np.sqrt(np.sum((L.T @ c) ** 2))
    return c, L_inv, r


@kernel(inline="always")
def box_then_write(g, b, lb, ub, rows, rhs, k):
    """Row g (n,) >= b, after the ellipsoid test: 0 dropped (it holds on the whole box), 1
    written to ``rows[k]`` and ``rhs[k]`` scaled to unit norm, -1 infeasible (non-finite, or no
    gradient)."""
    n = g.size
    worst = 0.0
    norm2 = 0.0
    for j in range(n):
        worst += min(g[j] * lb[j], g[j] * ub[j])
        norm2 += g[j] * g[j]
    if not (np.isfinite(worst) and np.isfinite(b)):
        return -1
    if worst >= b:
        return 0
    norm = np.sqrt(norm2)
    if norm < MIN_ROW_NORM:
        return -1
    inv = 1.0 / norm
    for j in range(n):
        rows[k, j] = g[j] * inv
    rhs[k] = b * inv
    return 1


@kernel(inline="always")
def reduce_row(g, b, lb, ub, c, L_inv, r, use_ellipsoid, rows, rhs, k):
    """Row g (n,) >= b against the ellipsoid, then the box (module doc): 0 dropped, 1 written
    (``box_then_write``), -1 infeasible."""
    if use_ellipsoid and np.isfinite(b):
        at_c = 0.0
        wn = 0.0
        for j in range(g.size):
            at_c += g[j] * c[j]
            acc = 0.0
            for q in range(j + 1):
                acc += L_inv[j, q] * g[q]
            wn += acc * acc
        if at_c - r * np.sqrt(wn) >= b:
            return 0
    return box_then_write(g, b, lb, ub, rows, rhs, k)


@kernel
def reduce_rows(G, b, lb, ub, c, L_inv, r, use_ellipsoid):
    """(kept row indices (k,), unit rows (k, n), bounds (k,), first infeasible row or -1).

    A non-finite entry in a row makes it infeasible (conservative: the filter then stops).
    """
    m, n = G.shape
    keep = np.empty(m, dtype=np.int64)
    rows = np.empty((m, n))
    rhs = np.empty(m)
    k = 0
    infeasible = -1
    for i in range(m):
        verdict = reduce_row(G[i], b[i], lb, ub, c, L_inv, r, use_ellipsoid, rows, rhs, k)
        if verdict < 0 and infeasible < 0:
            infeasible = i
        elif verdict > 0:
            keep[k] = i
            k += 1
    return keep[:k], rows[:k], rhs[:k], infeasible
