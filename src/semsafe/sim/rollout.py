"""One closed-loop episode: operator -> differential IK -> filter -> MuJoCo -> ground truth.

The filter runs every ``n`` physics steps, the largest whole number of 1 ms steps within
``1 / rate_hz`` (22 ms at 45 Hz), and its command is held in between; ground truth is checked
at *every physics step*, so violations between filter samples count.

A moving scene's objects (mocap bodies) are placed where they are before every physics step,
and ground truth is checked against them there. With a ``LiveFilter`` and a map source
(``sim.map_updates``) the world is captured every ``period`` of simulated time at the first
filter step at or after it; the map reaches the filter after the source's latency (a truth
map's declared ``map_updates.TRUTH_LATENCY``, a tracker's measured compute time), and the rows'
build (``LiveFilter.update``, wall clock) is added to the latency reported.

An episode is frozen when the filter stops (u = 0) on more than ``FROZEN_AFTER`` s of
consecutive filter steps while the operator commands motion: a robot held still for good, not
a stop it gets out of.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field

import mujoco
import numpy as np

from semsafe.control.certifier.live_filter import LiveFilter
from semsafe.control.certifier.safety_filter import FilterStatus, SafetyFilter
from semsafe.control.runtime.diff_ik import DifferentialIK
from semsafe.sim.ground_truth import VIOLATION_KINDS, GroundTruth
from semsafe.sim.map_updates import MapUpdates
from semsafe.sim.mujoco_scene import build_model, place_objects, sphere_geom_ids
from semsafe.sim.scene_setup import SceneSetup

Operator = Callable[[float, np.ndarray, np.ndarray], np.ndarray]
FROZEN_AFTER = 1.0
"""[s] Consecutive stopped filter steps, the operator commanding motion, that freeze an episode."""
COMMANDED = 1e-6
"""[rad/s] A joint velocity command larger than this (any joint) is commanded motion."""


@dataclass
class EpisodeResult:
    """Counts of one episode (steps are physics steps).

    Attributes:
        steps: Physics steps simulated.
        violating_steps: Steps where any constraint was violated.
        per_kind: Violating steps per kind (``VIOLATION_KINDS``).
        stops: Filter steps answered with the stop fallback.
        stops_by_reason: Those steps per status ("stop: infeasible", ...).
        frozen: Whether the episode froze (module doc).
        scene_errors: The filter's reports on its map (``FixedOverlap.message``): rows no
            joint can satisfy, left out.
        filter_steps: Filter steps taken.
        step_times: Filter step times [s].
        tcp_speed_mean: Mean TCP speed [m/s] (how much the filter let the operator move).
        angular_speed: TCP angular speed per filter step [rad/s].
        recovering_steps: Filter steps answered ``recovering`` (the filter found its own
            envelope entered: at a safe start, a sign the guarantee's assumptions broke).
        start_unsafe: Whether the start configuration already violated a constraint.
        recovery_s: For an unsafe start, the time [s] to the first physics step with no
            violation (None: the start was safe, or no such step came).
        wall_s: Wall time of the episode [s] (physics, operator, filter and scoring).
        update_latencies: Each live map update's latency [s] (capture -> rows in the filter).
        stale_steps: Filter steps answered ``stale map``.
        outpaced_steps: Filter steps answered ``outpaced``.
        tracking: A tracked live map's figures (``TrackingScore.as_json``; None otherwise).
    """

    steps: int
    violating_steps: int
    per_kind: dict[str, int]
    stops: int
    filter_steps: int
    step_times: list[float] = field(default_factory=list)
    tcp_speed_mean: float = 0.0
    angular_speed: list[float] = field(default_factory=list)
    start_unsafe: bool = False
    recovery_s: float | None = None
    recovering_steps: int = 0
    wall_s: float = 0.0
    update_latencies: list[float] = field(default_factory=list)
    stale_steps: int = 0
    outpaced_steps: int = 0
    tracking: dict | None = None
    stops_by_reason: dict[str, int] = field(default_factory=dict)
    frozen: bool = False
    scene_errors: tuple[str, ...] = ()

    @property
    def violation_rate(self) -> float:
        """Fraction of physics steps with a violation."""
        return self.violating_steps / max(self.steps, 1)


class Simulation:
    """A scene's MuJoCo model and ground truth, reused across episodes."""

    def __init__(self, setup: SceneSetup, physics_hz: float = 1000.0) -> None:
        self.setup = setup
        self.model = build_model(setup.scene, setup.kinematics, physics_hz)
        self.data = mujoco.MjData(self.model)
        self.truth: GroundTruth = setup.ground_truth()
        self.sphere_ids = sphere_geom_ids(self.model, setup.kinematics)
        kin = setup.kinematics
        self.qadr = np.array([self.model.joint(j).qposadr[0] for j in kin.spec.joints])
        self.dadr = np.array([self.model.joint(j).dofadr[0] for j in kin.spec.joints])
        self.ik = DifferentialIK(q_posture=setup.start_q)

    def steps_per_command(self, rate_hz: float) -> int:
        """Physics steps each command is held for: the most that fit in 1 / ``rate_hz``."""
        return max(1, int(np.floor(1.0 / (rate_hz * self.model.opt.timestep) + 1e-9)))

    def run(
        self,
        operator: Operator,
        filt: SafetyFilter | LiveFilter | None,
        rate_hz: float,
        duration: float,
        record: list[tuple[np.ndarray, np.ndarray]] | None = None,
        max_period: float | None = None,
        seed: int = 0,
        updates: MapUpdates | None = None,
    ) -> EpisodeResult:
        """Run one episode from the scene's start configuration.

        ``record``, if given, receives the (q, u_cmd) pair of every filter step. With
        ``max_period`` [s] the loop jitters: each command is held for a number of physics steps
        drawn uniformly (``seed``) from the nominal period's up to ``max_period``'s.
        ``updates`` (with a ``LiveFilter``): the live map's source (module doc).
        """
        started = time.perf_counter()
        m, d, kin = self.model, self.data, self.setup.kinematics
        scene = self.setup.scene
        dynamic = scene.dynamic
        live = isinstance(filt, LiveFilter)
        if updates is not None and not live:
            raise ValueError("map updates need a LiveFilter")
        mujoco.mj_resetData(m, d)
        d.qpos[self.qadr] = self.setup.start_q
        if dynamic:
            place_objects(m, d, scene, 0.0)
        mujoco.mj_forward(m, d)
        if filt is not None:
            filt.latch_orientation(self.setup.start_q)
        # Hold each command for the whole number of physics steps that fits in 1 / rate_hz, so
        # the realised period never exceeds the filter's dt (its discrete-time margin).
        n_sub = self.steps_per_command(rate_hz)
        n_max = n_sub if max_period is None else max(n_sub, int(np.floor(max_period / m.opt.timestep + 1e-9)))
        rng = np.random.default_rng(seed)
        total = round(duration / m.opt.timestep)
        s = len(self.sphere_ids)
        buf_p = np.empty((n_max, s, 3))
        buf_q = np.empty((n_max, kin.dof))
        buf_qd = np.empty((n_max, kin.dof))
        buf_t = np.empty(n_max)
        per_kind = np.zeros(4, dtype=int)
        violating = stops = recovering = stale = outpaced = 0
        reasons: Counter[str] = Counter()
        stopped_for = 0.0  # [s] of consecutive stopped steps with motion commanded
        frozen = False
        in_flight: list[tuple[float, object, float]] = []  # (arrival, map, captured at)
        latencies: list[float] = []
        next_capture = 0.0 if updates is None else updates.period
        times: list[float] = []
        ang: list[float] = []
        speed_sum = 0.0
        dof_q = d.qpos[self.qadr].copy()
        start_flags = self.truth.check(
            d.geom_xpos[self.sphere_ids][None], dof_q[None], np.zeros((1, kin.dof)), np.zeros(1)
        )
        start_unsafe = bool(start_flags.any())
        recovery_s = None
        done = n_filter = 0
        while done < total:
            hold = n_sub if n_max == n_sub else int(rng.integers(n_sub, n_max + 1))
            n_filter += 1
            now = done * m.opt.timestep
            if updates is not None:
                if now >= next_capture:
                    safety_map, compute = updates.capture(self, now)
                    in_flight.append((now + compute, safety_map, now))
                    next_capture += updates.period * np.ceil((now - next_capture) / updates.period + 1e-9)
                arrived = [u for u in in_flight if u[0] <= now]
                in_flight = [u for u in in_flight if u[0] > now]
                for _, safety_map, captured in arrived:
                    built = time.perf_counter()
                    filt.update(safety_map, captured, now)
                    latencies.append(now - captured + time.perf_counter() - built)
            q = d.qpos[self.qadr].copy()
            state = kin.compute(q)
            twist = operator(done * m.opt.timestep, state.p_tcp, state.R_tcp)
            u_cmd = self.ik(state.J_tcp, twist, q)
            if record is not None:
                record.append((q, u_cmd))
            if filt is None:
                u = u_cmd
            else:
                res = filt.step(q, u_cmd, now) if live else filt.step(q, u_cmd)
                u = res.u_cert
                stops += res.status.stopped
                if res.status.stopped:
                    reasons[res.status.value] += 1
                    if np.abs(u_cmd).max() > COMMANDED:
                        stopped_for += hold * m.opt.timestep
                        frozen |= stopped_for > FROZEN_AFTER
                else:
                    stopped_for = 0.0
                recovering += res.status is FilterStatus.RECOVERING
                stale += res.status is FilterStatus.STALE_MAP
                outpaced += res.status is FilterStatus.OUTPACED
                times.append(res.step_time)
            ang.append(float(np.linalg.norm(state.J_tcp[3:] @ u)))
            speed_sum += float(np.linalg.norm(state.J_tcp[:3] @ u))
            d.ctrl[:] = u
            for i in range(hold):
                buf_t[i] = (done + i + 1) * m.opt.timestep
                if dynamic:
                    place_objects(m, d, scene, buf_t[i])
                mujoco.mj_step(m, d)
                buf_p[i] = d.geom_xpos[self.sphere_ids]
                buf_q[i] = d.qpos[self.qadr]
                buf_qd[i] = d.qvel[self.dadr]
            flags = self.truth.check(buf_p[:hold], buf_q[:hold], buf_qd[:hold], buf_t[:hold])
            if start_unsafe and recovery_s is None:
                clear = np.flatnonzero(~flags.any(axis=1))
                if clear.size:
                    recovery_s = (done + int(clear[0]) + 1) * m.opt.timestep
            per_kind += flags.sum(axis=0)
            violating += int(flags.any(axis=1).sum())
            done += hold
        return EpisodeResult(
            steps=done,
            violating_steps=violating,
            per_kind=dict(zip(VIOLATION_KINDS, per_kind.tolist(), strict=True)),
            stops=stops,
            filter_steps=n_filter,
            step_times=times,
            tcp_speed_mean=speed_sum / max(n_filter, 1),
            angular_speed=ang,
            start_unsafe=start_unsafe,
            recovery_s=recovery_s,
            recovering_steps=recovering,
            wall_s=time.perf_counter() - started,
            update_latencies=latencies,
            stale_steps=stale,
            outpaced_steps=outpaced,
            stops_by_reason=dict(reasons),
            frozen=frozen,
            scene_errors=() if filt is None else tuple(o.message() for o in filt.constraints.fixed_overlaps),
        )
