"""Where a cloud was seen from: a camera's position and, when known, the bounds of its image.

A frame's camera sees only the directions its image covers: the pinhole K (3, 3) with pose
T_world_camera (4, 4) (camera to world, x right, y down, z forward, as ``RGBDFrame``) maps a
world point p to the pixel (u, v) = (fx x / z + cx, fy y / z + cy) of p_c = T^-1 p, and the
camera saw toward p only when z > 0 and the pixel lies inside the width x height image. A bare
position (``--viewpoint``, a synthetic cloud) has no bounds: the camera is taken to see all
around, which is what ``unseen_space``'s guarantee then assumes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from semsafe.geometry.fitting.single_fit import validate_viewpoints


@dataclass(frozen=True)
class Viewpoint:
    """A camera position (3,) [m]; with ``T_world_camera`` (4, 4), ``intrinsics`` (3, 3) and the
    image's ``width`` x ``height`` [px], the bounds of what it saw (module doc)."""

    position: np.ndarray
    T_world_camera: np.ndarray | None = None
    intrinsics: np.ndarray | None = None
    width: int = 0
    height: int = 0

    @classmethod
    def of_frame(cls, frame) -> Viewpoint:
        """The camera of an ``RGBDFrame``: its pose, intrinsics and depth image's size."""
        T = np.asarray(frame.T_world_camera, dtype=float)
        height, width = frame.depth.shape
        return cls(T[:3, 3].copy(), T, np.asarray(frame.intrinsics, dtype=float), width, height)

    @property
    def bounded(self) -> bool:
        """Whether the image's bounds are known."""
        return self.T_world_camera is not None

    def shows(self, points: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """Mask (M,) of ``points`` (M, 3) [m] in front of the camera whose pixel lies at least
        ``margin`` focal lengths (a tangent; ``margin`` fx pixels) inside the image; every point
        for a bare position."""
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        if not self.bounded:
            return np.ones(len(pts), dtype=bool)
        R, t, K = self.T_world_camera[:3, :3], self.T_world_camera[:3, 3], self.intrinsics
        local = (pts - t) @ R  # R^T (p - t), row-wise
        z = local[:, 2]
        front = z > 1e-9
        safe = np.where(front, z, 1.0)
        u = K[0, 0] * local[:, 0] / safe + K[0, 2]
        v = K[1, 1] * local[:, 1] / safe + K[1, 2]
        mu, mv = margin * K[0, 0], margin * K[1, 1]
        return front & (u >= mu) & (u <= self.width - mu) & (v >= mv) & (v <= self.height - mv)


def as_viewpoints(viewpoints: np.ndarray | Sequence[Viewpoint] | None) -> list[Viewpoint]:
    """``Viewpoint``s of camera positions (V, 3) [m] (bare) or of ``Viewpoint``s as they are."""
    if viewpoints is None:
        return []
    if len(viewpoints) and all(isinstance(v, Viewpoint) for v in viewpoints):
        return list(viewpoints)
    if np.size(viewpoints) == 0:
        return []
    return [Viewpoint(v.copy()) for v in validate_viewpoints(viewpoints)]


def positions(viewpoints: np.ndarray | Sequence[Viewpoint] | None) -> np.ndarray | None:
    """The camera positions (V, 3) [m] of ``viewpoints`` (None stays None)."""
    if viewpoints is None:
        return None
    views = as_viewpoints(viewpoints)
    return np.array([v.position for v in views]).reshape(-1, 3)
