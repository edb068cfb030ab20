"""Barrier rows: what may not happen, as rows h(q) >= 0 of the filter's QP.

Each barrier kind is one file: its parameter table, its compiled row function and its
broad-phase bound, registered with ``kind.register_rows`` (``envelope``: spheres against
superquadric envelopes; ``table_plane``: spheres above the table; ``self_collision``: sphere
pairs). ``row_pass`` evaluates every registered kind in one compiled pass; ``constraint_set``
holds a filter's kinds in row order, ``constraint_builder`` builds them for a scene;
``barrier`` names a row's provenance, ``class_k`` its class-K function, ``discrete_margin``
the margins that keep the guarantee between samples.
"""

from semsafe.control.barriers.barrier import Barrier
from semsafe.control.barriers.class_k import ClassK
from semsafe.control.barriers.constraint_builder import (
    FilterGains,
    ForbiddenRegion,
    Obstacle,
    build_constraints,
)
from semsafe.control.barriers.constraint_set import ConstraintSet
from semsafe.control.barriers.discrete_margin import DiscreteMargin
from semsafe.control.barriers.envelope import EnvelopeBarriers
from semsafe.control.barriers.kind import BarrierKind, register_rows
from semsafe.control.barriers.self_collision import SelfCollisionBarriers
from semsafe.control.barriers.table_plane import TableBarrier

__all__ = [
    "Barrier",
    "BarrierKind",
    "ClassK",
    "ConstraintSet",
    "DiscreteMargin",
    "EnvelopeBarriers",
    "FilterGains",
    "ForbiddenRegion",
    "Obstacle",
    "SelfCollisionBarriers",
    "TableBarrier",
    "build_constraints",
    "register_rows",
]
