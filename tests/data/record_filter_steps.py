"""Record the semantic filter's certified commands on closed-loop states of every shipped scene.

Writes ``filter_steps.npz`` beside this file: per scene, the (q, u_cmd) pairs of careless-
operator episodes at 45 Hz (``cli.bench.record_states``) and what a fresh filter, its
orientation latched at the start, certifies on them in order (u_cert, status). The file is the
reference of ``tests/test_row_pass.py``: regenerate it only for an intended change of outputs.
The commands were replayed with commit 95f638e (the filter before the barrier kinds of
issue 29), on the same states; the kinds give the same commands, bit for bit. Replayed again
(``--replay``: the recorded states kept) for the state's own speed cap (252a4e2): 7 of the
file's commands changed, each one the L1 cap had scaled to sum |u| = 3.947 rad/s (kitchen_stove
6, now 3.95-4.44; kitchen_microwave 1, now 6.86), every status the same (the other commands
the same to 7e-15 rad/s, this machine's rounding).

Run: python tests/data/record_filter_steps.py [--steps N | --replay]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from semsafe.cli.bench import record_states
from semsafe.sim.rollout import Simulation
from semsafe.sim.scene_setup import SceneSetup
from semsafe.sim.scenes import SCENE_DIR
from semsafe.world.scene import load_scene

RATE = 45.0
OUT = Path(__file__).with_name("filter_steps.npz")


def replay(setup: SceneSetup, states: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, list[str]]:
    """(u_cert (T, n), statuses) of a fresh semantic filter stepping through ``states``."""
    filt = setup.make_filter("semantic", RATE)
    filt.latch_orientation(setup.start_q)
    results = [filt.step(q, u) for q, u in states]
    return np.array([r.u_cert for r in results]), [r.status.value for r in results]


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=120)
    parser.add_argument("--replay", action="store_true", help="keep the recorded states, certify them anew")
    args = parser.parse_args()
    before = np.load(OUT) if args.replay else None
    arrays = {}
    paths = sorted(SCENE_DIR.glob("*.yaml"))
    if before is not None:  # the scenes the file holds
        paths = [p for p in paths if f"{p.stem}/q" in before.files]
    for path in paths:
        setup = SceneSetup(load_scene(path))
        if before is None:
            states = record_states(Simulation(setup), RATE, args.steps)
        else:
            states = list(zip(before[f"{path.stem}/q"], before[f"{path.stem}/u_cmd"], strict=True))
        u_cert, statuses = replay(setup, states)
        arrays[f"{path.stem}/q"] = np.array([q for q, _ in states])
        arrays[f"{path.stem}/u_cmd"] = np.array([u for _, u in states])
        arrays[f"{path.stem}/u_cert"] = u_cert
        arrays[f"{path.stem}/status"] = np.array(statuses)
        print(path.stem, len(states), "states,", sorted(set(statuses)))
    np.savez_compressed(OUT, **arrays)
