"""SafetyFilter: certify a joint-velocity command against every barrier with one QP.

    u_cert = argmin_u ||u - u_cmd||^2 + w_rot^T L_rot(q, u)
             s.t.  dh_i/dq u >= -alpha_i(h_i)         every barrier row i
                   max(-v_max, -g (q - q_min)) <= u <= min(v_max, g (q_max - q))

with ``alpha`` capped at ``h / dt`` and the joint-limit gain ``g`` at ``1 / dt`` (discrete-time
conditions, see ``discrete_margin``). Rows that cannot bind at the optimum are dropped and
the rest scaled to unit norm (``row_reduction``): the same solution from a smaller,
better-conditioned problem. After the solve, u is scaled down if needed so that
``sum_j |u_j|`` respects the discrete-time speed cap (scaling keeps every satisfied row
satisfied; a row already violated, h < 0, keeps recovering, possibly slower than alpha asks).

Recovery. A state that already violates a semantic barrier (h_i < 0: the held object inside a
forbidden region) is no reason to stop: the violated rows give way to soft rows that lead out by
the fastest route the hard rows allow, never through an object (``recovery``). A hard row
already violated (a sphere inside another's margin band, not yet in contact) is held at
"no deeper" (its right-hand side capped at 0) and asked, softly, to recover; so u = 0 always
satisfies every hard row and the QP stays feasible. The status is ``recovering`` and names the
rows; a warning is logged on the first such step.

Safety rules of the loop: ``step`` never raises and never returns NaN. Non-finite or
wrong-shaped input, a non-finite barrier, an infeasible QP or a solver failure all give
``u = 0`` (a stop: every static barrier's derivative is then zero) and a status saying why;
the first step of a stop is logged as a warning.
``certify`` is the API-boundary twin that raises ``InvalidInputError`` on bad input.
"""

from __future__ import annotations

import functools
import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from semsafe.control.active_set_qp import OPTIMAL
from semsafe.control.compiled_step import certified_step
from semsafe.control.constraint_set import ConstraintSet
from semsafe.control.discrete_margin import DiscreteMargin
from semsafe.control.fused_rows import NEEDS_GENERAL_PATH, FusedRows
from semsafe.control.qp_problem import QPProblem
from semsafe.control.qp_setup import QPSetup, cost_and_bounds
from semsafe.control.qp_solvers import (
    QP_MAX_ITER,
    QP_TOL,
    DaqpCall,
    check_solver,
    solve_qp,
)
from semsafe.control.recovery import Recovery, soft_problem
from semsafe.control.rotation_cost import RotationCost
from semsafe.control.row_reduction import (
    reduce_rows,
    rhs_of,
)
from semsafe.control.solution_check import check_solution
from semsafe.exceptions import InvalidInputError
from semsafe.robots.kinematics import Kinematics, KinematicsState

log = logging.getLogger(__name__)
FEASIBILITY_TOL = 1e-6
ACTIVE_TOL = 1e-7
ACTIVE_SET_MAX_ROWS = 400
"""With the ``active-set`` backend, a reduced QP of more rows goes to daqp: the compiled solver
scans every row at each of its iterations and is slower there (measured: 8 against 21 us at 80
rows, 114 against 59 us at 850 rows; ``semsafe bench --objects N``)."""
COMMAND_SCALE_CAP = 100.0
"""A command larger than this many times the speed limit (max |u_j| > cap * max v_j) is scaled
down to it, its direction kept, before the QP: no joint can follow it anyway, and the QP's
tolerances break down for commands near 1e15 (u = 0 feasible, yet reported infeasible)."""


