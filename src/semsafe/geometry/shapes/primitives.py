"""Primitive solids (box, cylinder, sphere): exact signed distances and enclosing superquadrics.

Sizes follow the scene-file convention: a box gives its full extents [m], a cylinder its
radius and height [m] (axis = local z), a sphere its radius [m]. ``position`` is the centre in
the world (robot base) frame and ``rotation`` maps local to world coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from semsafe.exceptions import InvalidInputError
from semsafe.geometry.shapes.superquadric import Superquadric

SHAPES = ("box", "cylinder", "sphere")
SIZE_LENGTHS = {"box": 3, "cylinder": 2, "sphere": 1}
BOX_EPSILON = 0.1
"""Shape exponent of the superquadrics that enclose boxes and cylinders (sharp, still smooth)."""


@dataclass(frozen=True)
class Primitive:
    """A box, cylinder or sphere placed in the world frame."""

    shape: str
    size: tuple[float, ...]
    position: np.ndarray
    rotation: np.ndarray

    def __post_init__(self) -> None:
        if self.shape not in SHAPES:
            raise InvalidInputError(f"shape must be one of {', '.join(SHAPES)}, got {self.shape!r}")
        size = tuple(float(s) for s in self.size)
        if len(size) != SIZE_LENGTHS[self.shape]:
            raise InvalidInputError(
                f"a {self.shape} needs {SIZE_LENGTHS[self.shape]} size values, got {len(size)}"
            )
        if not all(np.isfinite(s) and s > 0 for s in size):
            raise InvalidInputError(f"sizes must be positive and finite, got {list(size)}")
        pos = np.array(self.position, dtype=float).reshape(3)
        rot = np.array(self.rotation, dtype=float).reshape(3, 3)
        if not np.all(np.isfinite(pos)) or not np.all(np.isfinite(rot)):
            raise InvalidInputError("position and rotation must be finite")
        object.__setattr__(self, "size", size)
        object.__setattr__(self, "position", pos)
        object.__setattr__(self, "rotation", rot)

    @property
    def half_extents(self) -> np.ndarray:
        """Half extents (3,) [m] of the primitive's bounding box in its own frame."""
        if self.shape == "box":
            return np.asarray(self.size) / 2.0
        if self.shape == "cylinder":
            r, height = self.size
            return np.array([r, r, height / 2.0])
        return np.full(3, self.size[0])

    def corners_world(self) -> np.ndarray:
        """The 8 corners (8, 3) [m] of the local bounding box, in the world frame."""
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        return self.position + (signs * self.half_extents) @ self.rotation.T

    def signed_distance(self, p_world: np.ndarray) -> np.ndarray:
        """Exact signed distance [m] (negative inside) from points (N, 3) to the solid."""
        p = np.atleast_2d(p_world)
        local = (p - self.position) @ self.rotation
        if self.shape == "sphere":
            return np.linalg.norm(local, axis=1) - self.size[0]
        if self.shape == "box":
            q = np.abs(local) - self.half_extents
        else:
            r, height = self.size
            q = np.stack([np.hypot(local[:, 0], local[:, 1]) - r, np.abs(local[:, 2]) - height / 2.0], axis=1)
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
        inside = np.minimum(q.max(axis=1), 0.0)
        return outside + inside

    def envelope(self, margin: float = 0.0, epsilon: float = BOX_EPSILON) -> Superquadric:
        """A superquadric containing every point within ``margin`` [m] of the solid.

        Box: the box grown by ``margin`` on every side, enclosed; cylinder: radius and half
        height grown by ``margin``, enclosed; sphere: radius + margin (exact).
        """
        if self.shape == "sphere":
            return Superquadric.sphere(self.position, self.size[0] + margin)
        if self.shape == "box":
            return Superquadric.enclosing_box(
                self.position, self.rotation, self.half_extents + margin, epsilon
            )
        r, height = self.size
        return Superquadric.enclosing_cylinder(
            self.position, self.rotation, r + margin, height / 2.0 + margin, epsilon
        )
