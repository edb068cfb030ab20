"""The one compiled pass over every barrier row, for the common step and the general path.

Row i of the filter, of any registered kind (``kind``), is

    G_i u >= b_i,   G_i = d_i^T (J_a - J_b),   b_i = -alpha_i(h_i) - h_t,i,

with (h, d, h_t) from the kind's row function, J_a, J_b the Jacobians (3, n) of its spheres (no
J_b for a single sphere) and alpha_i its class-K function capped at h_i / dt (``class_k``). The
pass iterates the kinds' tables in the constraint set's order; each kind's functions are found
from its token's type when the pass is compiled, so a new kind needs no edit here. Two drivers
share the rows:

* ``all_rows``: every row's h, G and b (the general path: recovery, the margin band, a stop;
  ``ConstraintSet.evaluate``).
* ``reduced_rows`` (the common step, every row satisfied): a broad phase, the rows and their
  reduction (``qp.row_reduction``) into buffers allocated once. It hands over to the general
  path (``NEEDS_GENERAL_PATH``) at the first row that is violated, non-finite, asks u = 0 to
  move (b > 0) or has no gradient.

Broad phase. When u = 0 is feasible the optimum lies in the ellipsoid E, on which sphere s
moves at most w_s [m/s] (``sphere_speeds``), so G_i u >= -Lip (w_a + w_b) with ||d|| <= Lip.
A row with h >= h_lb > 0 and h_t >= h_t,lb therefore holds on all of E when

    Lip (w_a + w_b) <= alpha(h_lb) + h_t,lb

(alpha is increasing, so -alpha(h) - h_t <= -alpha(h_lb) - h_t,lb): the exact ellipsoid test
would drop it too, so skipping it before
computing it changes nothing. A skipped row's h is left as NaN, unless the kind's bound is h
itself (``exact``); ``SafetyFilter`` fills the NaNs on demand (``FilterResult.h``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import literal_unroll

from semsafe.compiled import kernel
from semsafe.control.barriers.class_k import alpha_of
from semsafe.control.barriers.kind import barrier_bound, barrier_row
from semsafe.control.barriers.sphere_speeds import sphere_terms
from semsafe.control.qp.row_reduction import box_then_write

NEEDS_GENERAL_PATH = -1
"""What ``reduced_rows`` returns when the step needs the general path (module doc)."""


class RowArgs(NamedTuple):
    """What the reduced pass reads: the kinds' ``tables`` (a tuple), every row's class-K
    ``gain`` and ``exponent`` (m,), and ``inv_dt`` = 1 / dt [1/s]."""

    tables: tuple
    gain: np.ndarray
    exponent: np.ndarray
    inv_dt: float


class RowBuffers(NamedTuple):
    """What the reduced pass writes: every row's ``h`` (m,) (NaN where skipped), and the kept
    rows' indices ``keep`` (m,), unit ``rows`` (m, n) and bounds ``rhs`` (m,) (first k used)."""

    h: np.ndarray
    keep: np.ndarray
    rows: np.ndarray
    rhs: np.ndarray


class Ellipsoid(NamedTuple):
    """The QP's joint bounds ``lb``, ``ub`` (n,) [rad/s] and its optimum ellipsoid (``c``
    (n,), ``L_inv`` (n, n), ``r``) (``qp.row_reduction``)."""

    lb: np.ndarray
    ub: np.ndarray
    c: np.ndarray
    L_inv: np.ndarray
    r: float


@kernel
def _write_gradient(g, d0, d1, d2, J, a, o):
    """g (n,) = d^T (J_a - J_o) (no J_o when o < 0). A call of its own, once a row: an array
    handed to an inlined function costs a reference count each time (as once for every entry,
    which made the pass a quarter slower)."""
    for j in range(g.size):
        v = d0 * J[a, 0, j] + d1 * J[a, 1, j] + d2 * J[a, 2, j]
        if o >= 0:
            v -= d0 * J[o, 0, j] + d1 * J[o, 1, j] + d2 * J[o, 2, j]
        g[j] = v


@kernel
def all_rows(tables, p, J, gain, exponent, inv_dt):
    """(h (m,), G (m, n), b (m,)) of every row at sphere centres p (S, 3) [m] and Jacobians J
    (S, 3, n) (module doc)."""
    m = 0
    for table in literal_unroll(tables):
        m += table[1].size
    n = J.shape[2]
    h = np.empty(m)
    G = np.empty((m, n))
    b = np.empty(m)
    i = 0
    for table in literal_unroll(tables):
        token, sphere, other, params = table  # once per kind (``kind``: reference counts)
        for t in range(sphere.size):
            a, o = sphere[t], other[t]
            xb, yb, zb = (p[o, 0], p[o, 1], p[o, 2]) if o >= 0 else (0.0, 0.0, 0.0)
            value, d0, d1, d2, rate = barrier_row(token, params, t, p[a, 0], p[a, 1], p[a, 2], xb, yb, zb)
            h[i] = value
            b[i] = -alpha_of(value, gain[i], exponent[i], inv_dt) - rate
            _write_gradient(G[i], d0, d1, d2, J, a, o)
            i += 1
    return h, G, b


@kernel
def reduced_rows(p, J, row_args, ellipsoid, buffers):
    """(rows kept k or NEEDS_GENERAL_PATH, rows left NaN): the module doc's reduced pass at
    sphere centres p (S, 3) [m] and Jacobians J (S, 3, n), with ``RowArgs``, ``Ellipsoid``
    and ``RowBuffers``."""
    tables, gain, exponent, inv_dt = row_args
    lb, ub, c, L_inv, r = ellipsoid
    h_out, keep, rows, rhs = buffers
    n = J.shape[2]
    Jc, M, K, w = sphere_terms(J, c, L_inv, r)
    g = np.empty(n)
    k = 0
    skipped = 0
    i = -1
    for table in literal_unroll(tables):
        token, sphere, other, params = table  # once per kind (``kind``: reference counts)
        for t in range(sphere.size):
            i += 1
            a, o = sphere[t], other[t]
            speed = w[a] + (w[o] if o >= 0 else 0.0)
            xa, ya, za = p[a, 0], p[a, 1], p[a, 2]
            xb, yb, zb = (p[o, 0], p[o, 1], p[o, 2]) if o >= 0 else (0.0, 0.0, 0.0)
            h_lb, lipschitz, rate_lb, exact = barrier_bound(token, params, t, xa, ya, za, xb, yb, zb)
            if h_lb > 0.0 and lipschitz * speed <= alpha_of(h_lb, gain[i], exponent[i], inv_dt) + rate_lb:
                if exact:
                    h_out[i] = h_lb
                else:
                    h_out[i] = np.nan
                    skipped += 1
                continue
            value, d0, d1, d2, rate = barrier_row(token, params, t, xa, ya, za, xb, yb, zb)
            h_out[i] = value
            bound = -alpha_of(value, gain[i], exponent[i], inv_dt) - rate
            if not (0.0 <= value < np.inf) or bound > 0.0:  # recovery, a stop or the band rule
                return NEEDS_GENERAL_PATH, skipped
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
            if at_c - r * np.sqrt(wn) >= bound:  # holds on the ellipsoid (``row_reduction``)
                continue
            _write_gradient(g, d0, d1, d2, J, a, o)
            verdict = box_then_write(g, bound, lb, ub, rows, rhs, k)
            if verdict < 0:
                return NEEDS_GENERAL_PATH, skipped
            if verdict > 0:
                keep[k] = i
                k += 1
    return k, skipped
