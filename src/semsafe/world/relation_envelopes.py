"""The forbidden region of one (object, relation) as parts the filter can grow and enclose.

A primitive part gets the exact box (or grown round shape) of ``relation_regions``; a fitted
envelope (a superquadric from the object's point cloud) gets the region in closed form from
its superquadric (``envelope_regions``): the envelope covers the unseen sides as well, so the
region does too.
"""

from __future__ import annotations

from collections.abc import Sequence

from semsafe.geometry.shapes.fitted_part import FittedPart
from semsafe.geometry.shapes.primitives import Primitive
from semsafe.world.envelope_regions import envelope_region
from semsafe.world.relation_regions import relation_regions
from semsafe.world.relations import RelationParameters


def relation_envelopes(
    parts: Sequence[Primitive | FittedPart], relation: str, workspace: RelationParameters | None = None
) -> list[Primitive | FittedPart]:
    """The region's parts, part by part (module doc); empty when the region is (``under`` a
    part on the table)."""
    regions: list[Primitive | FittedPart] = []
    for part in parts:
        if isinstance(part, Primitive):
            regions += relation_regions([part], relation, workspace)
        else:
            regions += [FittedPart(r) for r in envelope_region(part.superquadric, relation, workspace)]
    return regions
