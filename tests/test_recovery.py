"""Unsafe starts are recoveries, not stops (issue 16, defect 1)."""

from __future__ import annotations

import dataclasses
import json
import logging

import numpy as np
import pytest

from semsafe.cli.main import main
from semsafe.control.certifier.escape_route import EscapeRoute, shifted_gauges
from semsafe.control.certifier.map_filter import FilterSettings
from semsafe.control.certifier.safety_filter import FilterStatus, SafetyFilter
from semsafe.control.certifier.speed_bounds import SpeedBounds
from semsafe.sim.evaluate import run_task, scene_from
from semsafe.sim.map_updates import TruthUpdates
from semsafe.sim.rollout import Simulation
from semsafe.sim.scene_setup import SceneSetup
from semsafe.sim.scenes import SCENE_DIR
from semsafe.world.scene import load_scene

ABOVE_THE_LAPTOP = [0.2605, 0.1082, 0.1921, -2.0065, -0.0238, 2.1127, 1.2489]
"""The held cup above the laptop, straight over its base: the region's gradient pointed down
through the laptop, against its collision rows, and the filter stopped for ever."""
IN_TWO_PARTS = [1.943, -0.427, -1.389, -2.288, -0.71, 2.635, 0.604]
"""The cup where the columns over the laptop's base and screen overlap: their sideways escape
directions cancelled and the robot stood still, recovering for ever."""
WALLED_IN = [-1.0406, 0.2108, 1.684, -1.7612, -2.5318, 1.3231, -2.4282]
"""cluttered_desk: the cup over the laptop and the headphones, its own regions' exits blocked
by the books' and the desk lamp's columns: each region's escape led into a wall and the robot
stayed inside (never safe within 3 s). The way out runs 25 cm through the two columns."""
OUT_OF_REACH = [-0.1657, 0.1898, -0.6417, -0.8857, 1.0416, 3.2501, 1.611]
"""cluttered_desk: the cup over the power strip with the arm near full stretch: the route's way
out needs more reach than the arm has, the route stalls and the lead strategy takes over."""
AMONG_CAUTIOUS = [-1.9191, -0.4089, 1.8387, -1.0914, 0.9015, 3.2333, -0.8925]
"""cluttered_desk: the cup 0.97 m up over the laptop, the headphones and the desk lamp, the arm
stretched: every way out skirts the column of a cautious object (8 of the 17 are), and at
caution's rate (gain 1 instead of 4) it was not safe within 3 s (issue 34)."""
WRAPPED = [2.3799, -0.1393, -2.1476, -2.2945, -0.5052, 2.9656, -0.8439]
"""cluttered_desk: the arm wrapped (joints 1 and 3 at +-2.1-2.4 rad), the cup low over the laptop
and the headphones, the way out past cautious columns: 2.46 s at caution's rate (issue 34)."""
STARTS = {
    "through-object": ("laptop_books_cup_of_water", ABOVE_THE_LAPTOP, "laptop"),
    "two-parts": ("laptop_books_cup_of_water", IN_TWO_PARTS, "laptop"),
    "walled-in": ("cluttered_desk", WALLED_IN, "headphones"),
    "out-of-reach": ("cluttered_desk", OUT_OF_REACH, "power strip"),
    "among-cautious": ("cluttered_desk", AMONG_CAUTIOUS, "laptop"),
    "wrapped": ("cluttered_desk", WRAPPED, "laptop"),
}


def assert_recovers_within_the_target(setup: SceneSetup, filt) -> None:
    """From the unsafe start of ``setup``, a zero command at 45 Hz: safe within 1.5 s, no stop,
    nothing else violated on the way out."""
    result = Simulation(setup).run(lambda t, p, R: np.zeros(6), filt, 45.0, 3.0)
    assert result.start_unsafe and result.recovery_s is not None and result.recovery_s <= 1.5
    assert result.stops == 0
    assert {k: v for k, v in result.per_kind.items() if k != "semantic"} == {
        "environment": 0,
        "self": 0,
        "limits": 0,
    }


