"""Seeded one-camera clouds of resting objects: the cases envelopes are judged on.

``resting_object`` draws an object of one of ``KINDS`` (3-30 cm), resting on the table z = 0
with a random heading; ``single_view_case`` a camera 0.5-0.9 m away at 35-60 degrees elevation
looking at it, and the cloud it sees: the true surface above the table (a segmenter cuts the
table's own points) facing the camera, ``points`` of it, with Gaussian ``noise`` [m] and
``outliers`` (a fraction, uniform in the padded bounding box). For a convex object, facing the
camera is being seen (nothing else hides it). Used by ``benchmarks/superquadric_fit.py`` and
the tests.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from semsafe.geometry.shapes.primitives import Primitive
from semsafe.geometry.shapes.superquadric import Superquadric
from semsafe.geometry.shapes.surface_sampling import camera_facing, corrupt, sample_union

KINDS = (
    "box",
    "upright cylinder",
    "lying cylinder",
    "ellipsoid",
    "rounded box",
    "small cube",
    "book",
    "sphere",
)
TABLE_CUT = 1e-3
"""[m] Points this close to the table are the table's (the segmenter drops them)."""


@dataclass(frozen=True)
class SingleViewCase:
    """One object, the camera and what it sees.

    Attributes:
        part: The true solid.
        volume: Its volume [m^3].
        camera: The camera position (1, 3) [m].
        cloud: What the camera sees (N, 3) [m], noise and outliers included.
        truth: The true surface above the table (M, 3) [m], densely sampled.
    """

    part: Primitive | Superquadric
    volume: float
    camera: np.ndarray
    cloud: np.ndarray
    truth: np.ndarray


def resting_object(kind: str, rng: np.random.Generator) -> tuple[Primitive | Superquadric, float]:
    """(solid, volume [m^3]) of a ``kind`` (one of KINDS) resting on z = 0 (module doc)."""
    yaw = Rotation.from_euler("z", rng.uniform(-np.pi, np.pi)).as_matrix()
    if kind in ("box", "small cube", "book"):
        size = {
            "box": lambda: rng.uniform(0.03, 0.3, 3),
            "small cube": lambda: np.full(3, rng.uniform(0.03, 0.05)),
            "book": lambda: np.array(
                [rng.uniform(0.15, 0.3), rng.uniform(0.12, 0.22), rng.uniform(0.015, 0.05)]
            ),
        }[kind]()
        return Primitive("box", tuple(size), np.array([0.0, 0.0, size[2] / 2]), yaw), float(np.prod(size))
    if kind == "upright cylinder":
        r, h = rng.uniform(0.015, 0.08), rng.uniform(0.03, 0.3)
        return Primitive("cylinder", (r, h), np.array([0.0, 0.0, h / 2]), yaw), float(np.pi * r * r * h)
    if kind == "lying cylinder":
        r, h = rng.uniform(0.015, 0.06), rng.uniform(0.05, 0.3)
        lying = yaw @ Rotation.from_euler("x", np.pi / 2).as_matrix()
        return Primitive("cylinder", (r, h), np.array([0.0, 0.0, r]), lying), float(np.pi * r * r * h)
    if kind == "sphere":
        r = rng.uniform(0.015, 0.15)
        return Primitive("sphere", (r,), np.array([0.0, 0.0, r]), np.eye(3)), float(4 / 3 * np.pi * r**3)
    if kind not in ("ellipsoid", "rounded box"):
        raise ValueError(f"unknown kind {kind!r}; valid: {', '.join(KINDS)}")
    a = rng.uniform(0.015, 0.15, 3)
    eps = (1.0, 1.0) if kind == "ellipsoid" else (0.3, 0.3)
    sq = Superquadric(np.array([0.0, 0.0, a[2]]), yaw, a, np.array(eps))
    return sq, sq.volume()


def single_view_case(
    kind: str, noise: float, seed: int, points: int = 2000, outliers: float = 0.05
) -> SingleViewCase:
    """The seeded case of ``kind`` at ``noise`` [m] (module doc)."""
    rng = np.random.default_rng(seed)
    part, volume = resting_object(kind, rng)
    distance, elevation = rng.uniform(0.5, 0.9), np.radians(rng.uniform(35.0, 60.0))
    azimuth = rng.uniform(-np.pi, np.pi)
    camera = distance * np.array(
        [[np.cos(elevation) * np.cos(azimuth), np.cos(elevation) * np.sin(azimuth), np.sin(elevation)]]
    )
    surface, normals = sample_union([part], 40_000, rng)
    above = surface[:, 2] > TABLE_CUT
    seen = surface[above & camera_facing(surface, normals, camera)]
    seen = seen[rng.choice(len(seen), min(points, len(seen)), replace=False)]
    return SingleViewCase(part, volume, camera, corrupt(seen, noise, outliers, rng), surface[above])
