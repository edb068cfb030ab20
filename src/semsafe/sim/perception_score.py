"""Scores of a perceived safety map against the scene file it was rendered from (ground truth).

* **Objects.** A map object belongs to the true object that holds the largest share of its
  points within ``SURFACE_TOLERANCE`` of the true surface; below half it is *spurious*. A true
  object is *matched* when some map object belongs to it, *merged* when it is not but holds
  more than a fifth of a map object's points (it is guarded inside another object's
  envelopes), and *missed* otherwise: a missed object cannot be guarded.
* **Reasoning.** The map's constraints, translated to the true objects' names through that
  assignment (a merged object inherits its host's), against the scene's ``semantic:`` block:
  precision and recall over (relation, object, relation), (caution, object) and (rotation,).
* **Geometry.** Per true object, the fraction of its surface (sampled; faces resting on the
  table and surface more than BURIED inside another object, where a scene file lets two
  overlap, left out: no camera sees them, and the other object's envelopes hold that space)
  inside the envelopes of the map objects that hold it; ``coverage`` is the worst object's.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from semsafe.geometry.fitting.union_fit import inside_union
from semsafe.geometry.shapes.surface_sampling import sample_surface
from semsafe.world.safety_map import SafetyMap
from semsafe.world.scene import Scene

SURFACE_TOLERANCE = 0.01
"""[m] A point this close to a true surface is that object's."""
MERGE_SHARE = 0.2
SURFACE_SAMPLES = 3000
BURIED = 0.002
"""[m] True surface deeper than this inside another object is not scored (module doc)."""


def point_owners(points_by_object: list[np.ndarray], scene: Scene) -> tuple[list[str | None], list[set[str]]]:
    """Per map object: the true object it belongs to (None: spurious) and every true object
    holding more than ``MERGE_SHARE`` of its points (module doc)."""
    names = [o.name for o in scene.objects]
    owners, holders = [], []
    for points in points_by_object:
        dist = np.array(
            [np.min([np.abs(p.signed_distance(points)) for p in o.parts], axis=0) for o in scene.objects]
        )
        share = np.mean(dist < SURFACE_TOLERANCE, axis=1)
        best = int(np.argmax(share))
        owners.append(names[best] if share[best] >= 0.5 else None)
        holders.append({n for n, s in zip(names, share, strict=True) if s > MERGE_SHARE})
    return owners, holders


@dataclass
class PerceptionScore:
    """Object counts, reasoning precision and recall, envelope coverage (module doc)."""

    matched: int
    missed: int
    merged: int
    spurious: int
    precision: float
    recall: float
    coverage: float
    assignment: dict[str, str | None] = field(default_factory=dict)
    """Map object -> true object (None: spurious)."""
    coverage_by_object: dict[str, float] = field(default_factory=dict)
    missed_objects: list[str] = field(default_factory=list)
    merged_objects: list[str] = field(default_factory=list)

    def as_json(self) -> dict:
        return {
            "perception": {
                "matched": self.matched,
                "missed": self.missed,
                "merged": self.merged,
                "spurious": self.spurious,
                "missed_objects": self.missed_objects,
                "merged_objects": self.merged_objects,
                "assignment": self.assignment,
            },
            "reasoning": {"precision": self.precision, "recall": self.recall},
            "geometry": {"coverage": self.coverage, "coverage_by_object": self.coverage_by_object},
        }


def score_safety_map(safety_map: SafetyMap, scene: Scene, seed: int = 0) -> PerceptionScore:
    """Score ``safety_map`` against ``scene`` (module doc)."""
    objs = safety_map.objects
    owners, holders = point_owners(
        [o.points if o.points is not None else np.zeros((0, 3)) for o in objs], scene
    )
    names = [o.name for o in scene.objects]
    matched = {n for n in owners if n is not None}
    merged = {n for hs in holders for n in hs} - matched
    hosts: dict[str, list[int]] = {n: [] for n in names}  # true object -> map objects that hold it
    for k, (owner, hs) in enumerate(zip(owners, holders, strict=True)):
        for n in ({owner} if owner else set()) | (hs if owner else set()):
            hosts[n].append(k)
    translate: dict[str, set[str]] = {}
    for k, o in enumerate(objs):
        translate[o.name] = {n for n in names if k in hosts[n] and (n == owners[k] or n in merged)}
    ctx = safety_map.context
    predicted = {("relation", t, r) for o, r in ctx.relations for t in translate.get(o, ())}
    predicted |= {("caution", t) for o in ctx.caution for t in translate.get(o, ())}
    if ctx.rotation == "constrained":
        predicted.add(("rotation",))
    spec = scene.semantic if scene.held is not None else None
    truth: set[tuple[str, ...]] = set()
    if spec is not None:
        truth = {("relation", o, r) for o, r in spec.relations} | {("caution", o) for o in spec.caution}
        if spec.rotation_constrained:
            truth.add(("rotation",))
    hit = len(predicted & truth)
    rng = np.random.default_rng(seed)
    coverage = {}
    for ob in scene.objects:
        surface = np.vstack([sample_surface(p, SURFACE_SAMPLES, rng)[0] for p in ob.parts])
        surface = surface[surface[:, 2] > 0.003]  # faces resting on the table: no camera sees them
        others = [p for o in scene.objects if o is not ob and o.motion.is_present(0.0) for p in o.parts]
        if others and len(surface):  # inside another object (two that overlap): none sees it either
            depth = np.min([p.signed_distance(surface) for p in others], axis=0)
            surface = surface[depth > -BURIED]
        inside = inside_union([part.envelope(0.0) for k in hosts[ob.name] for part in objs[k].parts], surface)
        coverage[ob.name] = float(inside.mean()) if len(surface) else 1.0
    return PerceptionScore(
        matched=len(matched),
        missed=len(names) - len(matched) - len(merged),
        merged=len(merged),
        spurious=owners.count(None),
        precision=hit / len(predicted) if predicted else 1.0,
        recall=hit / len(truth) if truth else 1.0,
        coverage=min(coverage.values()) if coverage else 1.0,
        assignment={o.name: owner for o, owner in zip(objs, owners, strict=True)},
        coverage_by_object=coverage,
        missed_objects=[n for n in names if n not in matched and n not in merged],
        merged_objects=sorted(merged),
    )
