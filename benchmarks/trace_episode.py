"""Trace one semantic episode as ``semsafe eval`` runs it: why did it violate?

Per filter step in [--from, --to] s: the time [s], the filter's status and detail, sum_j |u_j|
[rad/s] commanded and certified, and the held object's clearance [mm] to its three nearest
true regions (``GroundTruth``; a moving object's name ends in ``*``; < 0: inside). Then the
episode's totals. The map is ``--map-updates`` as in ``semsafe eval`` (live: the scene's truth
every 0.1 s, each update arriving after the declared ``map_updates.TRUTH_LATENCY``, so the trace
does not depend on the machine's speed).

Run: python benchmarks/trace_episode.py SCENE SEED [--from 0] [--to 5] [--duration 5] [--map-updates live]
(SCENE: a scene file, random:N or random-moving:N; SEED: the episode's operator seed, as
``semsafe eval --seed S`` gives its episode e the seed S + e.)
"""

from __future__ import annotations

import argparse

import numpy as np

from semsafe.sim.evaluate import scene_from
from semsafe.sim.ground_truth import GroundTruth
from semsafe.sim.map_updates import TruthUpdates
from semsafe.sim.operators import careless_operator
from semsafe.sim.rollout import Simulation
from semsafe.sim.scene_setup import SceneSetup

RATE_HZ = 45.0
CAMERA_PERIOD = 0.1
"""[s] A live map's update period (``semsafe eval``'s default camera rate, 10 Hz)."""


def nearest_regions(truth: GroundTruth, p_spheres: np.ndarray, t: float, count: int = 3) -> list:
    """(object, relation, clearance [mm]) of the ``count`` true regions nearest the held object
    at time t [s]; ``p_spheres`` (S, 3) [m]."""
    held_p, held_r = p_spheres[truth.held], truth.radii[truth.held]
    moving = {ob.name for ob, _ in truth.moving}
    found = sorted(
        (
            (name + "*" * (name in moving), rel, (box.signed_distance(held_p) - held_r).min())
            for name, rel, box in truth.regions_at(t)
        ),
        key=lambda f: f[2],
    )
    return [(name, rel, round(1000.0 * float(c), 2)) for name, rel, c in found[:count]]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene")
    ap.add_argument("seed", type=int)
    ap.add_argument("--from", dest="t_from", type=float, default=0.0)
    ap.add_argument("--to", dest="t_to", type=float, default=5.0)
    ap.add_argument("--duration", type=float, default=5.0)
    ap.add_argument("--map-updates", choices=("once", "live"), default="live")
    args = ap.parse_args()
    sim = Simulation(SceneSetup(scene_from(args.scene)))
    setup, truth = sim.setup, sim.truth
    operator = careless_operator(setup.scene, args.seed)
    live = args.map_updates == "live"
    filt = setup.make_live_filter("semantic", RATE_HZ) if live else setup.make_filter("semantic", RATE_HZ)
    step = filt.step
    clock = {"t": 0.0}

    def traced(q, u_cmd, *now):
        result = step(q, u_cmd, *now)
        t = now[0] if now else clock["t"]
        clock["t"] += 1.0 / RATE_HZ
        if args.t_from <= t <= args.t_to:
            p = setup.kinematics.compute(q).p_spheres
            print(
                f"{t:7.3f} {result.status.value:10s} |u_cmd|_1 {np.abs(u_cmd).sum():5.2f} "
                f"|u|_1 {np.abs(result.u_cert).sum():5.2f} {nearest_regions(truth, p, t)} "
                f"{result.detail[:240]}"
            )
        return result

    filt.step = traced
    updates = TruthUpdates(setup.scene, CAMERA_PERIOD) if live else None
    res = sim.run(operator, filt, RATE_HZ, args.duration, updates=updates)
    print(
        f"violating ms {res.violating_steps} {res.per_kind}, outpaced steps {res.outpaced_steps}, "
        f"recovering steps {res.recovering_steps}, stops {res.stops}"
    )


if __name__ == "__main__":
    main()
