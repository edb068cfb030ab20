"""The QP's barrier rows in one compiled pass: a broad phase, the rows, alpha and the reduction.

``SafetyFilter`` calls this on every step whose state violates nothing; any other step takes
the general path (``ConstraintSet.evaluate``, ``rhs_of``, ``reduce_rows``, recovery). One call
walks every row of the supported groups (superquadric envelopes, the table, self-collision
pairs) and writes the reduced rows into buffers allocated once.

Broad phase. When u = 0 is feasible, the optimum lies in the ellipsoid
E = {c + L^-T z : ||z|| <= r} (``row_reduction``). On E, sphere s (Jacobian J_s (3, n)) moves
at most ||J_s c|| + r ||M_s||_2 with M_s = L^-1 J_s^T (n, 3), and ||M_s||_2^2 is the largest
eigenvalue of K_s = M_s^T M_s = J_s H^-1 J_s^T (3, 3), at most its trace and its largest
absolute row sum (Gershgorin), so at most

    w_s = ||J_s c|| + r sqrt(min(tr K_s, max_i sum_j |K_s,ij|))       [m/s].

A row whose barrier changes at most |dh/dt| <= Lip w_s and whose value is at least h_lb > 0
holds on all of E when Lip w_s <= alpha(h_lb) (alpha is increasing): the exact ellipsoid test
of ``reduce_row`` would drop it too, so skipping it before computing it changes nothing. For
an envelope with scales a and exponents eps <= 2, at the local point x = R^T (p - c) / a:

* h_lb = max_i |x_i| - 1, as the gauge F >= max_i |x_i| (the envelope lies in its box);
* Lip = 1 / r_in, the inradius r_in = min(a) when both eps <= 1 (the envelope contains its
  ellipsoid), else 1 / ||1 / a|| (it contains the octahedron sum |x_i| / a_i <= 1).

Table and self-collision rows are distances (Lip = 1; a pair's two ends move, w_a + w_b); their
h is exact and cheap, so only their gradients are skipped. A skipped envelope row's h is left
as NaN: ``SafetyFilter`` fills it on demand (``FilterResult.h``).
"""

from __future__ import annotations

import numpy as np

from semsafe.compiled import kernel
from semsafe.control.constraint_set import ConstraintSet
from semsafe.control.qp_setup import QPSetup
from semsafe.control.row_reduction import alpha_of, box_then_write
from semsafe.control.self_collision_barriers import SelfCollisionBarriers
from semsafe.control.superquadric_barriers import SuperquadricBarriers
from semsafe.control.table_barrier import TableBarrier
from semsafe.geometry.superquadric import PACKED_WIDTH, gauge_point

ENVELOPE, TABLE, PAIR = 0, 1, 2
"""Row kinds of the compiled pass."""
NEEDS_GENERAL_PATH = -1
"""Returned when a computed row is violated (h < 0), non-finite or has no gradient."""