@pytest.mark.parametrize("case", STARTS.values(), ids=STARTS.keys())
def test_an_unsafe_start_recovers_sideways_within_the_target(case, caplog):
    scene_name, start, region = case
    scene = load_scene(SCENE_DIR / f"{scene_name}.yaml")
    setup = SceneSetup(dataclasses.replace(scene, start_q=np.array(start)))
    filt = setup.make_filter("semantic", 45.0)
    with caplog.at_level(logging.INFO, logger="semsafe.control.certifier.loop_state"):
        first = filt.step(setup.start_q, np.zeros(7))
    assert first.status is FilterStatus.RECOVERING and not first.status.stopped
    assert f"semantic/{region}/above" in first.detail and np.abs(first.u_cert).max() > 0.05
    # logged once, at info: runs count recoveries and report them in one line (issue 32)
    assert [r.levelname for r in caplog.records if "unsafe state" in r.message] == ["INFO"]
    assert_recovers_within_the_target(setup, setup.make_filter("semantic", 45.0))


def test_a_recovery_and_only_a_recovery_approaches_cautious_objects_at_the_unscaled_rate():
    scene = load_scene(SCENE_DIR / "cluttered_desk.yaml")
    setup = SceneSetup(dataclasses.replace(scene, start_q=np.array(AMONG_CAUTIOUS)))
    filt = setup.make_filter("semantic", 45.0)
    constraints = filt.constraints
    caution = np.array([b.caution for b in constraints.barriers])
    weight = setup.settings.gains.caution_weight
    assert caution.any() and (~caution).any() and constraints.caution_weight == weight
    assert np.allclose(constraints.recovery_gains[caution], constraints.gains[caution] / weight)
    assert np.array_equal(constraints.recovery_gains[~caution], constraints.gains[~caution])
    for q, recovering in ((setup.start_q, True), (setup.robot.q_home, False)):
        state = filt.kinematics.compute(q)
        b = filt.build_problem(q, np.zeros(7))[0].b
        cautious_b = constraints.rows(state, filt.dt)[2]
        recovery_b = constraints.rows(state, filt.dt, recovering=True)[2]
        assert np.array_equal(b, recovery_b if recovering else cautious_b)
        # the lifted caution makes the way toward a cautious object's boundary faster, only there
        assert (recovery_b[caution] < cautious_b[caution]).any()
        assert np.array_equal(recovery_b[~caution], cautious_b[~caution])


def test_a_safe_start_is_not_a_recovery(small_setup):
    result = small_setup.make_filter("semantic", 45.0).step(small_setup.start_q, np.zeros(7))
    assert result.status is FilterStatus.OK


