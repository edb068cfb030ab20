"""Shared fixtures: a small scene and its setup, hypothesis profile."""

from __future__ import annotations

import os
import subprocess
import time

os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen rendering; read when mujoco is imported

import pytest
from hypothesis import HealthCheck, settings

from semsafe.sim.scene_setup import SceneSetup
from semsafe.world.scene import parse_scene

# Derandomized: CI runs the same examples every time (a random new example must not decide
# whether a change lands); HYPOTHESIS_PROFILE=explore searches new ones.
settings.register_profile(
    "semsafe",
    deadline=None,
    max_examples=30,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "explore", deadline=None, max_examples=300, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "semsafe"))

SMALL_SCENE = """
name: laptop_books_test
description: home office desk
robot: fr3
objects:
  - name: laptop
    parts:
      - {shape: box, size: [0.32, 0.22, 0.02], position: [0.52, 0.25, 0.01], rpy: [0, 0, 0.2]}
      - {shape: box, size: [0.32, 0.01, 0.21], position: [0.50, 0.36, 0.115], rpy: [-0.2, 0, 0.2]}
  - name: balloon
    parts: [{shape: sphere, size: [0.08], position: [0.5, -0.3, 0.45]}]
  - name: cup
    parts: [{shape: cylinder, size: [0.04, 0.10], position: [0.55, -0.05, 0.05]}]
held: {name: cup of water, shape: cylinder, size: [0.04, 0.10]}
semantic:
  relations: [[laptop, above], [balloon, below]]
  caution: [laptop]
  rotation: constrained
"""


@pytest.fixture(scope="session")
def small_scene():
    return parse_scene(SMALL_SCENE, "small.yaml")


@pytest.fixture(scope="session")
def small_setup(small_scene):
    return SceneSetup(small_scene)


@pytest.fixture
def franky_sim():
    """A franky-sim server (MuJoCo FR3 over the libfranka protocol) on 127.0.0.1, killed after."""
    proc = subprocess.Popen(
        ["franky-sim", "-s", "mujoco", "--hostname", "127.0.0.1"],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    deadline = time.monotonic() + 60
    for line in proc.stdout:
        if "Connect to the server" in line or time.monotonic() > deadline:
            break
    yield proc
    proc.kill()
    proc.wait(10)


@pytest.fixture(autouse=True)
def no_real_time_priority_left():
    """No test leaves the suite's thread real-time (libfranka makes a connecting thread SCHED_FIFO
    99 as root): the tests after it would run out of reach of a loaded machine."""
    yield
    assert os.sched_getscheduler(0) not in (os.SCHED_FIFO, os.SCHED_RR), "a test left SCHED_FIFO/RR"