class FilterStatus(StrEnum):
    """Outcome of one filter step."""

    OK = "ok"
    """QP solved; u_cert is its solution (possibly speed-scaled, see ``FilterResult.scaled``)."""
    RECOVERING = "recovering"
    """A semantic barrier is violated (h < 0), or a hard row is inside its margin band: u leads
    out as fast as the hard constraints allow (the violated rows relaxed by penalised slacks);
    ``detail`` names the regions and rows."""
    STOP_INFEASIBLE = "stop: infeasible"
    """No u satisfies every row (a barrier is already violated); u = 0."""
    STOP_SOLVER_FAILED = "stop: solver failed"
    """The backend failed or returned an infeasible point; u = 0."""
    STOP_INVALID_INPUT = "stop: invalid input"
    """q or u_cmd was non-finite or of the wrong shape; u = 0."""
    STOP_NONFINITE_BARRIER = "stop: non-finite barrier"
    """A barrier value or gradient was not finite; u = 0."""

    @property
    def stopped(self) -> bool:
        """Whether the filter answered with the stop fallback."""
        return self not in (FilterStatus.OK, FilterStatus.RECOVERING)


@dataclass
class FilterResult:
    """What one filter step returns.

    Attributes:
        u_cert: Certified joint velocity (n,) [rad/s], always finite.
        status: Outcome, see ``FilterStatus``.
        active_names: Names of the constraints active at the solution; read ``active``.
        h_values: Barrier values as the step computed them (m,), NaN for rows the broad phase
            skipped (``fused_rows``); read ``h`` for every value.
        rows: Number of rows passed to the QP after dropping redundant ones.
        scaled: Whether u was scaled down by the discrete-time speed cap.
        solve_time: QP backend time [s]; NaN when the compiled step solved the QP inside its
            one call (``compiled_step``), which is timed only as a whole (``step_time``).
        step_time: Whole step time (kinematics, barriers, QP) [s].
        detail: Backend status text or the reason of a stop.
        fill_h: Computes every row's value at the step's state (set when ``h_values`` has
            gaps; run on the first read of ``h``, outside the step's time).
        fill_active: Names the active constraints (set by a step that left ``active_names``
            empty; run on the first read of ``active``, outside the step's time).
    """

    u_cert: np.ndarray
    status: FilterStatus
    active_names: tuple[str, ...]
    h_values: np.ndarray
    rows: int
    scaled: bool
    solve_time: float
    step_time: float
    detail: str = ""
    fill_h: Callable[[], np.ndarray] | None = field(default=None, repr=False)
    fill_active: Callable[[], tuple[str, ...]] | None = field(default=None, repr=False)

    @property
    def h(self) -> np.ndarray:
        """Value of every barrier row (m,), aligned with ``SafetyFilter.barrier_names``."""
        if self.fill_h is not None:
            self.h_values, self.fill_h = self.fill_h(), None
        return self.h_values

    @property
    def active(self) -> tuple[str, ...]:
        """Names of the rows and joint limits active at the solution (named on first read)."""
        if self.fill_active is not None:
            self.active_names, self.fill_active = self.fill_active(), None
        return self.active_names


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
        check_solver(solver)
        self.kinematics = kinematics
        self.constraints = constraints
        self.dt = max_period or 1.0 / rate_hz
        """The period [s] the discrete-time conditions hold for (``max_period``)."""
        self.margin = margin or DiscreteMargin()
        self.rotation = rotation
        self.solver = solver
        spec = kinematics.spec
        v = spec.v_max.copy()
        if max_joint_speed is not None:
            if not (np.isfinite(max_joint_speed) and max_joint_speed > 0):
                raise InvalidInputError(f"max_joint_speed must be positive, got {max_joint_speed}")
            v = np.minimum(v, max_joint_speed)
        self.v_limit = v
        self.q_lo = spec.q_min + self.margin.joint_margin
        self.q_hi = spec.q_max - self.margin.joint_margin
        self.joint_gain = min(joint_limit_gain, 1.0 / self.dt)
        self.speed_cap = self.margin.l1_speed_cap(self.dt, spec.reach)
        self.barrier_names = tuple(b.name for b in constraints.barriers)
        self.R_des: np.ndarray | None = None
        self._H0 = 2.0 * np.eye(kinematics.dof)
        self._semantic = np.array([b.kind == "semantic" for b in constraints.barriers], bool)
        self.recovery = Recovery(constraints, kinematics, self.dt)
        """Leads out of violated regions (``recovery``)."""
        self._was_recovering = False
        self._was_stopped = False
        self._n = kinematics.dof
        self._zero = np.zeros(kinematics.dof)
        self._no_rows = np.zeros((0, kinematics.dof))
        self._v_max, self._eye3 = float(self.v_limit.max()), np.eye(3)
        self._limit_names = tuple([f"limit/{j}/{side}" for j in spec.joints] for side in ("lower", "upper"))
        rot = self.rotation
        w1, w2 = rot.w_rot if rot is not None else (0.0, 0.0)
        horizon = rot.horizon if rot is not None else 1.0
        self._settings = (
            COMMAND_SCALE_CAP * self._v_max, self.v_limit, self.q_lo, self.q_hi, self.joint_gain,
            rot is not None, w1, w2, horizon,
        )  # fmt: skip
        """The settings of ``qp_setup.cost_and_bounds``, fixed at construction."""
        self._fused = FusedRows.of(constraints, kinematics.dof)
        """The compiled pass of steps that violate nothing (``fused_rows``), if it knows every group."""
        self._daqp = DaqpCall(kinematics.dof, len(constraints)) if solver in ("daqp", "active-set") else None
        self._row_args = self._fused.row_args(self.dt) if self._fused is not None else ()
        self._row_buffers = self._fused.buffers if self._fused is not None else ()
        n = kinematics.dof
        self._cost_buffers = (np.empty((n, n)), np.empty(n), np.empty(n), np.empty(n))
        """H, f, lb, ub of the last compiled step, for a backend that takes its QP over."""
        max_rows = ACTIVE_SET_MAX_ROWS if solver == "active-set" else -1  # -1: never solved there
        self._qp_args = (QP_TOL, QP_MAX_ITER, ACTIVE_TOL, max_rows)
        self.warm_up()

    # ------------------------------------------------------------------ orientation latch
    def latch_orientation(self, q: np.ndarray) -> None:
        """Store the TCP orientation at q as R_des (call when the object is picked up)."""
        self.R_des = self.kinematics.compute(self._checked(q, "q")).R_tcp.copy()

    # ------------------------------------------------------------------ entry points
    def certify(self, q: np.ndarray, u_cmd: np.ndarray) -> FilterResult:
        """Certify ``u_cmd`` (n,) [rad/s] at ``q`` (n,) [rad]; raises on bad input."""
        return self._certify(self._checked(q, "q"), self._checked(u_cmd, "u_cmd"))

    def step(self, q: np.ndarray, u_cmd: np.ndarray) -> FilterResult:
        """Loop entry: like ``certify`` but never raises; bad input gives a stop."""
        t0 = time.perf_counter()
        try:
            q_arr, u_arr = self._checked(q, "q"), self._checked(u_cmd, "u_cmd")
        except InvalidInputError as exc:
            return self._stop(FilterStatus.STOP_INVALID_INPUT, np.zeros(0), t0, str(exc))
        try:
            return self._certify(q_arr, u_arr)
        except (FloatingPointError, np.linalg.LinAlgError, ValueError) as exc:
            return self._stop(FilterStatus.STOP_SOLVER_FAILED, np.zeros(0), t0, repr(exc))

    def warm_up(self, q: np.ndarray | None = None) -> None:
        """Compile (or load from numba's disk cache) every kernel of the step now, so no step
        compiles: the fused pass and the general path at ``q`` (default: mid-range), the
        sideways rows and the recovery's route. Forgets what it ran (R_des included); the
        constructor calls it."""
        spec = self.kinematics.spec
        q = 0.5 * (spec.q_min + spec.q_max) if q is None else self._checked(q, "q")
        R_des = self.R_des
        state = self.kinematics.compute(q)
        self.R_des = state.R_tcp.copy()
        if self._fused is not None:
            self._certified_step(q, self._zero)
        self.R_des = R_des
        setup = self._setup(state, self._zero)
        self._general_rows(state, setup, 0.0)
        no_rows = (self._no_rows, np.zeros(0))
        check_solution(self._zero, *no_rows, setup.lb, setup.ub, np.zeros(0, np.int64), ACTIVE_TOL)
        self.constraints.warm_up()
        self.recovery.route.warm_up()
        self.recovery.reset()
        self.R_des = R_des
        self._was_recovering = self._was_stopped = False

    # ------------------------------------------------------------------ internals
    def _checked(self, x: np.ndarray, name: str) -> np.ndarray:
        """``x`` as a float array (n,); anything but finite real numbers is refused: complex,
        boolean, string, datetime or object values, masked arrays, integers beyond float."""
        n = self._n
        if type(x) is np.ndarray and x.dtype == np.float64 and x.shape == (n,):  # the loop's case
            values = x.tolist()
            # A finite sum has finite terms (cheaper than np.isfinite on n values); a sum that
            # overflowed or met a NaN or infinity is settled term by term.
            if not math.isfinite(sum(values)) and not all(map(math.isfinite, values)):
                raise InvalidInputError(f"{name} must be finite, got {values}")
            return x.copy()
        if isinstance(x, np.ma.MaskedArray):
            raise InvalidInputError(f"{name} must be a plain array of numbers, got a masked array")
        try:
            raw = np.asarray(x)
        except (TypeError, ValueError, OverflowError) as exc:
            raise InvalidInputError(f"{name} must be an array of numbers: {exc}") from exc
        if raw.dtype.kind not in "iuf":
            raise InvalidInputError(f"{name} must hold real numbers, got dtype {raw.dtype}")
        arr = raw.astype(float)
        if arr.shape != (n,):
            raise InvalidInputError(f"{name} must have shape ({n},), got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise InvalidInputError(f"{name} must be finite, got {arr.tolist()}")
        return arr

    def _stop(self, status: FilterStatus, h: np.ndarray, t0: float, detail: str, fill_h=None) -> FilterResult:
        """u = 0 and the status; the first stop after a moving step is logged (not every step
        of a stop, which at 1 kHz would flood the log)."""
        if not self._was_stopped:
            log.warning("%s: %s; sending u = 0", status.value, detail)
        self._was_stopped = True
        elapsed = time.perf_counter() - t0
        u = np.zeros(self.kinematics.dof)
        return FilterResult(u, status, (), h, 0, False, 0.0, elapsed, detail, fill_h)

    def build_problem(
        self, q: np.ndarray, u_cmd: np.ndarray
    ) -> tuple[QPProblem, np.ndarray, tuple[np.ndarray, np.ndarray, float] | None]:
        """The QP at (q, u_cmd) with every row, the barrier values h (m,) and the ellipsoid.

        The ellipsoid (c, L^-1, r) holds the optimum when u = 0 is feasible
        (``row_reduction``); it is None otherwise.
        """
        return self._problem_at(self.kinematics.compute(q), u_cmd)

    def _problem_at(
        self, state: KinematicsState, u_cmd: np.ndarray
    ) -> tuple[QPProblem, np.ndarray, tuple[np.ndarray, np.ndarray, float] | None]:
        """``build_problem`` at a computed kinematic state."""
        return self._full_problem(state, self._setup(state, u_cmd))

    def _full_problem(self, state: KinematicsState, setup: QPSetup):
        """(QP with every row, h (m,), the ellipsoid or None) for the cost and bounds."""
        cons = self.constraints
        h, dh_dq = cons.evaluate(state)
        ellipsoid = None
        if (h.size == 0 or h.min() >= 0.0) and setup.zero_in_bounds:
            ellipsoid = (setup.c, setup.L_inv, setup.r)
        b = rhs_of(h, cons.gains, cons.exponents, self.dt)
        return QPProblem(setup.H, setup.f, dh_dq, b, setup.lb, setup.ub), h, ellipsoid

    def _setup(self, state: KinematicsState, u_cmd: np.ndarray) -> QPSetup:
        """The QP's cost, bounds and optimum ellipsoid at ``state`` (``qp_setup``); latches
        R_des if unset."""
        if self.rotation is not None and self.R_des is None:
            self.R_des = state.R_tcp.copy()
        R_des, settings = self._cost_settings()
        return QPSetup(*cost_and_bounds(state.q, u_cmd, R_des, state.R_tcp, state.J_tcp[3:], settings))

    def _cost_settings(self) -> tuple[np.ndarray, tuple]:
        """(R_des, the settings of ``qp_setup.cost_and_bounds``) of this filter."""
        return (self.R_des if self.rotation is not None else self._eye3), self._settings

    def _fused_pass(self, state: KinematicsState, setup: QPSetup) -> int:
        """Rows kept by the compiled pass (in its buffers), or ``NEEDS_GENERAL_PATH`` when the
        step needs the general path (something violated, a joint outside its limits)."""
        if self._fused is None or not setup.zero_in_bounds:
            return NEEDS_GENERAL_PATH
        return self._fused.reduce(state.p_spheres, state.J_spheres, setup, self.dt)

    def _values(self, state: KinematicsState) -> np.ndarray:
        """Every row's value h (m,) at ``state``."""
        return self.constraints.evaluate(state)[0]

    def _general_rows(self, state: KinematicsState, setup: QPSetup, t0: float):
        """(problem, h, keep, rows, rhs, soft rows, recovering rows) from every row, with the
        recovery and band rules (module doc); or the stop ``FilterResult`` when a row is
        infeasible."""
        problem, h, ellipsoid = self._full_problem(state, setup)
        c, L_inv, r = ellipsoid if ellipsoid is not None else (self._zero, self._H0, 0.0)
        keep, rows, rhs, infeasible = reduce_rows(
            problem.G, problem.b, problem.lb, problem.ub, c, L_inv, r, ellipsoid is not None
        )
        if infeasible >= 0:
            name = self.barrier_names[infeasible]
            if not (np.isfinite(h[infeasible]) and np.isfinite(problem.G[infeasible]).all()):
                return self._stop(
                    FilterStatus.STOP_NONFINITE_BARRIER,
                    np.nan_to_num(h, nan=-1.0),
                    t0,
                    f"row {name} is not finite",
                )
            return self._stop(FilterStatus.STOP_INFEASIBLE, h, t0, f"row {name} has no gradient")
        recovering = keep[self._semantic[keep] & (h[keep] < 0.0)]
        soft = self._no_rows
        if recovering.size:
            keep, rows, rhs, soft = self.recovery.rows(state, keep, rows, rhs, h, recovering)
        else:
            self.recovery.reset()
        band = ~self._semantic[keep] & (h[keep] < 0.0)  # hard rows in their margin band (module doc)
        if band.any():
            rhs = np.where(band, np.minimum(rhs, 0.0), rhs)
            soft = np.vstack([soft, rows[band]])
            recovering = np.concatenate([recovering, keep[band]])
        return problem, h, keep, rows, rhs, soft, recovering

    def _certified_step(self, q: np.ndarray, u_cmd: np.ndarray) -> tuple:
        """``compiled_step.certified_step`` at q (n,) [rad] for u_cmd (n,) [rad/s]."""
        kin = self.kinematics
        kin.place(q)
        R_des, settings = self._cost_settings()
        return certified_step(
            kin.point_kinematics_args, q, u_cmd, settings, R_des, self._row_args,
            self._row_buffers, self._cost_buffers, self._qp_args,
        )  # fmt: skip

    def _values_at(self, q: np.ndarray) -> np.ndarray:
        """Every row's value h (m,) at q (n,) [rad] (``FilterResult.fill_h``)."""
        return self._values(self.kinematics.compute(q))

    def _certify(self, q: np.ndarray, u_cmd: np.ndarray) -> FilterResult:
        t0 = time.perf_counter()
        fused, rot = self._fused, self.rotation
        if fused is None or (rot is not None and self.R_des is None):
            return self._certify_general(q, u_cmd, t0)
        k, skipped, qp_status, u, *check = self._certified_step(q, u_cmd)
        if k < 0:
            return self._certify_general(q, u_cmd, t0)
        # The common step: nothing violated (``compiled_step``).
        h = fused.h.copy()
        self.recovery.reset()
        fill_h = functools.partial(self._values_at, q) if skipped else None
        solve_time, detail = math.nan, "optimal"
        if qp_status != OPTIMAL:  # not solved, infeasible or the iteration limit: the backend decides
            H, f, lb, ub = self._cost_buffers
            keep, rows, rhs = fused.keep[:k], fused.rows[:k], fused.rhs[:k]
            if self.solver in ("daqp", "active-set"):
                sol = self._daqp.solve(H, f, rows, rhs, lb, ub)
            else:
                sol = solve_qp(QPProblem(H, f, rows, rhs, lb, ub), self.solver)
            if not sol.success or sol.x is None:
                status = FilterStatus.STOP_INFEASIBLE if sol.infeasible else FilterStatus.STOP_SOLVER_FAILED
                return self._stop(status, h, t0, sol.status, fill_h)
            u, solve_time, detail = sol.x[: self._n], sol.solve_time, sol.status
            check = check_solution(u, rows, rhs, lb, ub, keep, ACTIVE_TOL)
        return self._result(u, check, k, h, None, t0, solve_time, detail, fill_h)

    def _certify_general(self, q: np.ndarray, u_cmd: np.ndarray, t0: float) -> FilterResult:
        """A step the compiled call handed over (``_general_rows``): every row, recovery and the
        band rule, the QP of the filter's backend."""
        state = self.kinematics.compute(q)
        setup = self._setup(state, u_cmd)
        general = self._general_rows(state, setup, t0)
        if isinstance(general, FilterResult):
            return general
        problem, h, keep, rows, rhs, soft, recovering = general
        sol = solve_qp(soft_problem(problem, rows, rhs, soft), self.solver)
        if not sol.success or sol.x is None:
            status = FilterStatus.STOP_INFEASIBLE if sol.infeasible else FilterStatus.STOP_SOLVER_FAILED
            return self._stop(status, h, t0, sol.status)
        u = sol.x[: self.kinematics.dof]
        check = check_solution(u, rows, rhs, setup.lb, setup.ub, keep, ACTIVE_TOL)
        return self._result(u, check, keep.size, h, recovering, t0, sol.solve_time, sol.status, None)

    def _result(self, u, check, n_rows, h, recovering, t0, solve_time, detail, fill_h) -> FilterResult:
        """The ``FilterResult`` of a solved step: u (n,) checked against its rows (``check``:
        ``check_solution``'s outputs), speed-scaled, with the recovering rows (indices) named."""
        worst, finite, on_rows, on_lower, on_upper, l1 = check
        if not (finite and worst > -FEASIBILITY_TOL):
            return self._stop(FilterStatus.STOP_SOLVER_FAILED, h, t0, "solution violates the rows", fill_h)
        scaled = l1 > self.speed_cap
        if scaled:
            u = u * (self.speed_cap / l1)
        status = FilterStatus.OK
        if recovering is not None and recovering.size:
            status = FilterStatus.RECOVERING
            names = (self.barrier_names[i] for i in recovering)
            violated = sorted({n.rsplit("/", 2)[0] if n.startswith("semantic/") else n for n in names})
            detail = "recovering from " + ", ".join(violated)
            if not self._was_recovering:
                log.warning(
                    "unsafe state: %s; leaving by the fastest route the hard constraints allow", detail
                )
        self._was_recovering = status is FilterStatus.RECOVERING
        self._was_stopped = False
        return FilterResult(
            u,
            status,
            (),
            h,
            int(n_rows),
            scaled,
            solve_time,
            time.perf_counter() - t0,
            detail,
            fill_h,
            functools.partial(self._active_names, on_rows, on_lower, on_upper),
        )

    def _active_names(self, on_rows, on_lower, on_upper) -> tuple[str, ...]:
        """Names of the active barrier rows (indices) and joint limits (joint indices)."""
        names, (lower, upper) = self.barrier_names, self._limit_names
        active = [names[i] for i in on_rows.tolist()]
        return tuple(active + [lower[j] for j in on_lower.tolist()] + [upper[j] for j in on_upper.tolist()])
