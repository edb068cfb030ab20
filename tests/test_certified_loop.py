"""The certified loop on a real-time simulated arm and on franky-sim (issue 17)."""

from __future__ import annotations

import os
import threading
import time

import numpy as np
import pytest

from semsafe.control.certifier.map_filter import FilterSettings
from semsafe.control.runtime.certified_loop import CertifiedLoop
from semsafe.control.runtime.session_log import SessionLog, load_session
from semsafe.sim.operators import careless_operator
from semsafe.sim.scene_setup import SceneSetup
from semsafe.sim.scenes import SCENE_DIR
from semsafe.sim.sim_robot import SimRobot
from semsafe.world.scene import load_scene

RATE = 45.0


@pytest.fixture(scope="module")
def setup():
    scene = load_scene(SCENE_DIR / "laptop_books_cup_of_water.yaml")
    return SceneSetup(scene, FilterSettings(max_period=1.5 / RATE))


def careless(setup, seed=0):
    op = careless_operator(setup.scene, seed)
    return lambda t, state: op(t, state.p_tcp, state.R_tcp)


def run(robot, setup, source, duration, mode="semantic"):
    filt = setup.make_filter(mode, RATE)
    names = filt.barrier_names if filt else ()
    log = SessionLog(names, RATE, mode)
    loop = CertifiedLoop(robot, setup.kinematics, filt, source, RATE, on_step=log.add)
    return loop.run(duration), log


def scored(setup, log):
    states = log.arrays()
    return setup.ground_truth().score_joint_states(setup.kinematics, states["q"], states["dq"])


def zeroed(report, prefix: str, start: float, end: float = float("inf")) -> bool:
    """Whether the loop sent zero for a reason starting with ``prefix`` between ``start`` and
    ``end`` [s]. (A loaded machine may add other zeroings: each is a missed period, and safe.)"""
    return any(start <= t <= end and reason.startswith(prefix) for t, reason in report.events)


def test_a_careless_operator_is_certified_on_the_simulated_arm(setup, tmp_path):
    with SimRobot(setup) as robot:
        report, log = run(robot, setup, careless(setup), 4.0)
    assert not report.disconnected
    # how many periods met their deadline is the machine's load (README: loop figures), not a property;
    # that the loop ran, sent certified commands and moved the arm safely is
    assert report.steps >= 10 and len(report.latencies) >= 10
    score = scored(setup, log)
    assert score["samples"] == report.steps and score["violating_steps"] == 0
    q = log.arrays()["q"]
    assert np.abs(q[-1] - q[0]).sum() > 0.5  # it moved: the filter did not just stop
    session = load_session(log.save(tmp_path / "run.npz"))
    assert session["q"].shape == (report.steps, 7) and session["h"].shape[1] == len(log.barrier_names)


def test_without_the_filter_the_same_operator_violates(setup):
    with SimRobot(setup) as robot:
        _, log = run(robot, setup, careless(setup), 4.0, mode="none")
    assert scored(setup, log)["violating_steps"] > 0  # what the filter above prevented


def stalling(source, probe, at, hold, seen):
    """The source, blocking for ``hold`` s once at ``at`` s; ``seen`` gets ``probe()`` half-way
    through the stall and at its end."""

    def stalled(t, state):
        if at <= t and not seen:
            time.sleep(hold / 2)
            seen.append(probe())
            time.sleep(hold / 2)
            seen.append(probe())
        return source(t, state)

    return stalled


class Recording(SimRobot):
    """A SimRobot that remembers the last velocity command it was sent."""

    def commanded(self):
        with self._lock:
            return self.data.ctrl.copy()


def test_the_watchdog_sends_zero_while_the_operator_stalls(setup):
    seen: list = []
    with Recording(setup) as robot:
        source = stalling(careless(setup), robot.commanded, 1.0, 0.4, seen)
        report, _ = run(robot, setup, source, 2.5)
    assert zeroed(report, "no command", 1.0, 1.0 + 0.4), report.events
    assert np.all(seen[0] == 0.0)  # during the stall the arm was commanded zero, not the last command


