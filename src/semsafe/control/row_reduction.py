"""Preparing barrier rows for the QP in one compiled pass.

For each row  G_i u >= b_i  with joint-velocity bounds lb <= u <= ub:

* drop it when no u in the box can violate it:  sum_j min(G_ij lb_j, G_ij ub_j) >= b_i
  (the same QP solution, a smaller problem);
* scale it to unit norm:  (G_i / ||G_i||) u >= b_i / ||G_i||  (the same feasible set,
  better conditioned);
* a row with a vanishing gradient (||G_i|| < MIN_ROW_NORM) that is not redundant cannot be
  met by any u: it is reported as infeasible.
"""

from __future__ import annotations

import numpy as np
from numba import njit

MIN_ROW_NORM = 1e-9


@njit(cache=True)
def reduce_rows(G, b, lb, ub):  # noqa: ANN001, ANN201
    """(kept row indices (k,), unit rows (k, n), bounds (k,), first infeasible row or -1)."""
    m, n = G.shape
    keep = np.empty(m, dtype=np.int64)
    rows = np.empty((m, n))
    rhs = np.empty(m)
    k = 0
    infeasible = -1
    for i in range(m):
        worst = 0.0
        norm2 = 0.0
        for j in range(n):
            g = G[i, j]
            worst += min(g * lb[j], g * ub[j])
            norm2 += g * g
        if worst >= b[i]:
            continue
        norm = np.sqrt(norm2)
        if norm < MIN_ROW_NORM:
            if infeasible < 0:
                infeasible = i
            continue
        inv = 1.0 / norm
        for j in range(n):
            rows[k, j] = G[i, j] * inv
        rhs[k] = b[i] * inv
        keep[k] = i
        k += 1
    return keep[:k], rows[:k], rhs[:k], infeasible
