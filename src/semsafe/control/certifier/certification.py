"""Certification: what turns a step's QP answer into its ``FilterResult``.

A solution u is checked against the rows and bounds it was solved with (``qp.solution_check``):
one that is not finite or violates them by more than ``FEASIBILITY_TOL`` is a stop. Otherwise u
is scaled down when ||u||_1 exceeds the discrete-time speed cap and, where nothing moves
(``own_cap``), the state's own bound on its path's deviation does not allow it either
(``barriers.discrete_margin``: each keeps the path within ``delta_dt`` of straight; scaling
keeps every satisfied row satisfied). Its status says whether it recovers (and from which
regions and rows), and its active constraints are named on first read. A stop is u = 0 with a
status saying why.
"""

from __future__ import annotations

import functools
import time

import numpy as np

from semsafe.control.barriers.discrete_margin import DiscreteMargin
from semsafe.control.certifier.filter_result import FilterResult, FilterStatus
from semsafe.control.certifier.loop_state import LoopState
from semsafe.control.qp.qp_solution import QPSolution
from semsafe.control.qp.solution_check import SolutionCheck
from semsafe.robots.kinematics import Kinematics

FEASIBILITY_TOL = 1e-6
"""Largest violation [unit rows: rad/s] of its rows a solution may have and be sent."""
ACTIVE_TOL = 1e-7
"""Slack below which a row or a joint limit counts as active at the solution."""


class Certification:
    """Results of one filter (module doc).

    Args:
        barrier_names: Every row's name (m,).
        kinematics: The arm with the held object's spheres (the joints' names, the deviation bound).
        speed_cap: The cap on ||u||_1 [rad/s].
        loop: The filter's loop state (logging of stops and recoveries).
        margin, dt: The deviation budget and the period [s] it holds for.
        own_cap: Whether the state's own bound may raise the cap: only where nothing moves. A
            way out of a moving object's grown envelope knows only the envelope, not where in
            it the object's true region is, and the faster it goes the deeper one period may
            take it in (random_moving_70013, episode 70001: 5 violating ms at up to 8.3 rad/s,
            0 at the L1 cap).
    """

    def __init__(
        self,
        barrier_names: tuple[str, ...],
        kinematics: Kinematics,
        speed_cap: float,
        loop: LoopState,
        margin: DiscreteMargin,
        dt: float,
        own_cap: bool = True,
    ):
        self.barrier_names = barrier_names
        self.kinematics = kinematics
        self.speed_cap = speed_cap
        self.loop = loop
        self.margin, self.dt = margin, dt
        self.own_cap = own_cap
        joints = tuple(kinematics.spec.joints)
        self._n = len(joints)
        self._limit_names = tuple([f"limit/{j}/{side}" for j in joints] for side in ("lower", "upper"))

    def stop(self, status: FilterStatus, h: np.ndarray, t0: float, detail: str, fill_h=None) -> FilterResult:
        """u = 0 and the status, the step started at t0 (``time.perf_counter``)."""
        self.loop.stopped(status.value, detail)
        elapsed = time.perf_counter() - t0
        return FilterResult(np.zeros(self._n), status, (), h, 0, False, 0.0, elapsed, detail, fill_h)

    def failed(self, solution: QPSolution, h: np.ndarray, t0: float, fill_h=None) -> FilterResult:
        """The stop of a solve that found no solution: infeasible by the backend's own verdict,
        else a solver failure."""
        infeasible = solution.infeasible
        status = FilterStatus.STOP_INFEASIBLE if infeasible else FilterStatus.STOP_SOLVER_FAILED
        return self.stop(status, h, t0, solution.status, fill_h)

    def solved(
        self,
        q: np.ndarray,
        u: np.ndarray,
        check: SolutionCheck | list,
        n_rows: int,
        h: np.ndarray,
        recovering: np.ndarray | None,
        t0: float,
        solve_time: float,
        detail: str,
        fill_h=None,
    ) -> FilterResult:
        """The result of u (n,) [rad/s] at q (n,) [rad] solved with ``n_rows`` rows, checked (``check``: a
        ``SolutionCheck`` or its six fields in order), with the recovering rows (indices, or
        None) named (module doc)."""
        worst, finite, on_rows, on_lower, on_upper, l1 = check
        if not (finite and worst > -FEASIBILITY_TOL):
            return self.stop(FilterStatus.STOP_SOLVER_FAILED, h, t0, "solution violates the rows", fill_h)
        scaled = l1 > self.speed_cap and (scale := self.speed_scale(q, u, l1)) < 1.0
        if scaled:
            u = u * scale
        status, regions = FilterStatus.OK, None
        if recovering is not None and recovering.size:
            status = FilterStatus.RECOVERING
            names = (self.barrier_names[i] for i in recovering)
            violated = sorted({n.rsplit("/", 2)[0] if n.startswith("semantic/") else n for n in names})
            regions = "recovering from " + ", ".join(violated)
            detail = regions
        self.loop.moved(regions)
        active = functools.partial(self.active_names, on_rows, on_lower, on_upper)
        elapsed = time.perf_counter() - t0
        return FilterResult(
            u, status, (), h, int(n_rows), scaled, solve_time, elapsed, detail, fill_h, active
        )

    def speed_scale(self, q: np.ndarray, u: np.ndarray, l1: float) -> float:
        """The factor in (0, 1] [-] that keeps u's (n,) [rad/s] path at q (n,) [rad] within
        ``delta_dt`` of straight: the L1 cap's, or where nothing moves (``own_cap``) the state's
        own bound's where larger (module doc)."""
        upstream = self.kinematics.hinge_chain_upstream
        by_cap = self.speed_cap / l1
        if upstream is None or not self.own_cap:
            return by_cap
        state = self.kinematics.compute(q)
        deviation = self.margin.path_deviation(state.p_spheres, state.p_joints, upstream, u, self.dt)
        by_state = np.sqrt(self.margin.delta_dt / deviation) if deviation > 0.0 else 1.0
        return float(min(1.0, max(by_cap, by_state)))

    def active_names(self, on_rows, on_lower, on_upper) -> tuple[str, ...]:
        """Names of the active barrier rows (indices) and joint limits (joint indices)."""
        names, (lower, upper) = self.barrier_names, self._limit_names
        active = [names[i] for i in on_rows.tolist()]
        return tuple(active + [lower[j] for j in on_lower.tolist()] + [upper[j] for j in on_upper.tolist()])
