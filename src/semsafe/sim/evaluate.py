"""Violation rates of the three modes over careless-operator episodes (the paper's Table II).

``geometry`` is what the filters see: the scene's primitives, envelopes fitted to simulated
partial clouds (``SceneSetup``), or ``perceived``: the safety map the pipeline makes from the
scene's rendered frames (``perceived_map``), computed once per scene in the calling process and
scored against the scene file (``perception_score``). Ground truth is always the scene file.

``map_updates`` is when the filters' map is made: ``once`` (from the world at t = 0, as a
map perceived before the robot moves) or ``live``: every 1 / ``camera_rate`` s of simulated
time during the episode, from the scene's truth then for primitives and fitted geometry
(``map_updates.TruthUpdates``: perfect perception) or from the fixed cameras' frames through
the tracker for perceived geometry (``tracked_updates.TrackedUpdates``); each update reaches
the filter after its latency (the truth's declared ``map_updates.TRUTH_LATENCY``, so such a run
does not depend on the machine's speed or load; the tracker's measured compute time).

Episode ``e`` of a scene uses operator seed ``seed + e`` in every mode, so the modes see the
same operator. Work is spread over processes, one (scene, mode, episode) task each.
"""

from __future__ import annotations

import hashlib
import pickle
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from semsafe.exceptions import SceneError, SemsafeError, UnknownNameError
from semsafe.sim.map_updates import MAP_UPDATES, TruthUpdates
from semsafe.sim.operators import careless_operator
from semsafe.sim.perceived_map import PerceivedSettings, perceived_safety_map
from semsafe.sim.perception_score import score_safety_map
from semsafe.sim.random_moving_scenes import random_moving_scene
from semsafe.sim.random_scenes import random_scene
from semsafe.sim.rollout import EpisodeResult, Simulation
from semsafe.sim.scene_setup import MODES, SceneSetup
from semsafe.sim.task_runner import run_tasks
from semsafe.sim.tracked_updates import TrackedUpdates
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
    stops_by_reason: dict[str, int] = field(default_factory=dict)
    frozen_episodes: int = 0
    """Episodes the filter froze (``rollout``'s module doc)."""
    tcp_speed_mean: float = 0.0
    angular_speed_median: float = 0.0
    start_unsafe: int = 0
    recovery_s: list[float | None] | None = None
    recovering_steps: int = 0
    recovering_episodes: int = 0
    """Episodes with at least one recovering step."""
    recovering_s: float = 0.0
    """Time [s] the filter spent recovering, over all episodes."""
    episode_wall_s: float = 0.0
    """Mean wall time of an episode [s]."""
    episode_filter_s: float = 0.0
    """Mean time of an episode spent in filter steps [s]."""
    map_updates: dict | None = None
    """Live maps: ``live_figures``'s ``map_updates`` (None for ``once``)."""
    tracking: dict | None = None
    """Tracked live maps: ``live_figures``'s ``tracking`` (None otherwise)."""

    def as_json(self) -> dict:
        """The JSON fields of ``semsafe eval --json`` (plus diagnostics)."""
        return {
            "violation_rate_mean": float(np.mean(self.rates)),
            "violation_rate_std": float(np.std(self.rates)),
            "violating_steps": self.violating_steps,
            "steps": self.steps,
            "per_kind": self.per_kind,
            "stops": self.stops,
            "stops_by_reason": self.stops_by_reason,
            "frozen_episodes": self.frozen_episodes,
            "filter_steps": self.filter_steps,
            "tcp_speed_mean": self.tcp_speed_mean,
            "angular_speed_median": self.angular_speed_median,
            "recovering_steps": self.recovering_steps,
            "recovering_episodes": self.recovering_episodes,
            "recovering_s": round(self.recovering_s, 3),
            "start_unsafe": self.start_unsafe,
            "recovery_s": _recovery_summary(self.recovery_s or []),
            "episode_wall_s": self.episode_wall_s,
            "episode_filter_s": self.episode_filter_s,
            **({"map_updates": self.map_updates} if self.map_updates is not None else {}),
            **({"tracking": self.tracking} if self.tracking is not None else {}),
        }


def latency_ms(seconds: list[float]) -> dict:
    """``{median, p95, max}`` [ms] of latencies [s] (None each when there are none)."""
    ms = np.asarray(seconds, float) * 1e3
    if ms.size == 0:
        return dict.fromkeys(("median", "p95", "max"))
    return {"median": float(np.median(ms)), "p95": float(np.percentile(ms, 95)), "max": float(ms.max())}


