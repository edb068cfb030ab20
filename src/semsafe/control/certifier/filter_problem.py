"""FilterProblem: the filter's QP at one state, built and not solved, so it can be inspected.

    minimise    1/2 u^T H u + f^T u                       (``qp_setup``: tracking, rotation)
    subject to  G u >= b                                  (``barriers.row_pass``)
                lb <= u <= ub                             (speed and joint-limit bounds)

Two ways to the rows. The common step (every row satisfied) is one compiled call
(``compiled_step``): kinematics, cost, the reduced rows and their solve. Any other step takes
the general path (``general``): every row (``ConstraintSet.rows``), reduced (``qp.row_reduction``),
then the recovery and band rules of ``SafetyFilter``'s module doc, which give the hard rows and
the soft rows of a recovery (a semantic row within ``SEMANTIC_BAND`` of its boundary follows the
band rule).

Moving rows (``barriers.moving_envelope``) can ask even u = 0 to move (b > 0). Scaling a
solution toward u = 0 (the discrete-time speed cap, ``certification``) would then break them,
so whenever a hard row has b > 0 the cap goes inside the QP as a box in its L1 ball,
|u_j| <= cap v_j / sum_k v_k: a solution then needs no scaling.
"""

from __future__ import annotations

from dataclasses import replace
from typing import NamedTuple

import numpy as np

from semsafe.compiled import entry_point
from semsafe.control.barriers.constraint_set import ConstraintSet
from semsafe.control.barriers.row_pass import NEEDS_GENERAL_PATH, Ellipsoid, RowBuffers, reduced_rows
from semsafe.control.certifier.compiled_step import (
    CostBuffers,
    SolverSettings,
    StepArgs,
    certified_step,
)
from semsafe.control.certifier.filter_result import FilterStatus
from semsafe.control.certifier.qp_setup import CostSettings, QPSetup, cost_and_bounds
from semsafe.control.certifier.recovery import Recovery
from semsafe.control.qp.qp_problem import QPProblem
from semsafe.control.qp.row_reduction import reduce_rows
from semsafe.robots.kinematics import Kinematics, KinematicsState

SEMANTIC_BAND = 1e-3
"""Gauge units: a semantic row violated by less than this (a discrete step's second-order
overshoot at the boundary: micrometres, well inside the envelopes' ``DiscreteMargin.cartesian``)
is held at no deeper and asked softly to recover, as a hard row in its margin band is, instead
of starting a recovery's route (which may cross the region to a far exit)."""


class GeneralRows(NamedTuple):
    """The general path's rows: the QP with every row (``problem``), every row's ``h`` (m,), the
    kept hard rows (indices ``keep`` (k,), unit ``rows`` (k, n), bounds ``rhs`` (k,)), the
    ``soft`` rows (s, n) of a recovery and the ``recovering`` rows (indices)."""

    problem: QPProblem
    h: np.ndarray
    keep: np.ndarray
    rows: np.ndarray
    rhs: np.ndarray
    soft: np.ndarray
    recovering: np.ndarray


class RowFailure(NamedTuple):
    """Why the general path found no rows to solve: a stop ``status``, the ``h`` to report and
    the ``detail`` naming the row."""

    status: FilterStatus
    h: np.ndarray
    detail: str


