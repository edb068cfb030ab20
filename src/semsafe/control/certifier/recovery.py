"""Recovery: the rows that lead a held object out of the forbidden regions it is already inside.

A state that violates a semantic barrier (h_i < 0) is no reason to stop (``SafetyFilter``).
The violated semantic rows sit out of the QP and soft rows take their place:
G_s u + s >= ``RECOVERY_TARGET`` with a slack s >= 0 costing ``RECOVERY_PENALTY`` s^2, so u
moves out as fast as the hard rows (collision, self collision, the table, the joint limits and
every region not violated) and the speed limits allow, never through an object. The soft rows
come from one of two strategies:

* route (first): the held object's centre c follows the ``EscapeRoute``, planned when the
  recovery starts or a region not on it is entered; the soft row is d^T J_c, d the unit
  heading along the route. Along a monotone route (one that goes no deeper into any envelope
  it starts inside, planned when the held object is near their surfaces: ``EscapeRoute``'s
  module doc) the violated rows are held at "no deeper" (their right-hand sides capped at 0)
  and every other row stays hard; along any other route, every row of a violated region part
  sits out.
* lead: one violated region part leads until it is left (the one nearest its exit, largest
  min h over its rows); its rows are the soft ones (a column above an object is left sideways:
  ``barriers.envelope``), the other violated rows sit out (escape directions of
  overlapping parts may cancel).

The route sees the regions but not the arm: its way may need a joint past its limit or an arm
link through an obstacle. So a strategy that makes no progress for ``STALL_TIME`` (the route's
remaining length shrinks by less than ``ROUTE_PROGRESS``, or the lead's total violation
sum(-h_i) by less than ``LEAD_PROGRESS``) hands over to the other (the route is then planned
anew from where the arm is).

Caution slows the operator's approach to a cautious object (its rows' class-K functions scaled
by ``FilterGains.caution_weight``); it does not slow a recovery. On a recovery's steps every row
has its function unscaled (``ConstraintSet.recovery_gains``, applied by ``FilterProblem.full``):
the way out may skirt a cautious object at its kind's rate, and still enters no region and
touches nothing, every other row being hard. In the dense desk, where 8 of the 17 objects ask for
caution, 5 of 60 random unsafe starts took over 1.5 s at caution's rate and none unscaled (at
most 1.27 s; 6 and 2 of 60 others, ``benchmarks/recovery.py`` seeds 1 and 2).
"""

from __future__ import annotations

import math

import numpy as np

from semsafe.control.barriers.constraint_set import ConstraintSet
from semsafe.control.certifier.escape_route import EscapeRoute
from semsafe.control.qp.qp_problem import QPProblem
from semsafe.robots.kinematics import Kinematics, KinematicsState

RECOVERY_PENALTY = 1e4
"""Weight of a slack's square [per (rad/s)^2] against the command's squared deviation: large, so
a recovery row holds whenever the hard rows allow it."""
RECOVERY_TARGET = 10.0
"""[rad/s] What a soft row asks of its unit gradient times u: more than any joint speed gives, so
the QP leaves the region as fast as the hard rows and the speed limits allow."""
STALL_TIME = 0.25
"""[s] A strategy without progress for this long hands over to the other."""
ROUTE_PROGRESS = 0.005
"""[m] Progress of the route: its remaining length must shrink by this much."""
LEAD_PROGRESS = 0.01
"""Progress of the lead: the total violation sum(-h_i) (gauge units) must shrink by this much."""