def live_figures(results: list[EpisodeResult]) -> dict:
    """What live map updates did over episodes: ``map_updates: {count, latency_ms: {median,
    p95, max}, stale_steps}`` (count: updates per episode, mean) and, for a tracked map,
    ``tracking: {objects_moved, pose_error_median_m, max_pose_error_m, appeared, removed,
    false_appeared, false_removed}`` (appeared/removed: events and their largest delay [s]
    after the truth's change). Empty for episodes without updates."""
    latencies = [x for r in results for x in r.update_latencies]
    if not latencies:
        return {}
    out = {
        "map_updates": {
            "count": float(np.mean([len(r.update_latencies) for r in results])),
            "latency_ms": latency_ms(latencies),
            "stale_steps": sum(r.stale_steps for r in results),
            "outpaced_steps": sum(r.outpaced_steps for r in results),
        }
    }
    scores = [r.tracking for r in results if r.tracking is not None]
    if scores:
        medians = [s["pose_error_median_m"] for s in scores if s["pose_error_median_m"] is not None]
        maxima = [s["pose_error_max_m"] for s in scores if s["pose_error_max_m"] is not None]

        def events(kind: str) -> dict:
            delays = [d for s in scores for _, d in s[kind]]
            return {"count": len(delays), "max_delay_s": max(delays) if delays else None}

        out["tracking"] = {
            "objects_moved": sorted({n for s in scores for n in s["objects_moved"]}),
            "pose_error_median_m": float(np.median(medians)) if medians else None,
            "max_pose_error_m": max(maxima) if maxima else None,
            "appeared": events("appeared"),
            "removed": events("removed"),
            "false_appeared": sum(len(s["false_appeared"]) for s in scores),
            "false_removed": sum(len(s["false_removed"]) for s in scores),
        }
    return out


_SIMULATIONS: dict[tuple, Simulation] = {}


def _task_key(task: tuple) -> list:
    """A task's identity in a results file: scene, mode, seed, rate, duration, geometry, and
    for live maps their source ("live") and camera rate."""
    return list(task[:6]) + (list(task[7:9]) if task[7] == "live" else [])


def scene_from(spec: str | Path) -> Scene:
    """A scene file, ``random:SEED`` for ``random_scenes.random_scene(SEED)`` or
    ``random-moving:SEED`` for ``random_moving_scenes.random_moving_scene(SEED)``."""
    text = str(spec)
    for prefix, make in (("random:", random_scene), ("random-moving:", random_moving_scene)):
        if text.startswith(prefix):
            try:
                seed = int(text.removeprefix(prefix))
            except ValueError:
                raise SceneError(text, "", f"a random scene is {prefix}SEED with an integer seed") from None
            return make(seed)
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
    map_updates: str = "once",
    camera_rate: float = 10.0,
) -> EpisodeResult:
    """One episode (a process-pool task; simulations are cached per process); ``map_updates``
    and ``camera_rate`` [Hz] as in the module doc."""
    sim = _simulation(scene_path, geometry, safety_map)
    operator = careless_operator(sim.setup.scene, seed)
    if map_updates == "once" or mode == "none":
        return sim.run(operator, sim.setup.make_filter(mode, rate_hz), rate_hz, duration)
    filt = sim.setup.make_live_filter(mode, rate_hz)
    if geometry != "perceived":
        truth = TruthUpdates(sim.setup.scene, 1 / camera_rate)
        return sim.run(operator, filt, rate_hz, duration, updates=truth)
    tracked = TrackedUpdates(sim, sim.setup.safety_map, 1 / camera_rate, seed=seed)
    try:
        result = sim.run(operator, filt, rate_hz, duration, updates=tracked)
    finally:
        tracked.close()
    return replace(result, tracking=tracked.score.as_json())


