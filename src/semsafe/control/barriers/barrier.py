"""Barrier provenance: where one row of the filter comes from, in words a person can read."""

from __future__ import annotations

from dataclasses import dataclass

CATEGORIES = ("semantic", "environment", "self", "table")
"""What a row protects: a forbidden region, an object, the arm itself, the table."""


@dataclass(frozen=True)
class Barrier:
    """Where one barrier row comes from.

    Attributes:
        kind: The row's category, one of ``CATEGORIES`` (not its formula: that is its
            ``BarrierKind``).
        name: Unique readable name, e.g. ``semantic/laptop/above/part0/held_0``.
        obj: The scene object involved, if any.
        relation: The unsafe relation, for semantic barriers.
        caution: Whether the object asks for caution (scaled class-K function).
    """

    kind: str
    name: str
    obj: str | None = None
    relation: str | None = None
    caution: bool = False
