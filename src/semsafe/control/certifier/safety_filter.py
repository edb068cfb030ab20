"""SafetyFilter: certify a joint-velocity command against every barrier with one QP.

    u_cert = argmin_u ||u - u_cmd||^2 + w_rot^T L_rot(q, u)
             s.t.  dh_i/dq u >= -alpha_i(h_i)         every barrier row i
                   max(-v_max, -g (q - q_min)) <= u <= min(v_max, g (q_max - q))

with ``alpha`` capped at ``h / dt`` and the joint-limit gain ``g`` at ``1 / dt`` (discrete-time
conditions, see ``discrete_margin``). Rows that cannot bind at the optimum are dropped and
the rest scaled to unit norm (``row_reduction``): the same solution from a smaller,
better-conditioned problem. After the solve, u is scaled down if needed so that its path
within a period stays within ``DiscreteMargin.delta_dt`` of straight: ``sum_j |u_j|`` within the
discrete-time speed cap, or, where no object moves, a larger u that the state's own deviation
bound allows (``certification``; scaling keeps every satisfied row satisfied; a row already
violated, h < 0, keeps recovering, possibly slower than alpha asks).

Recovery. A state that already violates a semantic barrier (h_i < 0: the held object inside a
forbidden region) is no reason to stop: the violated rows give way to soft rows that lead out by
the fastest route the hard rows allow, never through an object (``recovery``). A hard row
already violated (a sphere inside another's margin band, not yet in contact) is held at
"no deeper" (its right-hand side capped at 0) and asked, softly, to recover (a row of
``ConstraintSet.led_out_objects``, an outpaced step's moving object, only softly); so u = 0
always satisfies every hard row and the QP stays feasible. The status is ``recovering`` and names the
rows; a warning is logged on the first such step.

A step is orchestration: validate the input (``input_check``) -> the common step's one compiled
call (kinematics, rows, reduction, solve, check: ``filter_problem``, ``compiled_step``), or the
general path's rows (``FilterProblem.general``) and solve -> the referee where the compiled
solver found no optimum (``qp.qp_solvers``) -> the certified result (``certification``), with
what carries over between steps in ``loop_state`` and the recovery's own memory.

Safety rules of the loop: ``step`` never raises and never returns NaN. Non-finite or
wrong-shaped input, a non-finite barrier, an infeasible QP or a solver failure all give
``u = 0`` (a stop: every static barrier's derivative is then zero) and a status saying why;
the first step of a stop is logged as a warning.
``certify`` is the API-boundary twin that raises ``InvalidInputError`` on bad input.
"""

from __future__ import annotations

import functools
import math
import time

import numpy as np

from semsafe.control.barriers.constraint_set import ConstraintSet
from semsafe.control.barriers.discrete_margin import DiscreteMargin
from semsafe.control.barriers.moving_envelope import MovingEnvelopeBarriers
from semsafe.control.certifier.certification import ACTIVE_TOL, Certification
from semsafe.control.certifier.compiled_step import SolverSettings
from semsafe.control.certifier.filter_problem import FilterProblem, RowFailure
from semsafe.control.certifier.filter_result import FilterResult, FilterStatus
from semsafe.control.certifier.input_check import checked_vector
from semsafe.control.certifier.loop_state import LoopState
from semsafe.control.certifier.qp_setup import CostSettings
from semsafe.control.certifier.recovery import Recovery, soft_problem
from semsafe.control.certifier.rotation_cost import RotationCost
from semsafe.control.qp.active_set_qp import OPTIMAL
from semsafe.control.qp.qp_problem import QPProblem
from semsafe.control.qp.qp_solvers import QP_MAX_ITER, QP_TOL, check_solver, make_backend, solve_with
from semsafe.control.qp.solution_check import check_solution
from semsafe.exceptions import InvalidInputError
from semsafe.robots.kinematics import Kinematics

__all__ = ["FilterResult", "FilterStatus", "SafetyFilter"]