class FilterProblem:
    """Builds the filter's QP (module doc).

    Args:
        kinematics: The arm with the held object's spheres.
        constraints: Every barrier row.
        dt: The period [s] the discrete-time conditions hold for.
        cost: The cost and bounds' settings.
        recovery: The recovery strategies (``recovery``).
        solver: The compiled solver's settings (``max_rows`` -1 when another backend solves).
        speed_cap: The cap on sum_j |u_j| [rad/s] (module doc).
    """

    def __init__(
        self,
        kinematics: Kinematics,
        constraints: ConstraintSet,
        dt: float,
        cost: CostSettings,
        recovery: Recovery,
        solver: SolverSettings,
        speed_cap: float = np.inf,
    ) -> None:
        self.kinematics = kinematics
        self.cap_box = speed_cap * cost.v / cost.v.sum()
        """|u_j| <= cap_box_j [rad/s]: the speed cap's box inside the QP (module doc)."""
        self.constraints = constraints
        self.dt = dt
        self.cost = cost
        self.recovery = recovery
        n, m = kinematics.dof, len(constraints)
        self.row_buffers = RowBuffers(np.empty(m), np.empty(m, np.int64), np.empty((m, n)), np.empty(m))
        """Where the reduced pass writes (``row_pass``): h (NaN where skipped) and the kept rows."""
        self.cost_buffers = CostBuffers(np.empty((n, n)), np.empty(n), np.empty(n), np.empty(n))
        """H, f, lb, ub of the last compiled step, for a backend that takes its QP over."""
        self.step_args = StepArgs(
            kinematics.point_kinematics_args,
            cost,
            constraints.row_args(dt),
            self.row_buffers,
            self.cost_buffers,
            solver,
        )
        self._eye3 = np.eye(3)
        self._step = entry_point(certified_step, self.step_args, np.zeros(n), np.zeros(n), self._eye3)
        """``certified_step``'s machine code for this problem's argument types."""
        self._no_rows = np.zeros((0, n))
        self._semantic = np.array([b.kind == "semantic" for b in constraints.barriers], bool)

    def compiled(self, q: np.ndarray, u_cmd: np.ndarray, R_des: np.ndarray | None) -> tuple:
        """The common step's one call at q (n,) [rad] for u_cmd (n,) [rad/s]: what
        ``compiled_step.certified_step`` returns; its rows are in ``row_buffers``, its cost and
        bounds in ``cost_buffers``. q, u_cmd and R_des (3, 3) must be C-contiguous float arrays
        (``input_check``, ``SafetyFilter.R_des``)."""
        self.kinematics.place(q)
        return self._step(self.step_args, q, u_cmd, self._orientation(R_des))

    def setup(self, state: KinematicsState, u_cmd: np.ndarray, R_des: np.ndarray | None) -> QPSetup:
        """The cost, bounds and optimum ellipsoid at ``state`` (``qp_setup``), holding R_des."""
        return QPSetup(
            *cost_and_bounds(
                state.q, u_cmd, self._orientation(R_des), state.R_tcp, state.J_tcp[3:], self.cost
            )
        )

    def _orientation(self, R_des: np.ndarray | None) -> np.ndarray:
        if not self.cost.rotation_on:
            return self._eye3
        if R_des is None:
            raise ValueError("the rotation cost needs a latched orientation R_des")
        return R_des

    def full(self, state: KinematicsState, setup: QPSetup) -> tuple[QPProblem, np.ndarray, tuple | None]:
        """(QP with every row, h (m,), the ellipsoid (c, L^-1, r) or None): the ellipsoid holds
        the optimum when u = 0 is feasible (``qp.row_reduction``). In a recovery (a semantic row
        violated beyond ``SEMANTIC_BAND``) caution rows have their unscaled gains (``recovery``)."""
        h, G, b = self.constraints.rows(state, self.dt)
        if self.constraints.has_caution and self._recovering(h).any():
            b = self.constraints.rows(state, self.dt, recovering=True)[2]  # ``Recovery``'s gains
        ellipsoid = None
        if (h.size == 0 or (h.min() >= 0.0 and b.max() <= 0.0)) and setup.zero_in_bounds:
            ellipsoid = (setup.c, setup.L_inv, setup.r)
        return QPProblem(setup.H, setup.f, G, b, setup.lb, setup.ub), h, ellipsoid

    def _recovering(self, h: np.ndarray) -> np.ndarray:
        """Mask (m,) of the rows a recovery leads out of: semantic rows of values ``h`` (m,)
        violated beyond ``SEMANTIC_BAND``."""
        return self._semantic & (h < -SEMANTIC_BAND)

    def reduced(self, state: KinematicsState, setup: QPSetup) -> int:
        """Rows kept by the reduced pass at a computed state (in ``row_buffers``), or
        ``NEEDS_GENERAL_PATH``: what the compiled step does, for a state given."""
        if not setup.zero_in_bounds:
            return NEEDS_GENERAL_PATH
        ellipsoid = Ellipsoid(setup.lb, setup.ub, setup.c, setup.L_inv, setup.r)
        args = self.step_args.rows
        return reduced_rows(state.p_spheres, state.J_spheres, args, ellipsoid, self.row_buffers)[0]

    def general(self, state: KinematicsState, setup: QPSetup) -> GeneralRows | RowFailure:
        """Every row, reduced, with the recovery and band rules (``SafetyFilter``'s module doc);
        a ``RowFailure`` when a row is infeasible or not finite."""
        problem, h, ellipsoid = self.full(state, setup)
        c, L_inv, r = ellipsoid if ellipsoid is not None else (setup.c, setup.L_inv, 0.0)
        keep, rows, rhs, infeasible = reduce_rows(
            problem.G, problem.b, problem.lb, problem.ub, c, L_inv, r, ellipsoid is not None
        )
        if infeasible >= 0:
            name = self.constraints.barriers[infeasible].name
            if not (np.isfinite(h[infeasible]) and np.isfinite(problem.G[infeasible]).all()):
                return RowFailure(
                    FilterStatus.STOP_NONFINITE_BARRIER,
                    np.nan_to_num(h, nan=-1.0),
                    f"row {name} is not finite",
                )
            return RowFailure(FilterStatus.STOP_INFEASIBLE, h, f"row {name} has no gradient")
        recovering = keep[self._recovering(h)[keep]]
        soft = self._no_rows
        if recovering.size:
            keep, rows, rhs, soft = self.recovery.rows(state, keep, rows, rhs, h, recovering)
        else:
            self.recovery.reset()
        hk = h[keep]
        band = (hk < 0.0) & (~self._semantic[keep] | (hk >= -SEMANTIC_BAND))  # rows in their band
        if band.any():
            rhs = np.where(band, np.minimum(rhs, 0.0), rhs)
            soft = np.vstack([soft, rows[band]])
            recovering = np.concatenate([recovering, keep[band]])
            held = ~(band & self.constraints.led_out[keep])  # ``ConstraintSet.led_out_objects``: soft only
            keep, rows, rhs = keep[held], rows[held], rhs[held]
        if rhs.size and rhs.max() > 0.0:  # a moving row asks u = 0 to move (module doc)
            lb = np.maximum(problem.lb, -self.cap_box)
            problem = replace(problem, lb=lb, ub=np.maximum(np.minimum(problem.ub, self.cap_box), lb))
        return GeneralRows(problem, h, keep, rows, rhs, soft, recovering)
