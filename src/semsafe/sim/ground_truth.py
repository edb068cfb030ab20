"""Ground-truth violations, from the simulator's sphere positions and the true primitives.

Never the filter's envelopes: objects are the scene file's exact boxes, cylinders and spheres
(exact signed distances), forbidden regions the exact boxes of ``semsafe.world.relation_regions``
built from those primitives, the table the plane z = 0. The held object is its covering
spheres (a superset of its true shape, so this check is at least as strict as the true one).

Objects that move, appear or leave (``world.object_motion``) are checked where they are at
each physics step: their parts and their regions are placed at the step's time, and an absent
object is no obstacle and has no region.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from semsafe.geometry.shapes.primitives import Primitive
from semsafe.robots.kinematics import Kinematics
from semsafe.world.scene import Scene, SceneObject

VIOLATION_KINDS = ("semantic", "environment", "self", "limits")
VELOCITY_TOLERANCE = 1e-3
"""Relative slack on joint velocity limits (the simulated velocity loop's overshoot)."""


def touches(solid: Primitive, p_spheres: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Whether some sphere of each sample reaches into ``solid``: bool (T,), from centres
    (T, S, 3) [m] and radii (S,) [m] (signed distance of a centre < its radius)."""
    distance = solid.signed_distance(p_spheres.reshape(-1, 3)).reshape(len(p_spheres), -1)
    return (distance < radii).any(axis=1)


@dataclass
class GroundTruth:
    """Everything needed to judge a batch of simulator states.

    Attributes:
        radii: Sphere radii (S,) [m].
        held: Indices of held-object spheres.
        table_checked: Indices of spheres that may not go below the table top.
        self_pairs: (P, 2) sphere index pairs that may not overlap.
        obstacles: (object name, true part) for every part of every object.
        regions: (object, relation, region box) for every semantic region part.
        q_min, q_max, v_max: Joint limits (n,).
        moving: (object, its relations) of every object that moves, appears or leaves, whose
            parts and regions are placed at each step's time (``obstacles`` and ``regions``
            hold only the others).
        scene: The scene the moving objects' regions are computed in.
    """

    radii: np.ndarray
    held: np.ndarray
    table_checked: np.ndarray
    self_pairs: np.ndarray
    obstacles: list[tuple[str, Primitive]]
    regions: list[tuple[str, str, Primitive]]
    q_min: np.ndarray
    q_max: np.ndarray
    v_max: np.ndarray
    z_table: float = 0.0
    moving: list[tuple[SceneObject, list[str]]] = field(default_factory=list)
    scene: Scene | None = None

    def check(
        self, p_spheres: np.ndarray, q: np.ndarray, qd: np.ndarray, times: np.ndarray | None = None
    ) -> np.ndarray:
        """Violation flags (T, 4) in the order of ``VIOLATION_KINDS``.

        Args:
            p_spheres: Sphere centres (T, S, 3) [m].
            q: Joint positions (T, n) [rad].
            qd: Joint velocities (T, n) [rad/s].
            times: The samples' times (T,) [s], where the moving objects are (default 0).
        """
        t = len(p_spheres)
        flags = np.zeros((t, 4), dtype=bool)
        if len(self.held) and self.regions:
            held_p, held_r = p_spheres[:, self.held], self.radii[self.held]
            for _, _, box in self.regions:
                flags[:, 0] |= touches(box, held_p, held_r)
        for _, part in self.obstacles:
            flags[:, 1] |= touches(part, p_spheres, self.radii)
        z = p_spheres[:, self.table_checked, 2] - self.radii[self.table_checked]
        flags[:, 1] |= (z < self.z_table).any(axis=1)
        if len(self.self_pairs):
            i, j = self.self_pairs[:, 0], self.self_pairs[:, 1]
            dist = np.linalg.norm(p_spheres[:, i] - p_spheres[:, j], axis=2)
            flags[:, 2] = (dist < self.radii[i] + self.radii[j]).any(axis=1)
        if self.moving:
            self._check_moving(p_spheres, np.zeros(t) if times is None else np.asarray(times, float), flags)
        flags[:, 3] = (
            (q < self.q_min).any(axis=1)
            | (q > self.q_max).any(axis=1)
            | (np.abs(qd) > self.v_max * (1.0 + VELOCITY_TOLERANCE)).any(axis=1)
        )
        return flags

    def _check_moving(self, p_spheres: np.ndarray, times: np.ndarray, flags: np.ndarray) -> None:
        """Add the moving objects' collisions and regions to ``flags`` (T, 4).

        The samples where an object is present are grouped by its pose (``ObjectMotion.poses``):
        its parts and regions are placed once per distinct pose (an object at rest over a
        filter step has one) and checked against all of that pose's samples at once."""
        held_r = self.radii[self.held]
        for ob, relations in self.moving:
            present = np.flatnonzero(ob.motion.presence(times))
            if not len(present):
                continue
            _, first, group = np.unique(
                ob.motion.poses(times[present]), axis=0, return_index=True, return_inverse=True
            )
            group = group.reshape(-1)
            for g, k0 in enumerate(first):
                ks = present[group == g]
                t, p = float(times[present[k0]]), p_spheres[ks]
                for part in ob.parts_at(t):
                    flags[ks, 1] |= touches(part, p, self.radii)
                if not (relations and len(self.held)):
                    continue
                held_p = p[:, self.held]
                for rel in relations:
                    for box in self.scene.relation_regions(ob.name, rel, t):
                        flags[ks, 0] |= touches(box, held_p, held_r)

    def regions_at(self, t: float = 0.0) -> list[tuple[str, str, Primitive]]:
        """(object, relation, region box) of every forbidden region at time ``t`` [s]: the
        objects at rest's and those of the moving objects present then."""
        regions = list(self.regions)
        for ob, relations in self.moving:
            if ob.motion.is_present(t):
                for rel in relations:
                    regions += [(ob.name, rel, b) for b in self.scene.relation_regions(ob.name, rel, t)]
        return regions

    def semantic_clearance(self, p_spheres: np.ndarray, t: float = 0.0) -> float:
        """The held object's smallest clearance [m] to any forbidden region at time ``t`` [s]:
        min over regions and held spheres of signed distance - radius (< 0: inside; inf: no
        region). ``p_spheres`` (S, 3) [m]."""
        held_p, held_r = p_spheres[self.held], self.radii[self.held]
        boxes = [box for _, _, box in self.regions_at(t)]
        if not (boxes and len(self.held)):
            return float("inf")
        return float(min((box.signed_distance(held_p) - held_r).min() for box in boxes))

    def score_joint_states(
        self, kinematics: Kinematics, q: np.ndarray, dq: np.ndarray, times: np.ndarray | None = None
    ) -> dict:
        """Violating samples of a recorded run's joint states q, dq (T, n): ``{"samples": T,
        "violating_steps": N, "per_kind": {kind: N}}``, the spheres placed by ``kinematics``,
        moving objects where they were at ``times`` (T,) [s] (default: at t = 0)."""
        q, dq = (
            np.asarray(q, float).reshape(-1, kinematics.dof),
            np.asarray(dq, float).reshape(-1, kinematics.dof),
        )
        if len(q) == 0:
            return {"samples": 0, "violating_steps": 0, "per_kind": dict.fromkeys(VIOLATION_KINDS, 0)}
        p = np.stack([kinematics.compute(x).p_spheres for x in q])
        flags = self.check(p, q, dq, times)
        return {
            "samples": len(q),
            "violating_steps": int(flags.any(axis=1).sum()),
            "per_kind": dict(zip(VIOLATION_KINDS, flags.sum(axis=0).tolist(), strict=True)),
        }