def test_a_simulated_arm_whose_commands_stop_coming_brakes_after_its_hold(setup):
    """As an FR3 does: a command is held for ``hold`` s after it was sent, not for ever, so a loop
    that starves (its thread not run for 0.1 s on a loaded machine, the physics thread then
    catching up at once) cannot move the arm on a command beyond what its certificate covers."""
    with SimRobot(setup, hold=0.05) as robot:
        q0 = robot.read().q
        robot.send_velocity(np.full(7, 0.3))
        sent = robot.read().stamp
        while robot.read().stamp < sent + 0.5:  # the physics' own clock, not the wall's luck
            time.sleep(0.01)
        end = robot.read()
    moved = np.abs(end.q - q0)
    assert moved.min() > 0.005 and moved.max() < 0.03  # 0.3 rad/s for 0.05 s: 0.015 rad, not 0.15
    assert np.abs(end.dq).max() < 1e-3  # at rest, with no new command


def test_a_stale_state_sends_zero(setup):
    with SimRobot(setup) as robot:
        threading.Timer(1.0, robot.pause).start()
        report, log = run(robot, setup, careless(setup), 2.0)
    assert zeroed(report, "stale state", 0.5), report.events
    assert all(np.all(r[4] == 0) for r in log.rows if r[7])


def test_franky_sim_loop_is_certified_and_stops_on_stall_and_on_a_killed_server(setup, franky_sim):
    from semsafe.robots.franky_robot import FrankyRobot

    policy = os.sched_getscheduler(0)
    robot = FrankyRobot("127.0.0.1")
    assert os.sched_getscheduler(0) == policy  # libfranka's real-time priority is not kept
    try:
        robot.move_to(setup.start_q)
        seen: list = []
        source = stalling(careless(setup), lambda: robot.read().q, 3.0, 0.6, seen)
        report, log = run(robot, setup, source, 4.5)
        assert zeroed(report, "no command", 3.0, 3.0 + 0.6), report.events
        # At rest in the stall's second half: it moves the arm far less than the last command sent
        # before the stall would (a loop that kept sending it), with a margin for a loaded
        # machine, whose slower simulated clock stretches the arm's stop into that half.
        arrays = log.arrays()
        before = np.abs(arrays["u_sent"][arrays["t"] < 3.0][-1]).max()
        moved = np.abs(seen[1] - seen[0]).max()
        assert before > 0.05 and moved < 0.15 * before * 0.3, (before, moved)
        score = scored(setup, log)
        assert score["samples"] > 0.6 * (4.5 - 0.6) * RATE and score["violating_steps"] == 0, score
        q = log.arrays()["q"]
        assert np.abs(q[-1] - q[0]).sum() > 0.3
        threading.Timer(0.5, franky_sim.kill).start()
        report, log = run(robot, setup, careless(setup, 1), 1.5)
        assert zeroed(report, "stale state", 0.3), report.events
        assert all(np.all(r[4] == 0) for r in log.rows if r[7])
    finally:
        robot.close()


def interrupting(source, at, wrapped):
    """The source, raising at ``at`` s Ctrl+C's KeyboardInterrupt, wrapped in a SystemError as
    numba's kernel loader wraps it (``wrapped``), or a SystemError of its own (not wrapped)."""

    def interrupted(t, state):
        if t >= at:
            if not wrapped:
                raise SystemError("a fault of its own")
            try:
                raise KeyboardInterrupt
            except KeyboardInterrupt as exc:
                raise SystemError("returned a result with an exception set") from exc
        return source(t, state)

    return interrupted


def test_ctrl_c_inside_a_kernel_load_ends_the_run_as_ctrl_c_and_other_faults_still_raise(setup):
    with Recording(setup) as robot:
        report, _ = run(robot, setup, interrupting(careless(setup), 0.5, True), 3.0)
        assert report.interrupted and report.duration < 3.0  # it ended there, not at its 3 s
        assert np.all(robot.commanded() == 0.0)  # the arm was left at zero velocity
        with pytest.raises(SystemError, match="a fault of its own"):
            run(robot, setup, interrupting(careless(setup), 0.5, False), 3.0)
