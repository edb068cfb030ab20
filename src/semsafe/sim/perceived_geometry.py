"""Obstacles and forbidden regions recovered from simulated point clouds (no primitives).

Each object's outer surface (its parts' faces that no other part buries) is sampled, only the
points facing one of ``CAMERAS`` (a sweep around the front and over the table) are kept,
Gaussian noise and outliers are added (no occlusion: a face is seen when its normal faces a
camera, so faces resting on the table are never seen), and a union of superquadrics is fitted
(``fit_cloud``, told the camera positions and the table top, so that the envelopes hold the
space behind the points that no camera saw).
Each semantic region is built in closed form from the object's envelopes
(``envelope_regions``), not from the partial cloud: the envelopes cover the unseen sides as
well, so the regions do too. The filter then sees only these fitted envelopes;
ground truth still uses the true primitives.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from semsafe.geometry.fitting.cloud_envelope import fit_cloud
from semsafe.geometry.shapes.fitted_part import FittedPart
from semsafe.geometry.shapes.surface_sampling import camera_facing, corrupt, sample_union
from semsafe.world.relation_envelopes import relation_envelopes
from semsafe.world.safety_map import GuardedObject, RegionEnvelope, SafetyMap, safety_map_from_scene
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


TABLE_Z = 0.0
"""[m] The table top of every scene file."""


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


def fitted_safety_map(scene: Scene, perception: Perception | None = None) -> SafetyMap:
    """The scene's safety map with fitted envelopes for every object and every region of its
    ``semantic:`` block (module doc)."""
    p = perception or Perception()
    rng = np.random.default_rng(p.seed)
    objects = []
    for o in scene.objects:
        cloud = observed_cloud(o, p, rng)
        fit = fit_cloud(cloud, p.max_parts, p.seed, viewpoints=CAMERAS, support_z=TABLE_Z)
        parts = tuple(FittedPart(e) for e in fit.envelopes)
        objects.append(GuardedObject(o.name, o.name, "scene", 1.0, parts, cloud, len(cloud)))
    by_name = {o.name: o.parts for o in objects}
    ideal = safety_map_from_scene(scene)
    regions = tuple(
        RegionEnvelope(obj, rel, tuple(relation_envelopes(by_name[obj], rel, scene.workspace)))
        for obj, rel in scene.semantic.relations
    )
    provenance = {**ideal.provenance, "geometry": "fitted to simulated partial clouds", "perception": vars(p)}
    return SafetyMap(tuple(objects), scene.held, ideal.context, regions, scene.workspace, provenance)
