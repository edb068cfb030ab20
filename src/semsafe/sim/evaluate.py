"""Violation rates of the three modes over careless-operator episodes (the paper's Table II).

``geometry`` is what the filters see: the scene's primitives or envelopes fitted to simulated
partial clouds (``SceneSetup``); ground truth is always the primitives.

Episode ``e`` of a scene uses operator seed ``seed + e`` in every mode, so the modes see the
same operator. Work is spread over processes, one (scene, mode, episode) task each.
"""

from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np

from semsafe.sim.operators import careless_operator
from semsafe.sim.rollout import EpisodeResult, Simulation
from semsafe.sim.scene_setup import MODES, SceneSetup
from semsafe.world.scene import load_scene


@dataclass
class ModeSummary:
    """Aggregate of one mode over a scene's episodes."""

    rates: list[float]
    violating_steps: int
    steps: int
    per_kind: dict[str, int]
    stops: int
    filter_steps: int
    tcp_speed_mean: float = 0.0
    angular_speed_median: float = 0.0

    def as_json(self) -> dict:
        """The JSON fields of ``semsafe eval --json`` (plus diagnostics)."""
        return {
            "violation_rate_mean": float(np.mean(self.rates)),
            "violation_rate_std": float(np.std(self.rates)),
            "violating_steps": self.violating_steps,
            "steps": self.steps,
            "per_kind": self.per_kind,
            "stops": self.stops,
            "filter_steps": self.filter_steps,
            "tcp_speed_mean": self.tcp_speed_mean,
            "angular_speed_median": self.angular_speed_median,
        }


@cache
def _simulation(scene_path: str, geometry: str) -> Simulation:
    return Simulation(SceneSetup(load_scene(scene_path), geometry=geometry))


def run_task(
    scene_path: str, mode: str, seed: int, rate_hz: float, duration: float, geometry: str = "primitives"
) -> EpisodeResult:
    """One episode (a process-pool task; scenes are cached per process)."""
    sim = _simulation(scene_path, geometry)
    filt = sim.setup.make_filter(mode, rate_hz)
    operator = careless_operator(sim.setup.scene, seed)
    return sim.run(operator, filt, rate_hz, duration)


def summarise(results: list[EpisodeResult]) -> ModeSummary:
    """Aggregate episodes of one mode."""
    kinds = results[0].per_kind.keys()
    return ModeSummary(
        rates=[r.violation_rate for r in results],
        violating_steps=sum(r.violating_steps for r in results),
        steps=sum(r.steps for r in results),
        per_kind={k: sum(r.per_kind[k] for r in results) for k in kinds},
        stops=sum(r.stops for r in results),
        filter_steps=sum(r.filter_steps for r in results),
        tcp_speed_mean=float(np.mean([r.tcp_speed_mean for r in results])),
        angular_speed_median=float(np.median([a for r in results for a in r.angular_speed])),
    )


def evaluate(
    scene_paths: list[str | Path],
    episodes: int = 5,
    seed: int = 0,
    rate_hz: float = 45.0,
    duration: float = 10.0,
    modes: tuple[str, ...] = MODES,
    workers: int | None = None,
    geometry: str = "primitives",
) -> list[dict]:
    """Per scene: ``{"scene", "episodes", "held", "objects", "results": {mode: ModeSummary}}``."""
    scenes = [load_scene(p) for p in scene_paths]  # validate every file before any work
    tasks = [(str(p), mode, seed + e) for p in scene_paths for mode in modes for e in range(episodes)]
    workers = workers or min(os.cpu_count() or 1, len(tasks))
    if workers > 1:
        with ProcessPoolExecutor(workers) as pool:
            futures = [pool.submit(run_task, p, m, s, rate_hz, duration, geometry) for p, m, s in tasks]
            results = [f.result() for f in futures]
    else:
        results = [run_task(p, m, s, rate_hz, duration, geometry) for p, m, s in tasks]
    out = []
    for i, (path, scene) in enumerate(zip(scene_paths, scenes, strict=True)):
        per_mode = {}
        for j, mode in enumerate(modes):
            start = (i * len(modes) + j) * episodes
            per_mode[mode] = summarise(results[start : start + episodes])
        out.append(
            {
                "scene": scene.name,
                "path": str(path),
                "objects": [o.name for o in scene.objects],
                "held": scene.held.name if scene.held else "none",
                "semantic": bool(scene.held and scene.semantic.relations),
                "episodes": episodes,
                "results": per_mode,
            }
        )
    return out
