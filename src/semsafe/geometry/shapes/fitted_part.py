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

from semsafe.geometry.shapes.superquadric import Superquadric


@dataclass(frozen=True)
class FittedPart:
    """A part whose shape is a fitted (already conservative) superquadric envelope."""

    superquadric: Superquadric

    def envelope(self, margin: float = 0.0) -> Superquadric:
        """A superquadric containing every point within ``margin`` [m] of the part."""
        sq = self.superquadric
        if margin <= 0.0:
            return sq
        boxed = Superquadric.enclosing_box(sq.center, sq.rotation, sq.scale + margin)
        inradius = 1.0 / np.sqrt(np.sum(sq.scale**-2.0))
        scaled = Superquadric(sq.center, sq.rotation, sq.scale * (1.0 + margin / inradius), sq.epsilon)
        return boxed if boxed.volume() <= scaled.volume() else scaled
