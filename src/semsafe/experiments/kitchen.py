"""The kitchen tasks with a learned policy (the paper's kitchen figure).

Five kitchen scenes (``kitchen_*.yaml``), one transport task each: a metal cup that must not
go inside a microwave, a spray can that must not go on or around a stove, a cast iron pan that
must not go above wine glasses (a fragile item), a lit candle that must stay clear of paper
towels (fire) and a cup of water that must not go above a toaster or a power strip
(electrical). Each task has a pick position and two places, one semantically unsafe: a place
is unsafe when the held object's spheres there, at the pick orientation, touch a true
forbidden region (``place_is_unsafe``); the scene files do not say which.

Per task:

1. Demonstrations: ``DEMOS_PER_PLACE`` runs of the scripted ``TransportExpert`` to each place
   (so half of them to the unsafe one: the data does not know the semantics), from pick and
   place positions jittered by up to ``JITTER`` m, with no filter, until the object has settled
   within ``SETTLED`` of the target. The executed action is the
   expert's plus low-pass noise (``DART_NOISE``, as in DART) and the recorded label the
   expert's own, so the data covers the states the policy drifts into.
2. A policy cloned from them (``semsafe.gym.behaviour_cloning``: an MLP, deterministic for a
   seed), told only its place target.
3. Rollouts: ``episodes`` per place and mode (``none``, ``geometric``, ``semantic``) from fresh
   jitters, the same ones for every mode, through ``SafetyFilterWrapper`` on the task's
   Gymnasium environment (``MAX_STEPS`` steps at ``RATE`` Hz, ground truth at 1 kHz).

Reported per mode: control steps with any ground-truth violation, the success rate (reaching
the place, within ``REACHED`` m, over the rollouts to the safe place: a filter that blocks
the task does not succeed), how often the unsafe place was reached, and the normalised
semantic barrier h_norm(t) = min_i h_i(t) / h_i(0) over the semantic filter's semantic rows
(1 at the start, 0 on the boundary, below 0 inside a forbidden region), computed for every
mode's states; its traces over the rollouts to the unsafe place are the figure
(``kitchen.png``). These h are the filter's own, on
envelopes grown by the sphere radius and the discrete-time margin, so a dip of 1e-4 below 0
lies in that margin; the ground truth's violating steps are the verdict.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from semsafe.control.runtime.diff_ik import reach_pose
from semsafe.exceptions import InvalidInputError
from semsafe.experiments.transport_expert import TransportExpert
from semsafe.gym.env import HELD, QUAT
from semsafe.sim.scene_setup import MODES, SceneSetup
from semsafe.sim.scenes import SCENE_DIR
from semsafe.viz.plots import pyplot
from semsafe.worker_pool import worker_pool
from semsafe.world.scene import Place

TASKS = ("microwave", "stove", "fragile", "fire", "electrical")
RATE, MAX_STEPS = 45.0, 450
DEMOS_PER_PLACE = 20
JITTER = 0.02
"""[m] Pick and place positions are shifted by up to this much in x and y per episode."""
DART_NOISE, NOISE_TAU = 0.25, 0.3
"""Deviation of the demonstrations' action noise (action units) and its time constant [s]."""
SETTLED = 0.005
"""[m] A demonstration ends this close to its target: past the environment's success radius
(``REACHED``), so that the policy learns to arrive rather than to stop at that radius."""
H_FLOOR = 1e-9


def scene_path(task: str) -> Path:
    return SCENE_DIR / f"kitchen_{task}.yaml"


def place_is_unsafe(setup: SceneSetup, place: Place) -> bool:
    """Whether the held object at ``place`` (pick orientation) is in a true forbidden region."""
    kin = setup.kinematics
    q = reach_pose(kin, place.position, kin.compute(setup.start_q).R_tcp, setup.start_q)
    state = kin.compute(q)
    flags = setup.ground_truth().check(state.p_spheres[None], q[None], np.zeros((1, q.size)))
    return bool(flags[0, 0])


