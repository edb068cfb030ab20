"""Data collection (the paper's user-study table), with a simulated operator, not a user study.

The paper timed people transporting a bottle with and without the filter (132 against 120
completions per hour; 0 % against 5 % of the time in violation). Here a *simulated* operator
(``TransportOperator``) carries the cup of water of ``laptop_books_cup_of_water`` (standing in
for the bottle: the same constraints) back and forth between two stations whose straight path
passes over the laptop, for ``DURATION`` s per episode, with and without the semantic filter.

The operator model, per control step (every 1 / 45 s):

* it sees the TCP as it was ``DELAY`` s ago (reaction time), and commands
  v = clip(k (g - p_seen), v_max) + noise (``NOISE`` m/s, white, low-pass filtered);
* with probability ``OVERSHOOT`` per trip it aims ``OVERSHOOT_BY`` m past the station;
* a trip is complete once the TCP has stayed within ``REACHED`` m of the station for
  ``DWELL`` s; then it heads for the other station.

Reported: completions per hour and the fraction of physics steps in violation (1 kHz ground
truth), per mode, over ``episodes`` seeds.
"""

from __future__ import annotations

from collections import deque
from pathlib import Path

import numpy as np

from semsafe.experiments.figures import two_panels
from semsafe.sim.rollout import Simulation
from semsafe.sim.scene_setup import SceneSetup
from semsafe.sim.scenes import SCENE_DIR
from semsafe.worker_pool import worker_pool
from semsafe.world.scene import load_scene

STATIONS = (np.array([0.32, 0.0, 0.30]), np.array([0.30, 0.55, 0.30]))
"""[m] The two stations; the straight path between them passes over the laptop."""
RATE, DURATION = 45.0, 60.0
GAIN, V_MAX = 2.5, 0.25
DELAY, NOISE, TAU = 0.25, 0.03, 0.2
OVERSHOOT, OVERSHOOT_BY = 0.3, 0.05
REACHED, DWELL = 0.03, 0.3
MODES = {"filtered": "semantic", "unfiltered": "none"}


class TransportOperator:
    """The simulated operator of the module doc; counts its ``completions``."""

    def __init__(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)
        self.goal_index, self.completions = 1, 0
        self._seen: deque = deque()
        self._noise = np.zeros(3)
        self._inside_since: float | None = None
        self._aim = self._new_aim()

    def _new_aim(self) -> np.ndarray:
        goal = STATIONS[self.goal_index]
        if self.rng.random() < OVERSHOOT:
            direction = goal - STATIONS[1 - self.goal_index]
            return goal + OVERSHOOT_BY * direction / np.linalg.norm(direction)
        return goal

    def __call__(self, t: float, p_tcp: np.ndarray, R_tcp: np.ndarray) -> np.ndarray:
        self._seen.append((t, p_tcp.copy()))
        while len(self._seen) > 1 and self._seen[1][0] <= t - DELAY:
            self._seen.popleft()
        p_seen = self._seen[0][1]
        goal = STATIONS[self.goal_index]
        if np.linalg.norm(p_tcp - goal) < REACHED:
            self._inside_since = t if self._inside_since is None else self._inside_since
            if t - self._inside_since >= DWELL:
                self.completions += 1
                self.goal_index, self._inside_since = 1 - self.goal_index, None
                self._aim = self._new_aim()
        else:
            self._inside_since = None
        if np.linalg.norm(p_seen - self._aim) < REACHED:  # overshot aim reached: come back
            self._aim = goal
        v = GAIN * (self._aim - p_seen)
        norm = np.linalg.norm(v)
        if norm > V_MAX:
            v *= V_MAX / norm
        self._noise += min(1.0, 1.0 / (RATE * TAU)) * (NOISE * self.rng.standard_normal(3) - self._noise)
        return np.concatenate([v + self._noise, np.zeros(3)])


def _episode(task: tuple[str, int]) -> dict:
    mode, seed = task
    setup = SceneSetup(load_scene(SCENE_DIR / "laptop_books_cup_of_water.yaml"))
    operator = TransportOperator(seed)
    result = Simulation(setup).run(operator, setup.make_filter(MODES[mode], RATE), RATE, DURATION)
    return {
        "mode": mode,
        "completions": operator.completions,
        "violating": result.violating_steps,
        "steps": result.steps,
    }


def run(episodes: int = 5, seed: int = 0, out: Path | None = None, workers: int | None = None) -> dict:
    """``episodes`` seeds per mode (module doc)."""
    tasks = [(m, seed + k) for m in MODES for k in range(episodes)]
    with worker_pool(workers) as pool:
        results = list(pool.map(_episode, tasks))
    modes = {}
    for m in MODES:
        mine = [r for r in results if r["mode"] == m]
        hours = len(mine) * DURATION / 3600.0
        modes[m] = {
            "completions_per_hour": round(sum(r["completions"] for r in mine) / hours, 1),
            "violation_fraction": round(sum(r["violating"] for r in mine) / sum(r["steps"] for r in mine), 4),
            "episodes": len(mine),
        }
    doc = {
        "modes": modes,
        "operator": "simulated (TransportOperator), not a user study",
        "episode_s": DURATION,
    }
    if out is not None:
        _figure(modes, Path(out) / "data_collection.png")
        doc["figure"] = "data_collection.png"
    return doc


def _figure(modes: dict, path: Path) -> None:
    with two_panels(path, (8, 3.5), "bottle transport, simulated operator") as (ax, bx):
        names = list(modes)
        ax.bar(names, [modes[m]["completions_per_hour"] for m in names], color=["tab:green", "tab:red"])
        ax.set_ylabel("completions per hour")
        bx.bar(names, [100 * modes[m]["violation_fraction"] for m in names], color=["tab:green", "tab:red"])
        bx.set_ylabel("time in violation [%]")


def markdown(doc: dict) -> str:
    m = doc["modes"]
    return (
        "| operator (simulated) | completions per hour | time in violation | paper (users) |\n"
        "|---|---|---|---|\n"
        f"| with the filter | {m['filtered']['completions_per_hour']:.1f} | "
        f"{100 * m['filtered']['violation_fraction']:.2f} % | 132, 0 % |\n"
        f"| without | {m['unfiltered']['completions_per_hour']:.1f} | "
        f"{100 * m['unfiltered']['violation_fraction']:.2f} % | 120, 5 % |\n"
    )
