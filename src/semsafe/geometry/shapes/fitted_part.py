"""A fitted superquadric as an obstacle or region part: ``envelope(margin)`` for the filter.

The filter grows every part by a robot sphere's radius plus its margin and needs the grown
shape to contain the Minkowski sum of the part with a ball of that radius. For a fitted
superquadric S (centre c, scales a, exponents <= 2) two rigorous enclosures are available,
and the smaller one is used:

* S lies in its box of half extents a, so S + B(m) lies in the box of half extents a + m,
  enclosed by ``Superquadric.enclosing_box`` (tight for box-like shapes);
* S contains the ball B(c, r_in), r_in = (sum_i a_i^-2)^(-1/2) (the inscribed octahedron's
  inradius), so by convexity S + B(m) lies in S scaled about c by 1 + m / r_in (tight for
  round, compact shapes).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from semsafe.geometry.shapes.primitives import BOX_EPSILON
from semsafe.geometry.shapes.superquadric import Superquadric, volume_factor


@dataclass(frozen=True)
class FittedPart:
    """A part whose shape is a fitted (already conservative) superquadric envelope."""

    superquadric: Superquadric

    def envelope(self, margin: float = 0.0) -> Superquadric:
        """A superquadric containing every point within ``margin`` [m] of the part."""
        sq = self.superquadric
        if margin <= 0.0:
            return sq
        box_half = sq.scale + margin
        box_scale = Superquadric.box_enclosure_scale(BOX_EPSILON)
        scaled = sq.scale * (1.0 + margin / (1.0 / np.sqrt(np.sum(sq.scale**-2.0))))
        box_volume = np.prod(box_half * box_scale) * volume_factor(BOX_EPSILON, BOX_EPSILON)
        if box_volume <= np.prod(scaled) * volume_factor(float(sq.epsilon[0]), float(sq.epsilon[1])):
            return Superquadric.enclosing_box(sq.center, sq.rotation, box_half, BOX_EPSILON)
        return Superquadric(sq.center, sq.rotation, scaled, sq.epsilon)
