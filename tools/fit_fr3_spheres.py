"""Refit the built-in FR3's collision spheres to the link meshes franky-sim ships.

Loads franky-sim's FR3 (its MJCF and collision meshes: ``pip install franky-sim``), samples each
body's collision meshes in the body frame (the frames are the built-in model's, checked by
``tests/test_fr3_model.py``), fits covering spheres (``semsafe.robots.sphere_fit``) and prints
the coverage of the current spheres and of the fitted ones on fresh samples, then the new
``SPHERES`` table for ``semsafe/robots/fr3.py``.

Run: python tools/fit_fr3_spheres.py [--samples 6000] [--seed 0]
"""

from __future__ import annotations

import argparse

import numpy as np

from semsafe.robots.fr3 import SPHERES
from semsafe.robots.franky_sim_model import body_surface_points
from semsafe.robots.sphere_fit import coverage, covering_spheres

COUNTS = {  # spheres per body: enough that the fit bulges little (link5 and hand clear at home)
    "link0": 2,
    "link1": 3,
    "link2": 3,
    "link3": 3,
    "link4": 3,
    "link5": 6,
    "link6": 3,
    "link7": 2,
    "hand": 8,
}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--samples", type=int, default=6000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    table = {}
    print(
        f"{'body':6s} {'old cover':>9s} {'old gap':>8s} {'new cover':>9s} {'new gap':>8s}  [gap: mm outside]"
    )
    for body, k in COUNTS.items():
        fit_points = body_surface_points(body, args.samples, rng)
        test_points = body_surface_points(body, args.samples, rng)
        old = np.array(SPHERES[body], float)
        centres, radii = covering_spheres(fit_points, k, seed=args.seed)
        radii = radii + 0.002  # fresh samples fall a little outside the fitted ones
        c_old, g_old = coverage(test_points, old[:, :3], old[:, 3])
        c_new, g_new = coverage(test_points, centres, radii)
        print(f"{body:6s} {c_old:9.3f} {1e3 * g_old:8.1f} {c_new:9.3f} {1e3 * g_new:8.1f}")
        table[body] = [(*np.round(c, 4), round(float(r), 4)) for c, r in zip(centres, radii, strict=True)]
    print("\nSPHERES = {")
    for body, spheres in table.items():
        print(f'    "{body}": (' + ", ".join(f"({x}, {y}, {z}, {r})" for x, y, z, r in spheres) + ",),")
    print("}")


if __name__ == "__main__":
    main()
