"""How fast each sphere can move at the QP's optimum: the broad phase's speed bounds, compiled.

When u = 0 is feasible, the optimum lies in the ellipsoid E = {c + L^-T z : ||z|| <= r}
(``qp.row_reduction``). On E, sphere s (Jacobian J_s (3, n)) moves at most
||J_s c|| + r ||M_s||_2 with M_s = L^-1 J_s^T (n, 3), and ||M_s||_2^2 is the largest eigenvalue
of K_s = M_s^T M_s = J_s H^-1 J_s^T (3, 3), at most its trace and its largest absolute row sum
(Gershgorin), so at most

    w_s = ||J_s c|| + r sqrt(min(tr K_s, max_i sum_j |K_s,ij|))       [m/s].
"""

from __future__ import annotations

import numpy as np

from semsafe.compiled import kernel


@kernel
def sphere_terms(J, c, L_inv, r):
    """Per sphere s: J_s c (S, 3) [m/s], M_s = L^-1 J_s^T (S, n, 3), K_s = M_s^T M_s (S, 3, 3)
    and the speed bound w_s (S,) [m/s] on E (module doc). A row d^T (J_a - J_o) u then has
    G c = d^T (J_a c - J_o c) and L^-1 G^T = (M_a - M_o) d; with no J_o, ||L^-1 G^T||^2 =
    d^T K_a d."""
    S, _, n = J.shape
    Jc = np.empty((S, 3))
    M = np.empty((S, n, 3))
    K = np.empty((S, 3, 3))
    w = np.empty(S)
    for s in range(S):  # scalar accumulators: three times faster than indexed ones
        for i in range(3):
            acc = 0.0
            for j in range(n):
                acc += J[s, i, j] * c[j]
            Jc[s, i] = acc
        for j in range(n):  # L_inv is lower triangular
            m0 = m1 = m2 = 0.0
            for q in range(j + 1):
                v = L_inv[j, q]
                m0 += v * J[s, 0, q]
                m1 += v * J[s, 1, q]
                m2 += v * J[s, 2, q]
            M[s, j, 0], M[s, j, 1], M[s, j, 2] = m0, m1, m2
        k00 = k01 = k02 = k11 = k12 = k22 = 0.0
        for j in range(n):
            m0, m1, m2 = M[s, j, 0], M[s, j, 1], M[s, j, 2]
            k00 += m0 * m0
            k01 += m0 * m1
            k02 += m0 * m2
            k11 += m1 * m1
            k12 += m1 * m2
            k22 += m2 * m2
        K[s, 0, 0], K[s, 0, 1], K[s, 0, 2] = k00, k01, k02
        K[s, 1, 0], K[s, 1, 1], K[s, 1, 2] = k01, k11, k12
        K[s, 2, 0], K[s, 2, 1], K[s, 2, 2] = k02, k12, k22
        trace = k00 + k11 + k22
        rows = max(
            abs(k00) + abs(k01) + abs(k02), abs(k01) + abs(k11) + abs(k12), abs(k02) + abs(k12) + abs(k22)
        )
        w[s] = np.sqrt(Jc[s, 0] ** 2 + Jc[s, 1] ** 2 + Jc[s, 2] ** 2) + r * np.sqrt(min(trace, rows))
    return Jc, M, K, w
