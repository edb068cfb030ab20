"""Caution (the paper's caution figure): approaching a semantic boundary with and without caution.

In ``books_cup_of_water`` a waypoint operator carries the cup of water straight at the column
above the books at 0.2 m/s and pushes on, once with ``caution: []`` and once with
``caution: [books]``. The semantic rows' class-K function is alpha(h) = 4 h (``FilterGains``:
``ClassK(4.0)``, linear, h the gauge distance, dimensionless); caution scales it by
``caution_weight`` = 0.25, alpha_c(h) = h. Plotted per filter step: -dh/dt against h for
both runs with both lines (the barrier condition is -dh/dt <= alpha(h)), and the held object's
speed over time. Reported: the ratio of the mean approach speeds (cautious / normal) while the
region's smallest h lies in ``NEAR_BAND``, and the violating steps (must be 0).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from semsafe.control.certifier.map_filter import FilterSettings
from semsafe.experiments.figures import two_panels
from semsafe.experiments.recording_filter import RecordingFilter
from semsafe.sim.operators import WaypointOperator
from semsafe.sim.rollout import Simulation
from semsafe.sim.scene_setup import SceneSetup
from semsafe.sim.scenes import SCENE_DIR
from semsafe.world.scene import load_scene

RATE = 45.0
NEAR_BAND = (0.02, 0.3)
"""Range of the region's smallest h (gauge units) over which approach speeds are compared."""
TARGET = (0.52, 0.24, 0.40)
"""[m] Where the operator drives the TCP: inside the column above the first book stack."""
DURATION = 4.0


def _approach(cautious: bool) -> dict:
    """One run: per filter step, time [s], the region's smallest h and the held object's speed."""
    scene = load_scene(SCENE_DIR / "books_cup_of_water.yaml")
    semantic = dataclasses.replace(scene.semantic, caution=("books",) if cautious else ())
    setup = SceneSetup(dataclasses.replace(scene, semantic=semantic), FilterSettings())
    filt = RecordingFilter(setup.make_filter("semantic", RATE))
    result = Simulation(setup).run(WaypointOperator([TARGET], speed=0.2), filt, RATE, DURATION)
    rows = [i for i, n in enumerate(filt.barrier_names) if n.startswith("semantic/books/above/")]
    held = setup.held_indices
    h = np.array([r.h[rows].min() for _, r in filt.log])
    centres = np.array([setup.kinematics.compute(q).p_spheres[held].mean(axis=0) for q, _ in filt.log])
    speed = np.r_[0.0, np.linalg.norm(np.diff(centres, axis=0), axis=1) * RATE]
    gain = setup.settings.gains.semantic.gain * (setup.settings.gains.caution_weight if cautious else 1.0)
    return {
        "t": np.arange(len(h)) / RATE,
        "h": h,
        "speed": speed,
        "gain": gain,
        "violating_steps": result.violating_steps,
    }


def run(episodes: int = 1, seed: int = 0, out: Path | None = None) -> dict:
    """Both runs (``episodes`` and ``seed`` unused: the operator is deterministic)."""
    runs = {"normal": _approach(False), "cautious": _approach(True)}
    speeds = {}
    for name, r in runs.items():
        near = (r["h"] > NEAR_BAND[0]) & (r["h"] < NEAR_BAND[1])
        speeds[name] = float(r["speed"][near].mean()) if near.any() else float("nan")
    doc = {
        "alpha": {"normal": f"{runs['normal']['gain']:g} h", "cautious": f"{runs['cautious']['gain']:g} h"},
        "approach_speed_near_boundary": {k: round(v, 4) for k, v in speeds.items()},
        "speed_ratio": round(speeds["cautious"] / speeds["normal"], 3),
        "violating_steps": {k: r["violating_steps"] for k, r in runs.items()},
        "min_h": {k: round(float(r["h"].min()), 4) for k, r in runs.items()},
    }
    if out is not None:
        _figure(runs, Path(out) / "caution.png")
        doc["figure"] = "caution.png"
    return doc


def _figure(runs: dict, path: Path) -> None:
    with two_panels(path, (11, 4.2)) as (ax, bx):
        colours = {"normal": "tab:blue", "cautious": "tab:orange"}
        h_line = np.linspace(0, max(r["h"].max() for r in runs.values()), 50)
        for name, r in runs.items():
            dh = np.diff(r["h"]) * RATE
            ax.scatter(r["h"][1:], -dh, s=8, color=colours[name], label=f"{name}: -dh/dt")
            ax.plot(h_line, r["gain"] * h_line, "--", color=colours[name], label=f"alpha = {r['gain']:g} h")
            bx.plot(r["t"], r["speed"], color=colours[name], label=name)
        ax.set_xlabel("h (books, above)")
        ax.set_ylabel("-dh/dt [1/s]")
        ax.set_xlim(left=0)
        ax.legend(fontsize=8)
        ax.set_title("barrier condition: -dh/dt <= alpha(h)")
        bx.set_xlabel("t [s]")
        bx.set_ylabel("held object speed [m/s]")
        bx.legend()
        bx.set_title("approach speed")


def markdown(doc: dict) -> str:
    s = doc["approach_speed_near_boundary"]
    return (
        "| run | alpha(h) | mean approach speed near the boundary [m/s] | smallest h | violating steps |\n"
        "|---|---|---|---|---|\n"
        + "".join(
            f"| {k} | {doc['alpha'][k]} | {s[k]:.4f} | {doc['min_h'][k]:.4f} "
            f"| {doc['violating_steps'][k]} |\n"
            for k in ("normal", "cautious")
        )
        + f"\nCautious / normal approach speed: **{doc['speed_ratio']:.3f}**\n"
    )
