"""Caution (the paper's caution figure): approaching a semantic boundary with and without caution.

In ``books_cup_of_water`` a waypoint operator carries the cup of water straight at the column
above the books at 0.2 m/s and pushes on, once with ``caution: []`` and once with
``caution: [books]``. The semantic rows' class-K function is alpha(h) = 4 h (``FilterGains``:
``ClassK(4.0)``, linear, h the gauge distance, dimensionless); caution scales it by
``caution_weight`` = 0.25, alpha_c(h) = h. Plotted per filter step: -dh/dt against h for
both runs with both lines (the barrier condition is -dh/dt <= alpha(h)), and the held object's
speed over time. The certified rate is the row's own, grad h . u at the step; the measured one
is (h(t_k+1) - h(t_k)) / dt of the step that started at h(t_k), plotted against h(t_k), the
value the step certified from (against h(t_k+1), as this figure first did, points near the
boundary sat up to 9 % above the line: the same steps, shifted left by their own decrease).
h is the gauge distance to the region built from the books' envelope (the filter's h, not the
true shape's). Reported: the ratio of the mean approach speeds (cautious / normal) while the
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
DETERMINISTIC = True
"""One waypoint operator, no random draw: ``--episodes`` and ``--seed`` change nothing."""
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
    nearest = [rows[int(np.argmin(r.h[rows]))] for _, r in filt.log]
    certified = np.array(
        [
            filt.filt.build_problem(q, np.zeros_like(q))[0].G[k] @ r.u_cert
            for (q, r), k in zip(filt.log, nearest, strict=True)
        ]
    )
    centres = np.array([setup.kinematics.compute(q).p_spheres[held].mean(axis=0) for q, _ in filt.log])
    speed = np.r_[0.0, np.linalg.norm(np.diff(centres, axis=0), axis=1) * RATE]
    gain = setup.settings.gains.semantic.gain * (setup.settings.gains.caution_weight if cautious else 1.0)
    return {
        "t": np.arange(len(h)) / RATE,
        "h": h,
        "certified_rate": certified,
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
        "rate_over_alpha": {k: _rate_over_alpha(r) for k, r in runs.items()},
    }
    if out is not None:
        _figure(runs, Path(out) / "caution.png")
        doc["figure"] = "caution.png"
    return doc


def _rate_over_alpha(run: dict) -> dict:
    """The largest -dh/dt / alpha(h) over the steps outside the boundary (h > 0.01), certified
    and measured (module doc): the barrier condition holds where it is at most 1."""
    h, outside = run["h"], run["h"] > 0.01
    certified = -run["certified_rate"][outside] / (run["gain"] * h[outside])
    step = outside[:-1]
    measured = -np.diff(h)[step] * RATE / (run["gain"] * h[:-1][step])
    return {"certified": round(float(certified.max()), 6), "measured": round(float(measured.max()), 6)}


def _figure(runs: dict, path: Path) -> None:
    with two_panels(path, (11, 4.2)) as (ax, bx):
        colours = {"normal": "tab:blue", "cautious": "tab:orange"}
        h_line = np.linspace(0, max(r["h"].max() for r in runs.values()), 50)
        for name, r in runs.items():
            dh = np.diff(r["h"]) * RATE  # over the step from t_k, against h(t_k) it was certified at
            ax.scatter(r["h"][:-1], -dh, s=8, color=colours[name], label=f"{name}: measured -dh/dt")
            ax.scatter(r["h"], -r["certified_rate"], s=14, marker="x", color=colours[name], alpha=0.5,
                       label=f"{name}: certified -dh/dt")  # fmt: skip
            ax.plot(h_line, r["gain"] * h_line, "--", color=colours[name], label=f"alpha = {r['gain']:g} h")
            bx.plot(r["t"], r["speed"], color=colours[name], label=name)
        ax.set_xlabel("h at the filter step (books, above: the envelope's region)")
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