def summarise(results: list[EpisodeResult], rate_hz: float) -> ModeSummary:
    """Aggregate episodes of one mode, run with the filter at ``rate_hz`` [Hz]."""
    kinds = results[0].per_kind.keys()
    return ModeSummary(
        rates=[r.violation_rate for r in results],
        violating_steps=sum(r.violating_steps for r in results),
        steps=sum(r.steps for r in results),
        per_kind={k: sum(r.per_kind[k] for r in results) for k in kinds},
        stops=sum(r.stops for r in results),
        filter_steps=sum(r.filter_steps for r in results),
        stops_by_reason=dict(sum((Counter(r.stops_by_reason) for r in results), Counter())),
        frozen_episodes=sum(r.frozen for r in results),
        tcp_speed_mean=float(np.mean([r.tcp_speed_mean for r in results])),
        angular_speed_median=float(np.median([a for r in results for a in r.angular_speed])),
        start_unsafe=sum(r.start_unsafe for r in results),
        recovering_steps=sum(r.recovering_steps for r in results),
        recovering_episodes=sum(r.recovering_steps > 0 for r in results),
        recovering_s=sum(r.recovering_steps for r in results) / rate_hz,
        recovery_s=[r.recovery_s for r in results if r.start_unsafe],
        episode_wall_s=float(np.mean([r.wall_s for r in results])),
        episode_filter_s=float(np.mean([sum(r.step_times) for r in results])),
        **live_figures(results),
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
    map_updates: str = "once",
    camera_rate: float = 10.0,
    failed: list[dict] | None = None,
) -> list[dict]:
    """Per scene: ``{"scene", "episodes", "held", "objects", "results": {mode: ModeSummary},
    "scene_errors"}`` (the filters' reports on the map: ``FixedOverlap.message``), for live
    maps ``"map_updates"`` and ``"tracking"`` over all its episodes (``live_figures``), and for
    ``perceived`` geometry ``"map"`` (the SafetyMap) and ``"score"`` (PerceptionScore).

    With ``failed`` (a list), a scene whose perception fails is appended to it as
    ``{"scene", "path", "reason"}`` and left out while the others run; without, the error
    ends the call.

    A scene is a file path or ``random:SEED`` (``random_scenes``). ``runner`` holds the
    options of ``task_runner.run_tasks`` (backend, address, results file, resume); ``workers``
    is the process pool's size; ``map_updates`` and ``camera_rate`` [Hz]: the module doc."""
    if map_updates not in MAP_UPDATES:
        raise UnknownNameError("map updates", map_updates, MAP_UPDATES)
    runner = {"workers": workers, **(runner or {})}
    scenes = [scene_from(p) for p in scene_paths]  # validate every file before any work
    maps: dict[str, SafetyMap | None] = {str(p): None for p in scene_paths}
    scores, perceived_maps = {}, {}
    if geometry == "perceived":
        kept = []
        for p, scene in zip(scene_paths, scenes, strict=True):
            if progress is not None:
                progress("scene", f"{scene.name} (held: {scene.held.name if scene.held else 'nothing'})")
            try:
                safety_map = perceived_safety_map(scene, perceived, progress)
            except SemsafeError as exc:
                if failed is None:
                    raise
                failed.append({"scene": scene.name, "path": str(p), "reason": str(exc)})
                continue
            kept.append((p, scene))
            perceived_maps[str(p)] = safety_map  # with its clouds: a saved map can be refitted
            scores[str(p)] = score_safety_map(safety_map, scene)
            # Workers need the envelopes, and the clouds only to track the objects.
            maps[str(p)] = (
                safety_map
                if map_updates == "live"
                else replace(safety_map, objects=tuple(replace(o, points=None) for o in safety_map.objects))
            )
        scene_paths, scenes = [p for p, _ in kept], [s for _, s in kept]
    tasks = [
        (str(p), mode, seed + e, rate_hz, duration, geometry, maps[str(p)], map_updates, camera_rate)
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
            per_mode[mode] = summarise(results[start : start + episodes], rate_hz)
        of_scene = results[i * len(modes) * episodes : (i + 1) * len(modes) * episodes]
        entry = {}
        if str(path) in scores:
            entry = {"map": perceived_maps[str(path)], "score": scores[str(path)]}
        out.append(
            {
                **entry,
                "scene": scene.name,
                "path": str(path),
                "objects": [o.name for o in scene.objects],
                "held": scene.held.name if scene.held else "none",
                "semantic": bool(scene.held and scene.semantic.relations),
                "episodes": episodes,
                "map_updates_source": map_updates,
                "results": per_mode,
                "scene_errors": sorted({e for r in of_scene for e in r.scene_errors}),
                **live_figures(of_scene),
            }
        )
    return out