def test_eval_reports_unsafe_starts_and_time_to_safe(tmp_path, capsys):
    text = (SCENE_DIR / "laptop_books_cup_of_water.yaml").read_text()
    text = "\n".join(line for line in text.splitlines() if not line.startswith("start_q"))
    path = tmp_path / "unsafe.yaml"
    path.write_text(text + f"\nstart_q: {ABOVE_THE_LAPTOP}\n")
    argv = ["eval", str(path), "--episodes", "2", "--duration", "2", "--workers", "1", "--json"]
    assert main(argv) == 0
    results = json.loads(capsys.readouterr().out)["scenes"][0]["results"]
    semantic = results["semantic"]
    assert semantic["start_unsafe"] == 2 and semantic["stops"] == 0
    assert semantic["recovery_s"]["unrecovered"] == 0 and semantic["recovery_s"]["max"] <= 1.5
    assert semantic["per_kind"]["environment"] == 0
    safe = tmp_path / "safe.yaml"
    safe.write_text(text)
    assert main(["eval", str(safe), "--episodes", "1", "--duration", "1", "--workers", "1", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["scenes"][0]["results"]["semantic"]["recovery_s"] is None


def test_recoveries_are_summed_up_logged_with_v_and_quiet_silences_them(tmp_path, capsys):
    text = (SCENE_DIR / "laptop_books_cup_of_water.yaml").read_text()
    path = tmp_path / "unsafe.yaml"
    path.write_text(text + f"\nstart_q: {ABOVE_THE_LAPTOP}\n")
    argv = ["eval", str(path), "--modes", "semantic", "--episodes", "1", "--duration", "1", "--workers", "1"]
    assert main(argv) == 0
    out, err = capsys.readouterr()
    assert "unsafe state" not in err and "recovering from its own margins for " in out
    assert main(["-v", *argv]) == 0
    assert "semsafe: INFO: unsafe state: recovering from semantic/laptop/above" in capsys.readouterr().err
    assert main(["--quiet", *argv]) == 0
    assert "unsafe state" not in capsys.readouterr().err


def test_the_escape_route_enters_no_new_envelope_and_ends_clear_of_all():
    scene = load_scene(SCENE_DIR / "cluttered_desk.yaml")
    setup = SceneSetup(dataclasses.replace(scene, start_q=np.array(WALLED_IN)))
    route = setup.make_filter("semantic", 45.0).recovery.route
    state = setup.kinematics.compute(setup.start_q)
    assert route.plan(state)
    path = route.path
    p = np.ascontiguousarray(state.p_spheres)
    gauges = shifted_gauges(p, route._idx, route._packed, path - route.centre(state))
    inside_now = gauges[0] < 1.0
    assert inside_now.sum() >= 4  # two regions, both spheres
    assert not ((gauges < 1.0) & ~inside_now).any()  # no sphere enters an envelope on the way
    assert (gauges[-1] >= 1.0).all() and (gauges[:-1] < 1.0).any(axis=1).all()  # clear at the end only
    assert 0.2 < np.linalg.norm(path[-1] - path[0]) < 0.35  # out through the columns, 25 cm


def test_a_start_in_an_envelope_outside_its_region_is_led_out_without_crossing_the_region():
    """random_18626 of the static campaign: the cup starts 0.47 mm outside the true ``above``
    column of the books, in the gap between the boxy envelope's corner and the region's rounded
    edge (gauge 0.80). The route crossed the column's corner (23 violating ms in every
    episode); a monotone route, with the violated rows held at "no deeper", goes round it."""
    setup = SceneSetup(scene_from("random:18626"))
    filt = setup.make_filter("semantic", 45.0)
    state = setup.kinematics.compute(setup.start_q)
    assert 0.0 < setup.ground_truth().semantic_clearance(state.p_spheres) < 1e-3  # outside, barely
    first = filt.step(setup.start_q, np.zeros(7))
    assert first.status is FilterStatus.RECOVERING and "semantic/books/above" in first.detail
    route = filt.recovery.route
    assert route.monotone
    p = np.ascontiguousarray(state.p_spheres)
    gauges = shifted_gauges(p, route._idx, route._packed, route.path - route.centre(state))
    inside = gauges[0] < 1.0
    assert inside.any() and (gauges[:, inside] >= gauges[0, inside] - 1e-12).all()  # no deeper
    result = run_task("random:18626", "semantic", 18090, 45.0, 0.5)
    assert result.recovering_steps >= 3 and result.stops == 0
    assert result.violating_steps == 0  # 23 before


STALLED_ACROSS_UPDATES = [1.4981, 0.287, -1.4959, -0.7518, 0.0797, 2.8609, 2.4186]
"""moving_cluttered_desk: the cup 10 cm deep where the columns over the headphones, the laptop
and the phone overlap; a monotone route out (no deeper in any of them) stalls at once (seed 1,
start 57 of ``benchmarks/recovery.py``)."""


def test_a_stalled_route_hands_over_though_a_live_map_swaps_the_rows_every_tenth_of_a_second(
    monkeypatch,
):
    """A live map swaps the filter's rows every 0.1 s (4.5 steps at 45 Hz). Each swap built a new
    ``Recovery``, its stall count restarted, and a route that stalled was never handed over:
    2.42 s to safe from this start. The monotone route is forced here (the cup is deeper than
    the rule plans one for), and so is the L1 speed cap (the state's own cap takes the cup out
    in 0.15 s, before the route stalls), so that the route stalls. Objects at rest are trusted
    to stay put (``SpeedBounds.at_rest`` 0): with the default start-up growth the regions
    differ and this route does not stall (safe in 0.21 s)."""
    monkeypatch.setattr(EscapeRoute, "_near_surface", lambda self, p, gauges: True)
    swap = SafetyFilter.swap

    def swap_at_the_l1_cap(self, constraints):
        swap(self, constraints)
        self.certification.own_cap = False

    monkeypatch.setattr(SafetyFilter, "swap", swap_at_the_l1_cap)
    scene = load_scene(SCENE_DIR / "moving_cluttered_desk.yaml")
    settings = FilterSettings(speed_bounds=SpeedBounds(at_rest=0.0))
    setup = SceneSetup(dataclasses.replace(scene, start_q=np.array(STALLED_ACROSS_UPDATES)), settings)
    filt = setup.make_live_filter("semantic", 45.0)
    strategies, step = [], filt.step

    def logged(q, u_cmd, now=None):
        result = step(q, u_cmd, now)
        strategies.append(filt.filter.recovery.strategy)
        return result

    filt.step = logged
    result = Simulation(setup).run(
        lambda t, p, R: np.zeros(6), filt, 45.0, 3.0, updates=TruthUpdates(scene, 0.1)
    )
    assert "lead" in strategies[: int(0.5 * 45)]  # handed over, though 0.25 s spans 3 updates
    assert result.recovery_s is not None and result.recovery_s <= 1.5 and result.stops == 0


def test_the_search_classifying_cells_as_it_goes_finds_a_shortest_route_of_the_whole_grid():
    """Every cell classified first (``_classes``) and a plain breadth-first search over them:
    the route that ``plan`` finds, classifying cells only as its search reaches them, passes
    only passable cells, ends on a free one and is as short as the nearest free cell allows."""
    from collections import deque

    from semsafe.control.certifier.escape_route import _BLOCKED, _FREE, REACH_MARGIN, _classes

    scene = load_scene(SCENE_DIR / "cluttered_desk.yaml")
    setup = SceneSetup(dataclasses.replace(scene, start_q=np.array(WALLED_IN)))
    route = setup.make_filter("semantic", 45.0).recovery.route
    state = setup.kinematics.compute(setup.start_q)
    assert route.plan(state)
    p = np.ascontiguousarray(state.p_spheres)
    floor = route._floor(shifted_gauges(p, route._idx, route._packed, np.zeros((1, 3)))[0], route.monotone)
    reach = max(route.reach - REACH_MARGIN, route._from_shoulder(state))
    grid, width = route._grid, route._width
    classes = _classes(*route._rows(p, floor, grid), grid, route.centre(state), state.p_joints[1], reach)
    steps = {route._start: 0}
    queue = deque([route._start])
    while queue:  # breadth-first over the 8-connected cells that are not blocked
        c = queue.popleft()
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                r, col = c // width + dr, c % width + dc
                k = r * width + col
                inside_grid = (dr or dc) and 0 <= r < width and 0 <= col < width
                if inside_grid and k not in steps and classes[k] != _BLOCKED:
                    steps[k] = steps[c] + 1
                    queue.append(k)
    nearest = min(n for k, n in steps.items() if classes[k] == _FREE)
    cells = [int(np.argmin(np.linalg.norm(grid - (x - route.centre(state)), axis=1))) for x in route.path]
    assert cells[0] == route._start and classes[cells[-1]] == _FREE
    assert all(classes[k] != _BLOCKED for k in cells) and len(cells) - 1 == nearest


IN_A_MARGIN_BAND = [1.731, -0.353, -1.174, -2.219, -0.766, 2.829, 0.165]
"""laptop_books_cup_of_water: the cup above the laptop with the hand 1 cm inside link 5's
self-collision margin (not touching): the violated hard rows made the QP infeasible and the
filter stopped for ever."""


def test_a_start_inside_a_hard_rows_margin_band_recovers_without_going_deeper():
    scene = load_scene(SCENE_DIR / "laptop_books_cup_of_water.yaml")
    setup = SceneSetup(dataclasses.replace(scene, start_q=np.array(IN_A_MARGIN_BAND)))
    filt = setup.make_filter("semantic", 45.0)
    first = filt.step(setup.start_q, np.zeros(7))
    assert first.status is FilterStatus.RECOVERING and "self/link5_s0/hand_s5" in first.detail
    band = [i for i, n in enumerate(filt.barrier_names) if n.startswith("self/") and first.h[i] < 0]
    state = setup.kinematics.compute(setup.start_q)
    _, G = filt.constraints.evaluate(state)
    assert np.all(G[band] @ first.u_cert >= -1e-9)  # the band rows do not get deeper
    assert_recovers_within_the_target(setup, setup.make_filter("semantic", 45.0))