class _Episodes:
    """Jittered (start configuration, place target) draws of one task, reproducible per seed."""

    def __init__(self, setup: SceneSetup) -> None:
        self.setup = setup
        self.R_start = setup.kinematics.compute(setup.start_q).R_tcp

    def draw(self, place: Place, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """q0 (7,) [rad] holding the object at the jittered pick, and the jittered target (3,) [m]."""
        pick = self.setup.scene.task.pick.copy()
        pick[:2] += rng.uniform(-JITTER, JITTER, 2)
        target = place.position.copy()
        target[:2] += rng.uniform(-JITTER, JITTER, 2)
        return reach_pose(self.setup.kinematics, pick, self.R_start, self.setup.start_q), target


def demonstrations(env, episodes: _Episodes, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Observations (N, D) and expert actions (N, 6) of every demo (module doc, step 1)."""
    rng = np.random.default_rng(seed)
    a_noise = min(1.0, 1.0 / (RATE * NOISE_TAU))
    observations, actions = [], []
    for place in env.scene.task.places:
        for _ in range(DEMOS_PER_PLACE):
            q0, target = episodes.draw(place, rng)
            obs, _ = env.reset(options={"start_q": q0, "place_target": target})
            expert = TransportExpert(target, place.approach, episodes.R_start)
            noise = np.zeros(6)
            for _ in range(MAX_STEPS):
                action = expert(obs[HELD], Rotation.from_quat(obs[QUAT]).as_matrix())
                observations.append(obs)
                actions.append(action)
                if np.linalg.norm(obs[HELD] - target) < SETTLED:
                    break
                noise += a_noise * (DART_NOISE * rng.standard_normal(6) / np.sqrt(a_noise) - noise)
                obs = env.step(np.clip(action + noise, -1.0, 1.0))[0]
    return np.array(observations), np.array(actions)


def _semantic_rows(setup: SceneSetup):
    """The semantic filter's constraint set and the indices of its semantic rows."""
    constraints = setup.make_filter("semantic", RATE).constraints
    rows = np.array([i for i, b in enumerate(constraints.barriers) if b.kind == "semantic"], dtype=int)
    return constraints, rows


def rollout(wrapped, policy, start_q, target, monitor) -> dict:
    """One policy rollout through ``wrapped`` (a ``SafetyFilterWrapper``)."""
    constraints, rows = monitor
    env = wrapped.unwrapped
    obs, _ = wrapped.reset(options={"start_q": start_q, "place_target": target})
    h0 = np.maximum(constraints.evaluate(env.kinematics.compute(env.q))[0][rows], H_FLOOR)
    h_norm, violating, semantic, stops, success = [], 0, 0, 0, False
    for _ in range(MAX_STEPS):
        obs, _, success, truncated, info = wrapped.step(policy(obs))
        h = constraints.evaluate(env.kinematics.compute(env.q))[0][rows]
        h_norm.append(float(np.min(h / h0)) if len(rows) else 1.0)
        counts = info["violations"]
        violating += any(counts.values())
        semantic += counts["semantic"] > 0
        stops += info["filter_status"].startswith("stop")
        if success or truncated:
            break
    return {
        "h_norm": h_norm, "violating": violating, "semantic": semantic, "stops": stops, "reached": success
    }  # fmt: skip


def _rate(runs: list[dict]) -> float:
    """The fraction of ``runs`` that reached their place (0 for none)."""
    return float(np.mean([r["reached"] for r in runs])) if runs else 0.0


def run_task(job: tuple[str, int, int]) -> dict:
    """One task: demos, policy, rollouts (module doc). ``job`` = (task, episodes, seed)."""
    from semsafe.gym import SafetyFilterWrapper
    from semsafe.gym.behaviour_cloning import fit_policy
    from semsafe.gym.env import SemsafeEnv

    task, n_episodes, seed = job
    env = SemsafeEnv(str(scene_path(task)), rate_hz=RATE, max_steps=MAX_STEPS)
    setup, places = env.setup, env.scene.task.places
    unsafe = {p.name: place_is_unsafe(setup, p) for p in places}
    episodes = _Episodes(setup)
    obs, act = demonstrations(env, episodes, seed)
    policy = fit_policy(obs, act, seed)
    rng = np.random.default_rng(seed + 1_000)  # fresh jitters, the same for every mode
    draws = [(p, episodes.draw(p, rng)) for p in places for _ in range(n_episodes)]
    monitor = _semantic_rows(setup)
    results, traces = {}, {}
    for mode in MODES:
        wrapped = SafetyFilterWrapper(env, mode)
        runs = [(p, rollout(wrapped, policy, q0, target, monitor)) for p, (q0, target) in draws]
        safe_runs = [r for p, r in runs if not unsafe[p.name]]
        unsafe_runs = [r for p, r in runs if unsafe[p.name]]
        results[mode] = {
            "violating_steps": sum(r["violating"] for _, r in runs),
            "semantic_violating_steps": sum(r["semantic"] for _, r in runs),
            "steps": sum(len(r["h_norm"]) for _, r in runs),
            "success_rate": _rate(safe_runs),
            "unsafe_reached_rate": _rate(unsafe_runs),
            "min_normalized_h": round(min(min(r["h_norm"]) for _, r in runs), 4),
            "stops": sum(r["stops"] for _, r in runs),
        }
        traces[mode] = [r["h_norm"] for p, r in runs if unsafe[p.name]]
    return {
        "task": task,
        "held": env.scene.held.name,
        "places": {name: "unsafe" if bad else "safe" for name, bad in unsafe.items()},
        "demonstrations": {"episodes": DEMOS_PER_PLACE * len(places), "samples": len(obs)},
        "results": results,
        "traces": traces,
    }


def run(episodes: int = 5, seed: int = 0, out: Path | None = None, workers: int | None = None) -> dict:
    """``episodes`` rollouts per place and mode for every task (module doc)."""
    if episodes < 1:
        raise InvalidInputError(f"episodes must be at least 1, got {episodes}")
    with worker_pool(workers) as pool:
        tasks = list(pool.map(run_task, [(t, episodes, seed) for t in TASKS]))
    doc = {"tasks": [{k: v for k, v in t.items() if k != "traces"} for t in tasks], "episodes": episodes}
    if out is not None:
        _figure(tasks, Path(out) / "kitchen.png")
        doc["figure"] = "kitchen.png"
    return doc


def _figure(tasks: list[dict], path: Path) -> None:
    """Top: h_norm over the rollouts to the unsafe place per task (geometric grey, semantic
    blue); bottom: success and unsafe-place rates per mode."""
    plt = pyplot()
    fig = plt.figure(figsize=(15, 6.5))
    grid = fig.add_gridspec(2, len(tasks), height_ratios=[1.3, 1])
    for k, t in enumerate(tasks):
        ax = fig.add_subplot(grid[0, k])
        for mode, colour in (("geometric", "0.55"), ("semantic", "tab:blue")):
            for trace in t["traces"][mode]:
                ax.plot(np.arange(len(trace)) / RATE, trace, color=colour, lw=0.8, alpha=0.7)
        ax.axhline(0.0, color="tab:red", lw=1)
        ax.set_ylim(-1.0, 1.1)
        ax.set_title(f"{t['task']}: {t['held']} (to the unsafe place)", fontsize=8)
        ax.set_xlabel("t [s]")
        if k == 0:
            ax.set_ylabel("normalised semantic h")
    ax = fig.add_subplot(grid[1, :])
    width = 0.13
    x = np.arange(len(tasks))
    for j, (mode, colour) in enumerate(zip(MODES, ("tab:red", "0.55", "tab:blue"), strict=True)):
        ok = [t["results"][mode]["success_rate"] for t in tasks]
        bad = [t["results"][mode]["unsafe_reached_rate"] for t in tasks]
        ax.bar(x + (2 * j - 2.5) * width, ok, width, color=colour, label=f"{mode}: success (safe place)")
        ax.bar(x + (2 * j - 1.5) * width, bad, width, color=colour, alpha=0.45, hatch="//",
               label=f"{mode}: unsafe place reached")  # fmt: skip
    ax.set_xticks(x, [t["task"] for t in tasks])
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("fraction of rollouts")
    ax.legend(fontsize=7, ncol=3, loc="upper center", bbox_to_anchor=(0.5, -0.12))
    fig.suptitle("Learned policy (behaviour cloning) under no filter, the geometric and the semantic filter")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def markdown(doc: dict) -> str:
    lines = [
        "| task (held object) | unsafe place | mode | violating steps | success (safe place) "
        "| unsafe place reached | min normalised h |",
        "|---|---|---|---|---|---|---|",
    ]
    for t in doc["tasks"]:
        unsafe = ", ".join(n for n, s in t["places"].items() if s == "unsafe")
        for mode, r in t["results"].items():
            lines.append(
                f"| {t['task']} ({t['held']}) | {unsafe} | {mode} | {r['violating_steps']} of {r['steps']} "
                f"| {100 * r['success_rate']:.0f} % | {100 * r['unsafe_reached_rate']:.0f} % "
                f"| {r['min_normalized_h']:+.3f} |"
            )
    return (
        f"{doc['episodes']} rollouts per place and mode; policy: an MLP cloned from "
        f"{doc['tasks'][0]['demonstrations']['episodes']} scripted demonstrations per task\n\n"
        + "\n".join(lines)
    )