class FusedRows:
    """The static tables of every row, and the buffers the pass writes into.

    Build with ``FusedRows.of(constraints)``, which gives None when a group is of a kind the
    pass does not know (the filter then always takes the general path).
    """

    def __init__(self, constraints: ConstraintSet, n: int) -> None:
        kind, sphere_a, sphere_b, offset, packed = [], [], [], [], []
        for group in constraints.groups:
            m = len(group)
            if isinstance(group, SuperquadricBarriers):
                kind += [ENVELOPE] * m
                sphere_a += group.sphere_indices.tolist()
                sphere_b += [-1] * m
                offset += [0.0] * m
                packed.append(group.packed)
            elif isinstance(group, TableBarrier):
                kind += [TABLE] * m
                sphere_a += group.sphere_indices.tolist()
                sphere_b += [-1] * m
                offset += group.offset.tolist()
            else:  # SelfCollisionBarriers (``of`` checked)
                kind += [PAIR] * m
                sphere_a += group.pairs[:, 0].tolist()
                sphere_b += group.pairs[:, 1].tolist()
                offset += group.offset.tolist()
        m = len(kind)
        self.kind = np.asarray(kind, np.int64)
        self.sphere_a = np.asarray(sphere_a, np.int64)
        self.sphere_b = np.asarray(sphere_b, np.int64)
        self.offset = np.asarray(offset, float)
        self.gain, self.exponent = constraints.gains, constraints.exponents
        envelopes = np.vstack(packed) if packed else np.zeros((0, PACKED_WIDTH))
        self.packed = np.zeros((m, PACKED_WIDTH))  # row i's envelope at row i (zeros elsewhere)
        self.packed[self.kind == ENVELOPE] = envelopes
        inv_scale = self.packed[:, 12:15]
        both_round = (self.packed[:, 15] >= 1.0) & (self.packed[:, 16] >= 1.0)  # 2 / eps - 1 >= 1
        self.lipschitz = np.where(both_round, inv_scale.max(axis=1), np.linalg.norm(inv_scale, axis=1))
        self.lipschitz[self.kind != ENVELOPE] = 1.0
        """Bound on ||dh/dp|| of every row [1/m] (module doc)."""
        self.h = np.empty(m)
        """Every row's value at the last pass (NaN where the broad phase skipped it)."""
        self.keep = np.empty(m, np.int64)
        self.rows = np.empty((m, n))
        self.rhs = np.empty(m)
        self.skipped = 0
        """Rows the broad phase skipped at the last pass (their h is NaN)."""

    @classmethod
    def of(cls, constraints: ConstraintSet, n: int) -> FusedRows | None:
        known = (SuperquadricBarriers, TableBarrier, SelfCollisionBarriers)
        if not all(isinstance(g, known) for g in constraints.groups):
            return None
        return cls(constraints, n)

    @property
    def tables(self) -> tuple:
        """The per-row tables, in ``fused_pass``'s order."""
        return (
            self.kind,
            self.sphere_a,
            self.sphere_b,
            self.offset,
            self.gain,
            self.exponent,
            self.packed,
            self.lipschitz,
        )

    def row_args(self, dt: float) -> tuple:
        """The tables and constants ``compiled_step.certified_step`` passes to ``fused_pass``."""
        return (*self.tables, 1.0 / dt)

    @property
    def buffers(self) -> tuple:
        """(h, keep, rows, rhs): what ``fused_pass`` writes."""
        return self.h, self.keep, self.rows, self.rhs

    def reduce(self, p_spheres: np.ndarray, J_spheres: np.ndarray, setup: QPSetup, dt: float) -> int:
        """Rows kept (k: ``keep[:k]``, ``rows[:k]``, ``rhs[:k]``), or ``NEEDS_GENERAL_PATH``.

        p_spheres (S, 3) [m], J_spheres (S, 3, n), the QP's bounds (lb <= 0 <= ub) and optimum
        ellipsoid (``setup``), the period dt [s].
        """
        ellipsoid = (setup.lb, setup.ub, setup.c, setup.L_inv, setup.r, 1.0 / dt)
        k, self.skipped = fused_pass(p_spheres, J_spheres, *self.tables, *ellipsoid, *self.buffers)
        return k


@kernel(inline="always")
def box_gauge(px, py, pz, packed, s):
    """max_i |x_i| at the local point x = R^T (p - c) / a: a lower bound on the gauge F."""
    P = packed
    dx, dy, dz = px - P[s, 0], py - P[s, 1], pz - P[s, 2]
    x0 = (P[s, 3] * dx + P[s, 6] * dy + P[s, 9] * dz) * P[s, 12]
    x1 = (P[s, 4] * dx + P[s, 7] * dy + P[s, 10] * dz) * P[s, 13]
    x2 = (P[s, 5] * dx + P[s, 8] * dy + P[s, 11] * dz) * P[s, 14]
    return max(abs(x0), abs(x1), abs(x2))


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


