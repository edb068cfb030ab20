"""The web viewer (issue 17): drawn in headless Chromium, and driven through its Python API."""

from __future__ import annotations

import socket
import threading
import time

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from headless_chromium import screenshot
from semsafe.control.certifier.map_filter import FilterSettings
from semsafe.control.runtime.certified_loop import CertifiedLoop, LoopStep
from semsafe.control.runtime.session_log import SessionLog
from semsafe.robots.fr3 import TCP_OFFSET
from semsafe.robots.interface import JointReading
from semsafe.sim.scene_setup import MODES, SceneSetup
from semsafe.sim.scenes import SCENE_DIR
from semsafe.sim.sim_robot import SimRobot
from semsafe.viz.live_view import LiveView
from semsafe.world.scene import load_scene

RATE = 45.0


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def setup():
    scene = load_scene(SCENE_DIR / "laptop_books_cup_of_water.yaml")
    return SceneSetup(scene, FilterSettings(max_period=1.5 / RATE))


def view_of(setup, filters, **kw):
    return LiveView(
        setup.safety_map,
        setup.kinematics,
        setup.held_indices,
        filters["semantic"],
        setup.scene,
        port=free_port(),
        **kw,
    )


def dominant(image: np.ndarray, channel: int, over: tuple[int, int]) -> int:
    """Pixels whose ``channel`` exceeds the other two channels by ``over`` (in their order)."""
    others = [c for c in range(3) if c != channel]
    lead = [image[..., channel] - image[..., c] > m for c, m in zip(others, over, strict=True)]
    return int((lead[0] & lead[1]).sum())


def arm_pixels(image: np.ndarray) -> int:
    """Pixels of the FR3's dark grey joint covers (51, 51, 51) in the 3-D view's middle (the
    panels' dark text kept out)."""
    h, w, _ = image.shape
    middle = image[h // 5 :, w // 4 : 3 * w // 4].astype(int)
    return int((np.abs(middle - 51) < 20).all(axis=-1).sum())


def safe_region_pixels(image: np.ndarray) -> int:
    return dominant(image, 1, (20, 10))


def drawn(image: np.ndarray) -> bool:
    """The scene has faded in: the arm and the safe region are there (the test's thresholds)."""
    return arm_pixels(image) > 100 and safe_region_pixels(image) > 1000


def test_chromium_draws_the_robot_and_the_regions(setup):
    filters = {"semantic": setup.make_filter("semantic", RATE)}
    view = view_of(setup, filters)
    try:
        q = setup.start_q
        state = setup.kinematics.compute(q)
        reading = JointReading(q, np.zeros(7), time.monotonic())
        view.on_step(
            LoopStep(0.0, reading, state, np.zeros(7), filters["semantic"].step(q, np.zeros(7)), np.zeros(7))
        )
        image = screenshot(view.url, drawn)
    finally:
        view.close()
    assert image.std() > 10  # not a blank canvas
    assert arm_pixels(image) > 100  # the FR3's meshes (franky-sim's), not its collision spheres
    assert safe_region_pixels(image) > 1000  # the green (safe) region over the books
    assert view.frames > 0


def test_the_drawn_arm_is_where_the_kinematics_put_it(setup):
    view = view_of(setup, {"semantic": None})
    try:
        q = setup.start_q + np.array([0.3, -0.2, 0.1, 0.2, -0.3, 0.2, 0.4])
        state = setup.kinematics.compute(q)
        view._draw(LoopStep(0.0, JointReading(q, np.zeros(7), 0.0), state, np.zeros(7), None, np.zeros(7)))
        hand = next(k for k, m in enumerate(view._arm.meshes) if m.body == "hand")
        R = Rotation.from_quat(np.roll(np.asarray(view._links[hand].wxyz, float), -1)).as_matrix()
        tcp = np.asarray(view._links[hand].position) + R @ [0.0, 0.0, TCP_OFFSET]
        np.testing.assert_allclose(tcp, state.p_tcp, atol=1e-6)  # the hand's mesh holds the TCP
        held = view._spheres["held"].batched_positions
        np.testing.assert_allclose(held, state.p_spheres[setup.held_indices], atol=1e-6)
        assert view._spheres["spheres"].visible is False  # behind the toggle
    finally:
        view.close()


def test_the_robot_follows_the_target_and_stops_at_the_laptop_region(setup):
    filters = {m: setup.make_filter(m, RATE) for m in MODES}
    view = view_of(setup, filters, modes=MODES)
    log = SessionLog(filters["semantic"].barrier_names, RATE, "semantic")
    steps = []
    try:
        with SimRobot(setup) as robot:
            loop = CertifiedLoop(
                robot,
                setup.kinematics,
                filters["semantic"],
                view.source,
                RATE,
                on_step=lambda s: (log.add(s), view.on_step(s), steps.append(s)),
            )
            free = np.array([0.45, -0.02, 0.40])  # clear of both regions
            view.set_target(free, setup.kinematics.compute(setup.start_q).R_tcp)
            loop.run(3.0)
            reached = steps[-1].state.p_tcp
            over_laptop = np.array([0.52, 0.25, 0.40])
            threading.Timer(0.0, view.set_target, (over_laptop,)).start()
            loop.run(4.0)
    finally:
        view.close()
    assert np.linalg.norm(reached - free) < 0.03  # it follows the target
    last = steps[-1]
    assert np.linalg.norm(last.state.p_tcp - over_laptop) > 0.05  # but not into the region
    assert any(a.startswith("semantic/laptop/above") for a in last.result.active)
    states = log.arrays()
    assert (
        setup.ground_truth().score_joint_states(setup.kinematics, states["q"], states["dq"])[
            "violating_steps"
        ]
        == 0
    )
    assert view.frames > 0
