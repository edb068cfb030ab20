"""The three random scenes that froze (issue 34), as the generator drew them before it kept
objects clear of the robot's base, run with today's filter.

``random_9590``, ``random_10642`` and ``random_10858`` each put a laptop's envelope over a
sphere of the FR3's base (link0): a row no joint can change, which used to stop every step of
every episode. The old draws are reproduced by turning the generator's base check off; each
scene prints the filter's one-line report, then its episodes' stops, violating steps, frozen
episodes and mean TCP speed [m/s] (the arm moves), and which objects today's generator draws
for the seed instead.

Run: python benchmarks/base_overlap_scenes.py [--episodes 5] [--duration 5] [--seed 9090]
"""

from __future__ import annotations

import argparse
from unittest import mock

from semsafe.control.barriers import fixed_spheres
from semsafe.sim import random_scenes
from semsafe.sim.operators import careless_operator
from semsafe.sim.rollout import Simulation
from semsafe.sim.scene_setup import SceneSetup

SEEDS = (9590, 10642, 10858)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--duration", type=float, default=5.0, help="[s] per episode")
    parser.add_argument("--seed", type=int, default=9090, help="the operator's first seed")
    args = parser.parse_args()
    with mock.patch.object(fixed_spheres, "fixed_overlaps", lambda *a, **k: ()):
        old = {seed: random_scenes.random_scene(seed) for seed in SEEDS}
    for seed, scene in old.items():
        setup = SceneSetup(scene)
        sim = Simulation(setup)
        parts = [(o.name, p) for o in scene.objects for p in o.parts]
        overlaps = fixed_spheres.fixed_overlaps(setup.kinematics, parts, setup.settings.margin.cartesian)
        print(f"{scene.name}: {'; '.join(o.message() for o in overlaps) or 'clear of the base'}")
        stops = violating = frozen = 0
        speeds = []
        for e in range(args.episodes):
            filt = setup.make_filter("semantic", 45.0)
            r = sim.run(careless_operator(scene, args.seed + e), filt, 45.0, args.duration)
            stops, violating, frozen = stops + r.stops, violating + r.violating_steps, frozen + r.frozen
            speeds.append(r.tcp_speed_mean)
        print(
            f"  {args.episodes} episodes x {args.duration:g} s: {stops} stops, {violating} violating steps, "
            f"{frozen} frozen, TCP speed {min(speeds):.3f}-{max(speeds):.3f} m/s"
        )
        print(f"  drawn today: {', '.join(o.name for o in random_scenes.random_scene(seed).objects)}")


if __name__ == "__main__":
    main()