@kernel
def fused_pass(
    p, J, kind, sa, sb, offset, gain, exponent, packed, lipschitz,
    lb, ub, c, L_inv, r, inv_dt, h_out, keep, rows, rhs,
):  # fmt: skip
    """(rows kept k or NEEDS_GENERAL_PATH, rows skipped): the module doc's pass over every row,
    at sphere positions p (S, 3) [m] and Jacobians J (S, 3, n), with the tables of
    ``FusedRows``, the QP's bounds, its ellipsoid (c, L_inv, r) and 1 / dt [1/s]; writes
    h_out (m,) and the kept rows into keep, rows, rhs."""
    n = J.shape[2]
    Jc, M, K, w = sphere_terms(J, c, L_inv, r)
    g = np.empty(n)
    k = 0
    skipped = 0
    for i in range(kind.size):
        a, o = sa[i], sb[i]  # the row is d^T (J_a - J_o) u (no J_o when o < 0)
        if kind[i] == ENVELOPE:
            h_lb = box_gauge(p[a, 0], p[a, 1], p[a, 2], packed, i) - 1.0
            if h_lb > 0.0 and lipschitz[i] * w[a] <= alpha_of(h_lb, gain[i], exponent[i], inv_dt):
                h_out[i] = np.nan
                skipped += 1
                continue
            f, d0, d1, d2 = gauge_point(p[a, 0], p[a, 1], p[a, 2], packed, i)
            h = f - 1.0
        elif kind[i] == TABLE:
            h = p[a, 2] - offset[i]
            d0, d1, d2 = 0.0, 0.0, 1.0
        else:
            dx, dy, dz = p[a, 0] - p[o, 0], p[a, 1] - p[o, 1], p[a, 2] - p[o, 2]
            dist = np.sqrt(dx * dx + dy * dy + dz * dz)
            h = dist - offset[i]
            inv = 1.0 / max(dist, 1e-12)
            d0, d1, d2 = dx * inv, dy * inv, dz * inv
        h_out[i] = h
        if not (0.0 <= h < np.inf):  # violated, NaN or infinite: recovery, a stop or the band rule
            return NEEDS_GENERAL_PATH, skipped
        alpha = alpha_of(h, gain[i], exponent[i], inv_dt)
        speed = w[a] + (w[o] if o >= 0 else 0.0)
        if kind[i] != ENVELOPE and speed <= alpha:  # a distance: Lip = 1 (module doc)
            continue
        at_c = d0 * Jc[a, 0] + d1 * Jc[a, 1] + d2 * Jc[a, 2]
        if o >= 0:
            at_c -= d0 * Jc[o, 0] + d1 * Jc[o, 1] + d2 * Jc[o, 2]
        if o < 0:  # d^T K_a d
            wn = (
                d0 * (K[a, 0, 0] * d0 + K[a, 0, 1] * d1 + K[a, 0, 2] * d2)
                + d1 * (K[a, 1, 0] * d0 + K[a, 1, 1] * d1 + K[a, 1, 2] * d2)
                + d2 * (K[a, 2, 0] * d0 + K[a, 2, 1] * d1 + K[a, 2, 2] * d2)
            )
        else:  # ||(M_a - M_o) d||^2
            wn = 0.0
            for j in range(n):
                x = (
                    (M[a, j, 0] - M[o, j, 0]) * d0
                    + (M[a, j, 1] - M[o, j, 1]) * d1
                    + (M[a, j, 2] - M[o, j, 2]) * d2
                )
                wn += x * x
        if at_c - r * np.sqrt(wn) >= -alpha:  # holds on the ellipsoid (``row_reduction``)
            continue
        for j in range(n):
            g[j] = d0 * J[a, 0, j] + d1 * J[a, 1, j] + d2 * J[a, 2, j]
            if o >= 0:
                g[j] -= d0 * J[o, 0, j] + d1 * J[o, 1, j] + d2 * J[o, 2, j]
        verdict = box_then_write(g, -alpha, lb, ub, rows, rhs, k)
        if verdict < 0:
            return NEEDS_GENERAL_PATH, skipped
        if verdict > 0:
            keep[k] = i
            k += 1
    return k, skipped