ACTIVE_SET_MAX_ROWS = 400
"""With the ``active-set`` backend, a reduced QP of more rows goes to daqp: the compiled solver
scans every row at each of its iterations and is slower there (measured: 8 against 21 us at 80
rows, 114 against 59 us at 850 rows; ``semsafe bench --objects N``)."""
COMMAND_SCALE_CAP = 100.0
"""A command larger than this many times the speed limit (max |u_j| > cap * max v_j) is scaled
down to it, its direction kept, before the QP: no joint can follow it anyway, and the QP's
tolerances break down for commands near 1e15 (u = 0 feasible, yet reported infeasible)."""


class SafetyFilter:
    """The semantic CBF safety filter of the paper, at a fixed control rate.

    Args:
        kinematics: Arm kinematics including the held object's spheres.
        constraints: Barrier rows (built with the same ``margin``).
        rate_hz: Control rate [Hz] (45 in the paper; up to 1 kHz).
        margin: Discrete-time margins; must be the ones the envelopes were grown by.
        rotation: Soft rotation cost, or None for free rotation.
        max_joint_speed: Optional cap [rad/s] tighter than the robot's velocity limits.
        joint_limit_gain: Gain g [1/s] of the joint position barriers (capped at 1/dt).
        solver: QP backend name (``active-set``, ``daqp``, ``quadprog``, ``proxsuite``); with
            ``active-set`` the step asks daqp for problems over ``ACTIVE_SET_MAX_ROWS`` rows and
            whenever the compiled solver finds no optimum (a stop rests on daqp's verdict).
        max_period: The longest time [s] a certified command may be held, when the loop can
            overrun its period (default 1 / rate_hz). The discrete-time conditions (alpha
            capped at h / dt, the joint-limit gain, the speed cap) are taken for dt =
            max_period, so every period up to it keeps the guarantee: the cost is a slower arm.
    """

    def __init__(
        self,
        kinematics: Kinematics,
        constraints: ConstraintSet,
        rate_hz: float = 45.0,
        margin: DiscreteMargin | None = None,
        rotation: RotationCost | None = None,
        max_joint_speed: float | None = None,
        joint_limit_gain: float = 4.0,
        solver: str = "active-set",
        max_period: float | None = None,
    ) -> None:
        if not (np.isfinite(rate_hz) and 1.0 <= rate_hz <= 10_000.0):
            raise InvalidInputError(f"rate_hz must lie in [1, 10000], got {rate_hz}")
        if max_period is not None and not (np.isfinite(max_period) and 1.0 / rate_hz <= max_period <= 1.0):
            raise InvalidInputError(f"max_period must lie in [1 / rate_hz, 1] s, got {max_period}")
        if not (np.isfinite(joint_limit_gain) and joint_limit_gain > 0):
            raise InvalidInputError(f"joint_limit_gain must be positive, got {joint_limit_gain}")
        if max_joint_speed is not None and not (np.isfinite(max_joint_speed) and max_joint_speed > 0):
            raise InvalidInputError(f"max_joint_speed must be positive, got {max_joint_speed}")
        check_solver(solver)
        spec = kinematics.spec
        self.kinematics = kinematics
        self.constraints = constraints
        self.dt = max_period or 1.0 / rate_hz
        """The period [s] the discrete-time conditions hold for (``max_period``)."""
        self.margin = margin or DiscreteMargin()
        self.rotation = rotation
        self.solver = solver
        self.v_limit = (
            spec.v_max.copy() if max_joint_speed is None else np.minimum(spec.v_max, max_joint_speed)
        )
        self.q_lo = spec.q_min + self.margin.joint_margin
        self.q_hi = spec.q_max - self.margin.joint_margin
        self.joint_gain = min(joint_limit_gain, 1.0 / self.dt)
        self.speed_cap = self.margin.l1_speed_cap(self.dt, spec.reach)
        self.loop = LoopState()
        """What carries over between steps (``loop_state``)."""
        w1, w2 = rotation.w_rot if rotation is not None else (0.0, 0.0)
        horizon = rotation.horizon if rotation is not None else 1.0
        cap = COMMAND_SCALE_CAP * float(self.v_limit.max())
        self._cost = CostSettings(
            cap, self.v_limit, self.q_lo, self.q_hi, self.joint_gain, rotation is not None, w1, w2, horizon
        )
        max_rows = ACTIVE_SET_MAX_ROWS if solver == "active-set" else -1  # -1: never solved there
        self._settings = SolverSettings(QP_TOL, QP_MAX_ITER, ACTIVE_TOL, max_rows)
        self.swap(constraints)
        self.warm_up()

    def swap(self, constraints: ConstraintSet) -> None:
        """Certify against ``constraints`` from the next step on (built with the same margin and
        kinematics): a live map's update, swapped between two steps, never within one. A
        recovery in progress goes on (``Recovery.resume``); the loop state (R_des, logging)
        carries over. With the same kinds as before (``build_constraints(moving_kind=True)``)
        nothing compiles."""
        n = self.kinematics.dof
        self.constraints = constraints
        self.barrier_names = tuple(b.name for b in constraints.barriers)
        previous = getattr(self, "recovery", None)
        self.recovery = Recovery(constraints, self.kinematics, self.dt, self.margin.cartesian)
        """Leads out of violated regions (``recovery``); one in progress goes on (``resume``)."""
        if previous is not None:
            self.recovery.resume(previous)
        self.problem = FilterProblem(
            self.kinematics, constraints, self.dt, self._cost, self.recovery, self._settings, self.speed_cap
        )
        """Builds the QP at a state (``filter_problem``)."""
        self.backend = make_backend(self.solver, n, len(constraints))
        moves = any(len(kind) for _, kind in constraints.kind(MovingEnvelopeBarriers))
        self.certification = Certification(
            self.barrier_names, self.kinematics, self.speed_cap, self.loop, self.margin, self.dt, not moves
        )

    @property
    def R_des(self) -> np.ndarray | None:
        """The latched TCP orientation (3, 3) the rotation cost holds, or None."""
        return self.loop.R_des

    @R_des.setter
    def R_des(self, value: np.ndarray | None) -> None:
        self.loop.R_des = None if value is None else np.ascontiguousarray(value, dtype=float).reshape(3, 3)

    def latch_orientation(self, q: np.ndarray) -> None:
        """Store the TCP orientation at q as R_des (call when the object is picked up)."""
        self.R_des = self.kinematics.compute(self._checked(q, "q")).R_tcp.copy()

    # ------------------------------------------------------------------ entry points
    def certify(self, q: np.ndarray, u_cmd: np.ndarray) -> FilterResult:
        """Certify ``u_cmd`` (n,) [rad/s] at ``q`` (n,) [rad]; raises on bad input."""
        return self._certify(self._checked(q, "q"), self._checked(u_cmd, "u_cmd"), time.perf_counter())

    def step(self, q: np.ndarray, u_cmd: np.ndarray) -> FilterResult:
        """Loop entry: like ``certify`` but never raises; bad input gives a stop."""
        t0 = time.perf_counter()
        try:
            q_arr, u_arr = self._checked(q, "q"), self._checked(u_cmd, "u_cmd")
        except InvalidInputError as exc:
            return self.certification.stop(FilterStatus.STOP_INVALID_INPUT, np.zeros(0), t0, str(exc))
        try:
            return self._certify(q_arr, u_arr, t0)
        except (FloatingPointError, np.linalg.LinAlgError, ValueError) as exc:
            return self.certification.stop(FilterStatus.STOP_SOLVER_FAILED, np.zeros(0), t0, repr(exc))

    def build_problem(self, q: np.ndarray, u_cmd: np.ndarray) -> tuple[QPProblem, np.ndarray, tuple | None]:
        """The QP at (q, u_cmd) with every row, the barrier values h (m,) and the ellipsoid
        (c, L^-1, r) that holds the optimum when u = 0 is feasible, or None."""
        state = self.kinematics.compute(q)
        return self.problem.full(state, self.problem.setup(state, u_cmd, self._latched(state)))

    def warm_up(self, q: np.ndarray | None = None) -> None:
        """Compile (or load from the disk cache) every kernel of the step now, so no step
        compiles: the compiled step and the general path at ``q`` (default: mid-range) and the
        recovery's route. Forgets what it ran (R_des included); the constructor calls it."""
        spec, zero = self.kinematics.spec, np.zeros(self.kinematics.dof)
        q = 0.5 * (spec.q_min + spec.q_max) if q is None else self._checked(q, "q")
        R_des = self.R_des
        state = self.kinematics.compute(q)
        self.problem.compiled(q, zero, state.R_tcp)
        self.problem.general(state, self.problem.setup(state, zero, state.R_tcp))
        check_solution(
            zero, np.zeros((0, zero.size)), np.zeros(0), zero, zero, np.zeros(0, np.int64), ACTIVE_TOL
        )
        self.recovery.route.warm_up()
        self.recovery.reset()
        self.R_des = R_des
        self.loop.forget_steps()

    # ------------------------------------------------------------------ the step
    def _checked(self, x: np.ndarray, name: str) -> np.ndarray:
        return checked_vector(x, self.kinematics.dof, name)

    def _latched(self, state) -> np.ndarray | None:
        """R_des, latched at ``state`` first if the rotation cost needs it and it is unset."""
        if self.rotation is not None and self.R_des is None:
            self.R_des = state.R_tcp.copy()
        return self.R_des

    def _certify(self, q: np.ndarray, u_cmd: np.ndarray, t0: float) -> FilterResult:
        if self.rotation is not None and self.R_des is None:
            return self._general_step(q, u_cmd, t0)
        k, skipped, status, u, *check = self.problem.compiled(q, u_cmd, self.R_des)
        if k < 0:
            return self._general_step(q, u_cmd, t0)
        return self._common_step(q, k, skipped, status, u, check, t0)

    def _common_step(self, q, k: int, skipped: int, status: int, u, check, t0: float) -> FilterResult:
        """A step that violates nothing: the compiled call's solution u (``compiled_step``: k
        rows, ``skipped`` left NaN, the solver status and the solution's check), or the
        backend's where the compiled solver did not find the optimum."""
        problem = self.problem
        h = problem.row_buffers.h.copy()
        self.recovery.reset()
        fill_h = functools.partial(self._values_at, q) if skipped else None
        solve_time, detail = math.nan, "optimal"
        if status != OPTIMAL:  # not solved, infeasible or the iteration limit
            H, f, lb, ub = problem.cost_buffers
            keep, rows, rhs = (
                problem.row_buffers.keep[:k],
                problem.row_buffers.rows[:k],
                problem.row_buffers.rhs[:k],
            )
            if self.solver == "active-set":  # the referee decides
                sol = self.backend.settle(u, status, math.nan, H, f, rows, rhs, lb, ub)
            else:
                sol = solve_with(self.backend, self.solver, QPProblem(H, f, rows, rhs, lb, ub))
            if not sol.success or sol.x is None:
                return self.certification.failed(sol, h, t0, fill_h)
            u, solve_time, detail = sol.x[: q.size], sol.solve_time, sol.status
            check = check_solution(u, rows, rhs, lb, ub, keep, ACTIVE_TOL)
        return self.certification.solved(q, u, check, k, h, None, t0, solve_time, detail, fill_h)

    def _general_step(self, q: np.ndarray, u_cmd: np.ndarray, t0: float) -> FilterResult:
        """A step the compiled call handed over: every row, recovery and the band rule
        (``FilterProblem.general``), the QP of the filter's backend."""
        state = self.kinematics.compute(q)
        setup = self.problem.setup(state, u_cmd, self._latched(state))
        rows = self.problem.general(state, setup)
        if isinstance(rows, RowFailure):
            return self.certification.stop(rows.status, rows.h, t0, rows.detail)
        sol = solve_with(
            self.backend, self.solver, soft_problem(rows.problem, rows.rows, rows.rhs, rows.soft)
        )
        if not sol.success or sol.x is None:
            return self.certification.failed(sol, rows.h, t0)
        u = sol.x[: q.size]
        check = check_solution(u, rows.rows, rows.rhs, setup.lb, setup.ub, rows.keep, ACTIVE_TOL)
        return self.certification.solved(
            q, u, check, rows.keep.size, rows.h, rows.recovering, t0, sol.solve_time, sol.status
        )

    def _values_at(self, q: np.ndarray) -> np.ndarray:
        """Every row's value h (m,) at q (n,) [rad] (``FilterResult.fill_h``)."""
        return self.constraints.evaluate(self.kinematics.compute(q))[0]
