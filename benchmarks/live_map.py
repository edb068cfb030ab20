"""A live map's latency on the 17-object desk with two objects moving (target: p95 <= 100 ms).

The scene ``moving_cluttered_desk`` (the laptop slid and turned from 1 to 4 s, the phone from 2
to 3.5 s) is perceived once from the simulated sweep (16 views, 640 x 480), then one careless-
operator episode runs with the semantic live filter at ``--rate`` Hz and the two fixed cameras
(640 x 480, the arm in view) captured at ``--camera-rate`` Hz feeding the tracker
(``sim.tracked_updates``). Printed (ms): the latency of each update, from the frames' capture to
their rows installed in the filter (tracker compute + waiting for the next control step + the
rows' build), its parts, and the filter's step time: steps that install an update, the other
steps while some object is moving, while none is, and a static filter's steps on the same states
(the map of t = 0, today's path). Rendering is the cameras', not counted.

Run: MUJOCO_GL=egl python benchmarks/live_map.py [--seed 0] [--duration 10]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from semsafe.sim.operators import careless_operator
from semsafe.sim.perceived_map import perceived_safety_map
from semsafe.sim.rollout import Simulation
from semsafe.sim.scene_setup import SceneSetup
from semsafe.sim.scenes import SCENE_DIR
from semsafe.sim.tracked_updates import TrackedUpdates
from semsafe.world.scene import load_scene


def figures(name: str, seconds: list[float]) -> str:
    ms = np.asarray(seconds) * 1e3
    if ms.size == 0:
        return f"{name:34s} (none)"
    return (
        f"{name:34s} n {ms.size:5d}  median {np.median(ms):7.2f}  p95 {np.percentile(ms, 95):7.2f}  "
        f"max {ms.max():7.2f}"
    )


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seed", type=int, default=0, help="the careless operator's seed")
    parser.add_argument("--duration", type=float, default=10.0, help="episode length [s]")
    parser.add_argument("--rate", type=float, default=45.0, help="filter rate [Hz]")
    parser.add_argument("--camera-rate", type=float, default=10.0, help="map updates per second [Hz]")
    args = parser.parse_args()

    scene = load_scene(SCENE_DIR / "moving_cluttered_desk.yaml")
    t0 = time.perf_counter()
    first = perceived_safety_map(scene)
    print(f"perceived map of t = 0: {len(first.objects)} objects in {time.perf_counter() - t0:.1f} s")
    setup = SceneSetup(scene, geometry="perceived", safety_map=first)
    sim = Simulation(setup)
    live = setup.make_live_filter("semantic", args.rate)
    static = setup.make_filter("semantic", args.rate)
    tracked = TrackedUpdates(sim, first, 1.0 / args.camera_rate, seed=args.seed)
    compute: list[float] = []
    capture = tracked.capture

    def timed_capture(sim_, t):
        safety_map, seconds = capture(sim_, t)
        compute.append(seconds)
        return safety_map, seconds

    tracked.capture = timed_capture
    swap_steps, moving_steps, rest_steps, static_steps = [], [], [], []
    step = live.step

    def timed_step(q, u_cmd, now):
        swaps = live.swaps
        static.R_des = live.filter.R_des
        static_steps.append(static.step(q, u_cmd).step_time)
        result = step(q, u_cmd, now)
        if live.swaps != swaps:
            swap_steps.append(result.step_time)
        elif any(o.moving for o in live.map.objects):
            moving_steps.append(result.step_time)
        else:
            rest_steps.append(result.step_time)
        return result

    live.step = timed_step
    try:
        result = sim.run(careless_operator(scene, args.seed), live, args.rate, args.duration, updates=tracked)
    finally:
        tracked.close()
    print(
        f"episode: {result.violating_steps} violating steps of {result.steps}, {result.stops} stops, "
        f"{result.outpaced_steps} outpaced, {result.stale_steps} stale of {result.filter_steps} filter "
        f"steps; tracked: {sorted(tracked.score.moved)} moved, pose error median "
        f"{np.median(tracked.score.pose_errors) * 100:.2f} cm"
    )
    print("milliseconds:")
    print(figures("update latency (capture -> rows)", result.update_latencies))
    print(figures("  tracker compute", compute))
    print(figures("  rows' build", live.build_seconds))
    print(figures("step installing an update", swap_steps))
    print(figures("step, some object moving", moving_steps))
    print(figures("step, nothing moving", rest_steps))
    print(figures("static filter step (map of t = 0)", static_steps))


if __name__ == "__main__":
    main()
