"""Dynamic scenes (issue 30): the semantic filter on the map of t = 0 against a live map.

Every shipped moving scene (``sim/scenes/moving_*.yaml``) runs ``episodes`` careless-operator
episodes of 10 s with the semantic filter at 45 Hz, once with the map perceived at t = 0
(``--map-updates once``) and once with the map updated every 0.1 s (``live``: the scene's truth
at each capture, delivered after its declared latency; ``sim.map_updates.TruthUpdates``).
Reported per scene and map: violating physics steps, episodes with a violation, and for live
maps the update latency and the stale and outpaced filter steps. The figure: in one episode of
``FIGURE_SCENE`` (seed ``seed``), the held object's true clearance to the nearest forbidden
region [m] (``GroundTruth.semantic_clearance``, < 0: inside) over time, live against once.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from semsafe.experiments.figures import two_panels
from semsafe.sim.evaluate import evaluate
from semsafe.sim.map_updates import MAP_UPDATES, TruthUpdates
from semsafe.sim.operators import careless_operator
from semsafe.sim.rollout import Simulation
from semsafe.sim.scene_setup import SceneSetup
from semsafe.sim.scenes import SCENE_DIR
from semsafe.world.scene import load_scene

RATE = 45.0
DURATION = 10.0
CAMERA_PERIOD = 0.1
"""[s] Between two captures of the live map (10 Hz)."""
FIGURE_SCENE = "moving_laptop_cup_of_water"


def scene_paths() -> list[Path]:
    """The shipped moving scenes, sorted by name."""
    return sorted(SCENE_DIR.glob("moving_*.yaml"))


def _clearance_trace(map_updates: str, seed: int) -> dict:
    """One episode of ``FIGURE_SCENE``: per filter step its time [s] and the true clearance [m]."""
    sim = Simulation(SceneSetup(load_scene(SCENE_DIR / f"{FIGURE_SCENE}.yaml")))
    setup = sim.setup
    record: list[tuple[np.ndarray, np.ndarray]] = []
    live = map_updates == "live"
    filt = setup.make_live_filter("semantic", RATE) if live else setup.make_filter("semantic", RATE)
    updates = TruthUpdates(setup.scene, CAMERA_PERIOD) if live else None
    result = sim.run(careless_operator(setup.scene, seed), filt, RATE, DURATION, record, updates=updates)
    t = np.arange(len(record)) * sim.steps_per_command(RATE) * sim.model.opt.timestep
    clearance = [
        sim.truth.semantic_clearance(setup.kinematics.compute(q).p_spheres, float(tk))
        for (q, _), tk in zip(record, t, strict=True)
    ]
    return {"t": t, "clearance": np.array(clearance), "violating_steps": result.violating_steps}


def run(episodes: int = 3, seed: int = 0, out: Path | None = None) -> dict:
    """The table over every moving scene and, with ``out``, the clearance figure."""
    paths = scene_paths()
    docs = {
        mode: evaluate(paths, episodes, seed, RATE, DURATION, ("semantic",), map_updates=mode)
        for mode in MAP_UPDATES
    }
    scenes = []
    for k, path in enumerate(paths):
        row = {"scene": path.stem}
        for mode in MAP_UPDATES:
            entry = docs[mode][k]
            summary = entry["results"]["semantic"]
            row[mode] = {
                "violating_steps": summary.violating_steps,
                "episodes_violated": int(sum(r > 0 for r in summary.rates)),
                "stops": summary.stops,
            }
            if summary.map_updates is not None:
                u = summary.map_updates
                row[mode] |= {
                    "latency_ms_p95": round(u["latency_ms"]["p95"], 1),
                    "stale_steps": u["stale_steps"],
                    "outpaced_steps": u["outpaced_steps"],
                }
        scenes.append(row)
    doc = {"episodes": episodes, "seed": seed, "camera_rate_hz": 1.0 / CAMERA_PERIOD, "scenes": scenes}
    if out is not None:
        traces = {mode: _clearance_trace(mode, seed) for mode in MAP_UPDATES}
        _figure(traces, Path(out) / "dynamic.png")
        doc["figure"] = "dynamic.png"
        doc["figure_scene"] = FIGURE_SCENE
        doc["min_clearance_m"] = {m: round(float(r["clearance"].min()), 4) for m, r in traces.items()}
    return doc


def _figure(traces: dict, path: Path) -> None:
    colours = {"once": "tab:red", "live": "tab:green"}
    with two_panels(path, (11, 4.2), FIGURE_SCENE) as (ax, bx):
        for mode, r in traces.items():
            ax.plot(r["t"], r["clearance"], color=colours[mode], label=f"map {mode}")
            bx.plot(r["t"], np.minimum.accumulate(r["clearance"]), color=colours[mode], label=f"map {mode}")
        for a, title in ((ax, "clearance to the nearest forbidden region"), (bx, "smallest so far")):
            a.axhline(0.0, color="k", lw=0.8)
            a.set_xlabel("t [s]")
            a.set_ylabel("clearance [m] (< 0: inside)")
            a.set_title(title)
            a.legend()


def markdown(doc: dict) -> str:
    lines = [
        f"{doc['episodes']} episodes per scene and map, semantic filter at {RATE:g} Hz, live map at "
        f"{doc['camera_rate_hz']:g} Hz (the scene's truth after its declared latency).",
        "",
        "| scene | once: violating steps | once: episodes violated | live: violating steps "
        "| live: episodes violated | live: latency p95 [ms] | live: stale / outpaced steps |",
        "|---|---|---|---|---|---|---|",
    ]
    n = doc["episodes"]
    for row in doc["scenes"]:
        o, v = row["once"], row["live"]
        lines.append(
            f"| {row['scene']} | {o['violating_steps']} | {o['episodes_violated']}/{n} "
            f"| {v['violating_steps']} | {v['episodes_violated']}/{n} | {v.get('latency_ms_p95', '-')} "
            f"| {v.get('stale_steps', '-')} / {v.get('outpaced_steps', '-')} |"
        )
    if "min_clearance_m" in doc:
        c = doc["min_clearance_m"]
        lines += [
            "",
            f"Smallest true clearance in the figure's episode: once {c['once']} m, live {c['live']} m.",
        ]
    return "\n".join(lines) + "\n"
