"""Shapes: ``superquadric`` (the gauge F = g^(eps1/2), its gradient, packed rows for compiled
kernels), ``primitives`` (box, cylinder, sphere: signed distances and enclosing
superquadrics), ``fitted_part`` (a fitted superquadric as an obstacle or region part) and
``surface_sampling`` (points on true surfaces, as a depth camera sees them).
"""

from semsafe.geometry.shapes.fitted_part import FittedPart
from semsafe.geometry.shapes.primitives import SHAPES, Primitive
from semsafe.geometry.shapes.superquadric import Superquadric

__all__ = ["SHAPES", "FittedPart", "Primitive", "Superquadric"]
