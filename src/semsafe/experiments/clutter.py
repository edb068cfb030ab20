"""Clutter (the paper's 17-object scene): the cluttered desk, its constraints and the three modes.

Reported: the number of constraint rows per group of the semantic filter (semantic, environment,
self collision, table; joint limits are 2 bounds per joint), the filter step time over the
semantic episodes (median and 99th percentile, in-process wall time), the violation rates of
no filter, the geometric and the semantic filter over ``episodes`` careless-operator episodes
(10 s at 45 Hz, ground truth at 1 kHz), and a picture of the scene's safety map with its
regions (``clutter.png``).
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np

from semsafe.sim.evaluate import evaluate
from semsafe.sim.operators import careless_operator
from semsafe.sim.rollout import Simulation
from semsafe.sim.scene_setup import MODES, SceneSetup
from semsafe.sim.scenes import SCENE_DIR
from semsafe.world.scene import load_scene

SCENE = SCENE_DIR / "cluttered_desk.yaml"
RATE, DURATION = 45.0, 10.0


def run(episodes: int = 20, seed: int = 0, out: Path | None = None, workers: int | None = None) -> dict:
    """The table (module doc); the picture into ``out``."""
    scene = load_scene(SCENE)
    setup = SceneSetup(scene)
    filt = setup.make_filter("semantic", RATE)
    rows = Counter(b.kind for b in filt.constraints.barriers)
    rows["joint limits"] = 2 * setup.kinematics.dof
    timing = Simulation(setup).run(careless_operator(scene, seed), filt, RATE, DURATION)
    times = 1e3 * np.asarray(timing.step_times[1:])  # the first step loads compiled kernels
    summary = evaluate([SCENE], episodes, seed, RATE, DURATION, MODES, workers)[0]["results"]
    doc = {
        "objects": len(scene.objects),
        "regions": len(scene.semantic.relations),
        "constraints": dict(rows),
        "filter_step_ms": {
            "median": round(float(np.median(times)), 3),
            "p99": round(float(np.percentile(times, 99)), 3),
        },
        "modes": {
            m: {
                "violation_rate_mean": round(float(np.mean(s.rates)), 5),
                "violating_steps": s.violating_steps,
                "steps": s.steps,
                "stops": s.stops,
            }
            for m, s in summary.items()
        },
        "episodes": episodes,
    }
    if out is not None:
        from semsafe.viz.safety_map_view import save_safety_map_picture

        save_safety_map_picture(setup.safety_map, Path(out) / "clutter.png")
        doc["figure"] = "clutter.png"
    return doc


def markdown(doc: dict) -> str:
    c = doc["constraints"]
    groups = " · ".join(f"{k}: {v}" for k, v in c.items())
    rows = "".join(
        f"| {m} | {100 * r['violation_rate_mean']:.2f} % | {r['violating_steps']} of {r['steps']} "
        f"| {r['stops']} |\n"
        for m, r in doc["modes"].items()
    )
    return (
        f"{doc['objects']} objects, {doc['regions']} forbidden regions; constraint rows: {groups}\n\n"
        f"Filter step: median {doc['filter_step_ms']['median']:.2f} ms, "
        f"p99 {doc['filter_step_ms']['p99']:.2f} ms\n\n"
        f"| mode ({doc['episodes']} episodes) | violating time | violating steps | stops |\n"
        "|---|---|---|---|\n" + rows
    )