class Recovery:
    """The recovery strategies of one filter (module doc), with their state across steps.

    Args:
        constraints: The filter's rows.
        kinematics: The arm's kinematics.
        dt: The filter's period [s].
        margin: The envelopes' margin [m] besides the spheres' radii (``EscapeRoute``).
    """

    def __init__(self, constraints: ConstraintSet, kinematics: Kinematics, dt: float, margin: float) -> None:
        self.route = EscapeRoute(constraints, kinematics, margin)
        self._semantic = np.array([b.kind == "semantic" for b in constraints.barriers], bool)
        part_names = [b.name.rsplit("/", 1)[0] for b in constraints.barriers]  # region part, less sphere
        self._part_of = np.unique(part_names, return_inverse=True)[1] if part_names else np.zeros(0, int)
        self._stall_steps = max(1, math.ceil(STALL_TIME / dt))
        self._reset = False
        """Whether nothing has been remembered since the last ``reset``."""
        self.reset()

    def resume(self, previous: Recovery) -> None:
        """Go on with ``previous``'s recovery in these rows (a live map's swap, every 0.1 s): its
        strategy and its progress measure's best and stall count carry over, so a strategy that
        makes no progress across updates still hands over after ``STALL_TIME``. The route is
        planned anew in the new rows' envelopes, and the lead chosen anew."""
        if previous._reset:
            return
        self._reset = False
        self.strategy, self._best, self._since_best = previous.strategy, previous._best, previous._since_best

    def reset(self) -> None:
        """Forget the recovery (called on every step that violates nothing)."""
        if self._reset:
            return
        self._reset = True
        self.strategy = "route"
        self._route_rows: set[int] = set()
        self._lead = -1
        self._best = math.inf
        self._since_best = 0

    def rows(
        self,
        state: KinematicsState,
        keep: np.ndarray,
        rows: np.ndarray,
        rhs: np.ndarray,
        h: np.ndarray,
        recovering: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(keep, rows, rhs) of the hard rows and the soft rows (k, n) of a recovery step.

        ``keep`` are the row indices behind ``rows`` (r, n) and ``rhs`` (r,); ``h`` (m,) every
        row's value; ``recovering`` the violated semantic rows among ``keep``.
        """
        self._reset = False
        violated = set(recovering.tolist())
        if self.strategy == "route" and (not self._route_rows or not violated <= self._route_rows):
            if self._route_rows:  # a region entered: progress afresh (a new or resumed one keeps its own)
                self._best, self._since_best = math.inf, 0
            self.route.plan(state)
            self._route_rows = violated
        self._note_progress(state, h)
        if self.strategy == "route":
            heading = self.route.direction(state)
            row = np.zeros(0) if heading is None else heading @ self.route.centre_jacobian(state)
            if row.size and np.linalg.norm(row) > 1e-9:
                heading = (row / np.linalg.norm(row))[None]
                if self.route.monotone:  # the violated rows held at "no deeper", the rest hard
                    return keep, rows, np.where(np.isin(keep, recovering), np.minimum(rhs, 0.0), rhs), heading
                out = np.isin(self._part_of[keep], self._part_of[recovering])
                return keep[~out], rows[~out], rhs[~out], heading
            self._hand_over()
        parts = self._part_of[recovering]
        if self._lead not in parts:
            self._lead = max(set(parts.tolist()), key=lambda p: h[recovering[parts == p]].min())
        out = np.isin(keep, recovering)
        lead = np.isin(keep, recovering[parts == self._lead])
        return keep[~out], rows[~out], rhs[~out], rows[lead]

    def _note_progress(self, state: KinematicsState, h: np.ndarray) -> None:
        """Count the steps since the strategy's progress measure last improved; hand over
        after ``STALL_TIME`` without (module doc)."""
        if self.strategy == "route":
            measure, needed = self.route.remaining(state), ROUTE_PROGRESS
        else:
            measure, needed = float(-np.minimum(h[self._semantic], 0.0).sum()), LEAD_PROGRESS
        if measure < self._best - needed:
            self._best, self._since_best = measure, 0
        else:
            self._since_best += 1
        if self._since_best >= self._stall_steps:
            self._hand_over()
            if self.strategy == "route":
                self.route.plan(state)

    def _hand_over(self) -> None:
        """Switch to the other strategy, its progress measure started afresh."""
        self.strategy = "lead" if self.strategy == "route" else "route"
        self._lead = -1
        self._best, self._since_best = math.inf, 0


def soft_problem(problem: QPProblem, rows: np.ndarray, rhs: np.ndarray, soft: np.ndarray) -> QPProblem:
    """The reduced QP with hard ``rows`` (r, n) >= ``rhs`` and the ``soft`` rows (k, n) of a
    recovery, each relaxed by a slack s_i >= 0 costing ``RECOVERY_PENALTY`` s_i^2 and asking for
    ``RECOVERY_TARGET``: x = (u, s)."""
    if soft.shape[0] == 0:
        return QPProblem(problem.H, problem.f, rows, rhs, problem.lb, problem.ub)
    n, k, r = rows.shape[1], soft.shape[0], rows.shape[0]
    H = np.zeros((n + k, n + k))
    H[:n, :n] = problem.H
    H[n:, n:] = 2.0 * RECOVERY_PENALTY * np.eye(k)
    G = np.zeros((r + k, n + k))
    G[:r, :n] = rows
    G[r:, :n] = soft
    G[r:, n:] = np.eye(k)
    b = np.concatenate([rhs, np.full(k, RECOVERY_TARGET)])
    f = np.concatenate([problem.f, np.zeros(k)])
    lb = np.concatenate([problem.lb, np.zeros(k)])
    ub = np.concatenate([problem.ub, np.full(k, 1e6)])
    return QPProblem(H, f, G, b, lb, ub)
