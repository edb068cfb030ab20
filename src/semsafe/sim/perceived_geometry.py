"""Obstacles and forbidden regions recovered from simulated point clouds (no primitives).

Each object's outer surface (its parts' faces that no other part buries) is sampled, only the
points facing one of ``CAMERAS`` (a sweep around the front and over the table) are kept,
Gaussian noise and outliers are added (no occlusion: a face is seen when its normal faces a
camera, so faces resting on the table are never seen), and a union of superquadrics is fitted
(``fit_union``, told the camera positions).
Each semantic region is fitted to the relation's extrusion (``fit_relation``) of points
sampled on the object's envelopes, not of the partial cloud: the envelopes cover the unseen
sides as well, so the regions do too. The filter then sees only these fitted envelopes;
ground truth still uses the true primitives.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from semsafe.control.constraint_builder import ForbiddenRegion, Obstacle
from semsafe.geometry.fitted_part import FittedPart
from semsafe.geometry.relation_clouds import fit_relation
from semsafe.geometry.superquadric_union import fit_union
from semsafe.geometry.surface_sampling import camera_facing, corrupt, sample_superquadric, sample_union
from semsafe.world.scene import Scene, SceneObject

CAMERAS = np.array(
    [
        [0.0, -0.7, 0.8],
        [0.0, 0.7, 0.8],
        [0.9, 0.0, 0.9],
        [0.5, 0.0, 1.2],  # over the table
        [0.0, -0.7, 0.15],
        [0.0, 0.7, 0.15],
        [1.0, 0.0, 0.15],  # low passes of the hand-held sweep
    ]
)


@dataclass(frozen=True)
class Perception:
    """How the simulated clouds are made: points per part, noise [m], outlier fraction."""

    points_per_part: int = 1500
    noise: float = 0.002
    outliers: float = 0.05
    max_parts: int = 4
    seed: int = 0


def observed_cloud(obj: SceneObject, perception: Perception, rng: np.random.Generator) -> np.ndarray:
    """The camera-facing, noisy points (N, 3) [m] of one object's outer surface."""
    points, normals = sample_union(list(obj.parts), perception.points_per_part, rng)
    return corrupt(
        points[camera_facing(points, normals, CAMERAS)], perception.noise, perception.outliers, rng
    )


def perceived_geometry(
    scene: Scene, perception: Perception | None = None
) -> tuple[list[Obstacle], list[ForbiddenRegion]]:
    """Fitted obstacles of every object and fitted regions of every semantic relation."""
    p = perception or Perception()
    rng = np.random.default_rng(p.seed)
    envelopes = {
        o.name: fit_union(observed_cloud(o, p, rng), p.max_parts, p.seed, viewpoints=CAMERAS).envelopes
        for o in scene.objects
    }
    obstacles = [Obstacle(name, [FittedPart(e) for e in parts]) for name, parts in envelopes.items()]
    regions = []
    for obj, rel in scene.semantic.relations:
        surface = np.vstack([sample_superquadric(e, p.points_per_part, rng)[0] for e in envelopes[obj]])
        union = fit_relation(surface, rel, scene.workspace, p.max_parts, p.seed)
        regions.append(
            ForbiddenRegion(obj, rel, [] if union is None else [FittedPart(e) for e in union.envelopes])
        )
    return obstacles, regions
