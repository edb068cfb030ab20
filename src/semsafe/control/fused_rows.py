"""The QP's barrier rows in one compiled pass: a broad phase, the rows, alpha and the reduction.

``SafetyFilter`` calls this on every step whose state violates nothing; any other step takes
the general path (``ConstraintSet.evaluate``, ``rhs_of``, ``reduce_rows``, recovery). One call
walks every row of the supported groups (superquadric envelopes, the table, self-collision
pairs) and writes the reduced rows into buffers allocated once.

Broad phase. When u = 0 is feasible, the optimum lies in the ellipsoid
E = {c + L^-T z : ||z|| <= r} (``row_reduction``). On E, sphere s (Jacobian J_s (3, n)) moves
at most ||J_s c|| + r ||J_s L^-T||_2, and ||J_s L^-T||_2 <= ||J_s||_F ||L^-1||_2 with
||L^-1||_2 <= 1 / sqrt(2) as H >= 2 I (``qp_setup``), so at most

    w_s = ||J_s c|| + r ||J_s||_F / sqrt(2)       [m/s].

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

import math

import numpy as np
from numba import njit

from semsafe.control.constraint_set import ConstraintSet
from semsafe.control.qp_setup import H_MIN_EIGENVALUE, QPSetup
from semsafe.control.row_reduction import alpha_of, reduce_row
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
        scale = np.divide(1.0, inv_scale, out=np.zeros_like(inv_scale), where=inv_scale > 0)
        both_round = (self.packed[:, 15] >= 1.0) & (self.packed[:, 16] >= 1.0)  # 2 / eps - 1 >= 1
        self.lipschitz = np.where(both_round, 1.0 / np.maximum(scale.min(axis=1), 1e-300), 0.0)
        self.lipschitz = np.where(both_round, self.lipschitz, np.linalg.norm(inv_scale, axis=1))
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

    def reduce(self, p_spheres: np.ndarray, J_spheres: np.ndarray, setup: QPSetup, dt: float) -> int:
        """Rows kept (k: ``keep[:k]``, ``rows[:k]``, ``rhs[:k]``), or ``NEEDS_GENERAL_PATH``.

        p_spheres (S, 3) [m], J_spheres (S, 3, n), the QP's bounds (lb <= 0 <= ub) and optimum
        ellipsoid (``setup``), the period dt [s].
        """
        k, self.skipped = _fused_pass(
            p_spheres,
            J_spheres,
            self.kind,
            self.sphere_a,
            self.sphere_b,
            self.offset,
            self.gain,
            self.exponent,
            self.packed,
            self.lipschitz,
            setup.lb,
            setup.ub,
            setup.c,
            setup.L_inv,
            setup.r,
            1.0 / math.sqrt(H_MIN_EIGENVALUE),
            1.0 / dt,
            self.h,
            self.keep,
            self.rows,
            self.rhs,
        )
        return k


@njit(cache=True, inline="always")
def box_gauge(px, py, pz, packed, s):
    """max_i |x_i| at the local point x = R^T (p - c) / a: a lower bound on the gauge F."""
    P = packed
    dx, dy, dz = px - P[s, 0], py - P[s, 1], pz - P[s, 2]
    x0 = (P[s, 3] * dx + P[s, 6] * dy + P[s, 9] * dz) * P[s, 12]
    x1 = (P[s, 4] * dx + P[s, 7] * dy + P[s, 10] * dz) * P[s, 13]
    x2 = (P[s, 5] * dx + P[s, 8] * dy + P[s, 11] * dz) * P[s, 14]
    return max(abs(x0), abs(x1), abs(x2))


@njit(cache=True, inline="always")
def sphere_speed_bounds(J, c, r, l_inv_norm):
    """w_s = ||J_s c|| + r ||J_s||_F ||L^-1|| (S,) [m/s]: sphere s's speed bound on E (module doc)."""
    S, _, n = J.shape
    w = np.empty(S)
    for s in range(S):
        at_c = 0.0
        fro = 0.0
        for i in range(3):
            v = 0.0
            for j in range(n):
                v += J[s, i, j] * c[j]
                fro += J[s, i, j] * J[s, i, j]
            at_c += v * v
        w[s] = np.sqrt(at_c) + r * l_inv_norm * np.sqrt(fro)
    return w


@njit(cache=True)
def _fused_pass(
    p, J, kind, sa, sb, offset, gain, exponent, packed, lipschitz,
    lb, ub, c, L_inv, r, l_inv_norm, inv_dt, h_out, keep, rows, rhs,
):  # fmt: skip
    n = J.shape[2]
    w = sphere_speed_bounds(J, c, r, l_inv_norm)
    g = np.empty(n)
    scratch = np.empty(n)
    k = 0
    skipped = 0
    for i in range(kind.size):
        a = sa[i]
        if kind[i] == ENVELOPE:
            h_lb = box_gauge(p[a, 0], p[a, 1], p[a, 2], packed, i) - 1.0
            if h_lb > 0.0 and lipschitz[i] * w[a] <= alpha_of(h_lb, gain[i], exponent[i], inv_dt):
                h_out[i] = np.nan
                skipped += 1
                continue
            f, gx, gy, gz = gauge_point(p[a, 0], p[a, 1], p[a, 2], packed, i)
            h = f - 1.0
            for j in range(n):
                g[j] = gx * J[a, 0, j] + gy * J[a, 1, j] + gz * J[a, 2, j]
        elif kind[i] == TABLE:
            h = p[a, 2] - offset[i]
            h_out[i] = h
            if h > 0.0 and w[a] <= alpha_of(h, gain[i], exponent[i], inv_dt):
                continue
            for j in range(n):
                g[j] = J[a, 2, j]
        else:
            b = sb[i]
            dx, dy, dz = p[a, 0] - p[b, 0], p[a, 1] - p[b, 1], p[a, 2] - p[b, 2]
            dist = np.sqrt(dx * dx + dy * dy + dz * dz)
            h = dist - offset[i]
            h_out[i] = h
            if h > 0.0 and w[a] + w[b] <= alpha_of(h, gain[i], exponent[i], inv_dt):
                continue
            inv = 1.0 / max(dist, 1e-12)
            nx, ny, nz = dx * inv, dy * inv, dz * inv
            for j in range(n):
                g[j] = (
                    nx * (J[a, 0, j] - J[b, 0, j])
                    + ny * (J[a, 1, j] - J[b, 1, j])
                    + nz * (J[a, 2, j] - J[b, 2, j])
                )
        h_out[i] = h
        if not h >= 0.0:  # violated or NaN: recovery, a stop or the band rule decide
            return NEEDS_GENERAL_PATH, skipped
        b_i = -alpha_of(h, gain[i], exponent[i], inv_dt)
        verdict = reduce_row(g, b_i, lb, ub, c, L_inv, r, True, scratch, rows, rhs, k)
        if verdict < 0:
            return NEEDS_GENERAL_PATH, skipped
        if verdict > 0:
            keep[k] = i
            k += 1
    return k, skipped
