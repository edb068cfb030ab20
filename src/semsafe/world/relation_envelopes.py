"""The forbidden region of one (object, relation) as parts the filter can grow and enclose.

An object given by primitives gets the exact boxes of ``relation_regions``; an object given by
fitted envelopes (superquadrics from its point cloud) gets a union of superquadrics fitted to
the relation's extrusion (``fit_relation``) of points sampled on those envelopes, not of its
partial cloud: the envelopes cover the unseen sides as well, so the region does too.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from semsafe.geometry.shapes.fitted_part import FittedPart
from semsafe.geometry.shapes.primitives import Primitive
from semsafe.geometry.shapes.surface_sampling import sample_superquadric
from semsafe.world.relation_clouds import fit_relation
from semsafe.world.relation_regions import relation_regions
from semsafe.world.relations import RelationParameters

SURFACE_POINTS_PER_PART = 1500


def relation_envelopes(
    parts: Sequence[Primitive | FittedPart],
    relation: str,
    workspace: RelationParameters | None = None,
    max_parts: int = 4,
    seed: int = 0,
) -> list[Primitive | FittedPart]:
    """The region's parts (module doc); empty when the region is (``under`` a part on the table)."""
    if all(isinstance(p, Primitive) for p in parts):
        return list(relation_regions(list(parts), relation, workspace))
    rng = np.random.default_rng(seed)
    surface = np.vstack(
        [sample_superquadric(p.envelope(0.0), SURFACE_POINTS_PER_PART, rng)[0] for p in parts]
    )
    union = fit_relation(surface, relation, workspace, max_parts, seed)
    return [] if union is None else [FittedPart(e) for e in union.envelopes]
