"""Rotation (the paper's rotation box plot): the pose constraint on and off.

For the held objects that carry the rotation constraint (a cup of water, a lit candle) in the
Table II scenes, ``episodes`` careless-operator episodes per scene run through the semantic
filter with ``rotation: constrained`` (the soft rotation cost that keeps the latched TCP
orientation) and with ``rotation: free``, from the same seeds. Measured per filter step: the TCP
angular speed |J_w u| [rad/s] and the tilt [deg] of the TCP's z axis from its latched
direction (the held object's axis). Reported: the medians, their reduction (the paper: 75.39 %
lower median angular velocity) and the violating steps (must be 0).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from semsafe.experiments.figures import two_panels
from semsafe.sim.operators import careless_operator
from semsafe.sim.rollout import Simulation
from semsafe.sim.scene_setup import SceneSetup
from semsafe.sim.scenes import SCENE_DIR
from semsafe.worker_pool import worker_pool
from semsafe.world.scene import load_scene

SCENES = ("books_cup_of_water", "laptop_books_cup_of_water", "laptop_books_lit_candle",
          "balloons_paper_towel_cup_of_water", "balloons_paper_towel_lit_candle")  # fmt: skip
RATE, DURATION = 45.0, 10.0
MODES = ("constrained", "free")


def _episode(task: tuple[str, str, int]) -> dict:
    """(scene, rotation mode, seed) -> angular speeds, tilts, violating steps."""
    name, rotation, seed = task
    scene = load_scene(SCENE_DIR / f"{name}.yaml")
    scene = dataclasses.replace(scene, semantic=dataclasses.replace(scene.semantic, rotation=rotation))
    setup = SceneSetup(scene)
    record: list = []
    result = Simulation(setup).run(
        careless_operator(scene, seed), setup.make_filter("semantic", RATE), RATE, DURATION, record
    )
    z0 = setup.kinematics.compute(setup.start_q).R_tcp[:, 2]
    tilt = [
        np.degrees(np.arccos(np.clip(setup.kinematics.compute(q).R_tcp[:, 2] @ z0, -1, 1))) for q, _ in record
    ]
    return {
        "mode": rotation,
        "angular": result.angular_speed,
        "tilt": tilt,
        "violating": result.violating_steps,
    }


def run(episodes: int = 20, seed: int = 0, out: Path | None = None, workers: int | None = None) -> dict:
    """``episodes`` per scene and mode (module doc)."""
    tasks = [(s, m, seed + k) for s in SCENES for m in MODES for k in range(episodes)]
    with worker_pool(workers) as pool:
        results = list(pool.map(_episode, tasks))
    data = {m: {"angular": [], "tilt": [], "violating": 0} for m in MODES}
    for r in results:
        d = data[r["mode"]]
        d["angular"] += r["angular"]
        d["tilt"] += r["tilt"]
        d["violating"] += r["violating"]
    modes = {
        m: {
            "angular_speed_median": round(float(np.median(d["angular"])), 4),
            "tilt_median": round(float(np.median(d["tilt"])), 3),
            "violating_steps": d["violating"],
            "episodes": episodes * len(SCENES),
        }
        for m, d in data.items()
    }
    reduction = 1.0 - modes["constrained"]["angular_speed_median"] / modes["free"]["angular_speed_median"]
    doc = {"modes": modes, "reduction": round(reduction, 4)}
    if out is not None:
        _figure(data, Path(out) / "rotation.png")
        doc["figure"] = "rotation.png"
    return doc


def _figure(data: dict, path: Path) -> None:
    title = "rotation constraint on and off (semantic filter, careless operator)"
    with two_panels(path, (9, 4), title) as (ax, bx):
        ax.boxplot([data[m]["angular"] for m in MODES], showfliers=False)
        ax.set_xticks([1, 2], MODES)
        ax.set_ylabel("TCP angular speed [rad/s]")
        bx.boxplot([data[m]["tilt"] for m in MODES], showfliers=False)
        bx.set_xticks([1, 2], MODES)
        bx.set_ylabel("tilt from the latched orientation [deg]")


def markdown(doc: dict) -> str:
    rows = "".join(
        f"| {m} | {d['angular_speed_median']:.4f} | {d['tilt_median']:.2f} | {d['episodes']} "
        f"| {d['violating_steps']} |\n"
        for m, d in doc["modes"].items()
    )
    return (
        "| rotation | median angular speed [rad/s] | median tilt [deg] | episodes | violating steps |\n"
        "|---|---|---|---|---|\n"
        + rows
        + f"\nMedian angular speed reduction: **{100 * doc['reduction']:.2f} %** (paper: 75.39 %)\n"
    )
