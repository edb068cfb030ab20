"""Violation rates of the three modes over careless-operator episodes (the paper's Table II).

``geometry`` is what the filters see: the scene's primitives, envelopes fitted to simulated
partial clouds (``SceneSetup``), or ``perceived``: the safety map the pipeline makes from the
scene's rendered frames (``perceived_map``), computed once per scene in the calling process and
scored against the scene file (``perception_score``). Ground truth is always the scene file.

Episode ``e`` of a scene uses operator seed ``seed + e`` in every mode, so the modes see the
same operator. Work is spread over processes, one (scene, mode, episode) task each.
"""

from __future__ import annotations

import hashlib
import pickle
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from semsafe.exceptions import SceneError
from semsafe.sim.operators import careless_operator
from semsafe.sim.perceived_map import PerceivedSettings, perceived_safety_map
from semsafe.sim.perception_score import score_safety_map
from semsafe.sim.random_scenes import random_scene
from semsafe.sim.rollout import EpisodeResult, Simulation
from semsafe.sim.scene_setup import MODES, SceneSetup
from semsafe.sim.task_runner import run_tasks
from semsafe.world.safety_map import SafetyMap
from semsafe.world.scene import Scene, load_scene


def _recovery_summary(times: list[float | None]) -> dict | None:
    """Median and max time to safe [s] of the episodes that started unsafe (None when none did);
    ``unrecovered`` counts those that never became safe."""
    if not times:
        return None
    done = [t for t in times if t is not None]
    return {
        "median": float(np.median(done)) if done else None,
        "max": float(np.max(done)) if done else None,
        "unrecovered": len(times) - len(done),
    }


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
    start_unsafe: int = 0
    recovery_s: list[float | None] | None = None
    recovering_steps: int = 0
    episode_wall_s: float = 0.0
    """Mean wall time of an episode [s]."""
    episode_filter_s: float = 0.0
    """Mean time of an episode spent in filter steps [s]."""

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
            "recovering_steps": self.recovering_steps,
            "start_unsafe": self.start_unsafe,
            "recovery_s": _recovery_summary(self.recovery_s or []),
            "episode_wall_s": self.episode_wall_s,
            "episode_filter_s": self.episode_filter_s,
        }


_SIMULATIONS: dict[tuple, Simulation] = {}


def _task_key(task: tuple) -> list:
    """A task's identity in a results file: scene, mode, seed, rate, duration, geometry."""
    return list(task[:6])


def scene_from(spec: str | Path) -> Scene:
    """A scene file, or ``random:SEED`` for ``random_scenes.random_scene(SEED)``."""
    text = str(spec)
    if text.startswith("random:"):
        try:
            seed = int(text.removeprefix("random:"))
        except ValueError:
            raise SceneError(text, "", "a random scene is random:SEED with an integer seed") from None
        return random_scene(seed)
    return load_scene(text)


def _simulation(scene_path: str, geometry: str, safety_map: SafetyMap | None) -> Simulation:
    digest = hashlib.sha1(pickle.dumps(safety_map)).hexdigest() if safety_map is not None else ""
    key = (scene_path, geometry, digest)
    if key not in _SIMULATIONS:
        setup = SceneSetup(scene_from(scene_path), geometry=geometry, safety_map=safety_map)
        _SIMULATIONS[key] = Simulation(setup)
    return _SIMULATIONS[key]


def run_task(
    scene_path: str,
    mode: str,
    seed: int,
    rate_hz: float,
    duration: float,
    geometry: str = "primitives",
    safety_map: SafetyMap | None = None,
) -> EpisodeResult:
    """One episode (a process-pool task; simulations are cached per process)."""
    sim = _simulation(scene_path, geometry, safety_map)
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
        start_unsafe=sum(r.start_unsafe for r in results),
        recovering_steps=sum(r.recovering_steps for r in results),
        recovery_s=[r.recovery_s for r in results if r.start_unsafe],
        episode_wall_s=float(np.mean([r.wall_s for r in results])),
        episode_filter_s=float(np.mean([sum(r.step_times) for r in results])),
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
    perceived: PerceivedSettings | None = None,
    progress: Callable[[str, str], None] | None = None,
    runner: dict | None = None,
) -> list[dict]:
    """Per scene: ``{"scene", "episodes", "held", "objects", "results": {mode: ModeSummary}}``,
    and for ``perceived`` geometry ``"map"`` (the SafetyMap) and ``"score"`` (PerceptionScore).

    A scene is a file path or ``random:SEED`` (``random_scenes``). ``runner`` holds the
    options of ``task_runner.run_tasks`` (backend, address, results file, resume); ``workers``
    is the process pool's size."""
    runner = {"workers": workers, **(runner or {})}
    scenes = [scene_from(p) for p in scene_paths]  # validate every file before any work
    maps: dict[str, SafetyMap | None] = {str(p): None for p in scene_paths}
    scores = {}
    if geometry == "perceived":
        for p, scene in zip(scene_paths, scenes, strict=True):
            if progress is not None:
                progress("scene", f"{scene.name} (held: {scene.held.name if scene.held else 'nothing'})")
            safety_map = perceived_safety_map(scene, perceived, progress)
            scores[str(p)] = score_safety_map(safety_map, scene)
            # Workers need the envelopes, not the clouds.
            maps[str(p)] = replace(
                safety_map, objects=tuple(replace(o, points=None) for o in safety_map.objects)
            )
    tasks = [
        (str(p), mode, seed + e, rate_hz, duration, geometry, maps[str(p)])
        for p in scene_paths
        for mode in modes
        for e in range(episodes)
    ]
    results = run_tasks(run_task, tasks, key=_task_key, **runner)
    out = []
    for i, (path, scene) in enumerate(zip(scene_paths, scenes, strict=True)):
        per_mode = {}
        for j, mode in enumerate(modes):
            start = (i * len(modes) + j) * episodes
            per_mode[mode] = summarise(results[start : start + episodes])
        entry = {}
        if str(path) in scores:
            entry = {"map": maps[str(path)], "score": scores[str(path)]}
        out.append(
            {
                **entry,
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
