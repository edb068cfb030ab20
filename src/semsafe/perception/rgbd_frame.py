"""One RGB-D frame with its camera, and back-projection of its pixels to world points.

Conventions: ``depth`` [m] is the z-depth along the optical axis (0 or NaN = no reading),
``intrinsics`` K (3, 3) maps camera coordinates to pixels (u right, v down), the camera
frame is the computer-vision one (x right, y down, z forward), and ``T_world_camera``
(4, 4) maps camera to world coordinates. A pixel (u, v) with depth z is the world point

    p = T_world_camera @ [z (u - cx) / fx, z (v - cy) / fy, z, 1].

``masks`` (optional) holds instance ids per pixel (0 = background) and ``labels`` the name
of each id; ``q_robot`` (optional) the robot's joint positions [rad] when the frame was taken,
so perception can remove the robot's own pixels (``robot_mask``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from semsafe.exceptions import FrameError


@dataclass(frozen=True)
class RGBDFrame:
    """Colour (H, W, 3) uint8, depth (H, W) [m], K (3, 3), T_world_camera (4, 4)."""

    name: str
    color: np.ndarray
    depth: np.ndarray
    intrinsics: np.ndarray
    T_world_camera: np.ndarray
    masks: np.ndarray | None = None
    labels: dict[int, str] = field(default_factory=dict)
    q_robot: np.ndarray | None = None
    time: float | None = None
    """Capture time [s] on the stream's clock (a live stream), or None."""

    def __post_init__(self) -> None:
        h, w = self.depth.shape[:2] if self.depth.ndim == 2 else (0, 0)
        if self.depth.ndim != 2 or h == 0 or w == 0:
            raise FrameError(self.name, f"depth must be an (H, W) image, got shape {self.depth.shape}")
        if self.color.shape != (h, w, 3):
            raise FrameError(
                self.name, f"colour is {self.color.shape[:2]} but depth is {(h, w)}: sizes differ"
            )
        if self.masks is not None and self.masks.shape != (h, w):
            raise FrameError(self.name, f"mask is {self.masks.shape} but depth is {(h, w)}: sizes differ")
        K, T = np.asarray(self.intrinsics, float), np.asarray(self.T_world_camera, float)
        if K.shape != (3, 3) or not np.all(np.isfinite(K)) or K[0, 0] <= 0 or K[1, 1] <= 0:
            raise FrameError(self.name, "intrinsics must be a finite 3x3 matrix with positive focal lengths")
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise FrameError(self.name, "the camera pose must be a finite 4x4 matrix")
        R = T[:3, :3]
        if not np.allclose(R @ R.T, np.eye(3), atol=1e-4) or np.linalg.det(R) < 0:
            raise FrameError(self.name, "the camera pose's rotation is not a rotation matrix")
        if self.q_robot is not None:
            q = np.asarray(self.q_robot, float).reshape(-1)
            if not np.all(np.isfinite(q)):
                raise FrameError(self.name, "the robot's joint positions must be finite")
            object.__setattr__(self, "q_robot", q)
        object.__setattr__(self, "intrinsics", K)
        object.__setattr__(self, "T_world_camera", T)

    @cached_property
    def valid(self) -> np.ndarray:
        """Pixels with a depth reading (finite and > 0), (H, W) bool."""
        return np.isfinite(self.depth) & (self.depth > 0)

    def points(self, mask: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """World points (N, 3) [m] of the valid pixels in ``mask`` (H, W), and their flat
        pixel indices (N,); pixels without depth are skipped."""
        keep = self.valid if mask is None else self.valid & mask
        return self.points_at(np.flatnonzero(keep))

    def points_at(self, flat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World points (N, 3) [m] of the flat pixel indices ``flat`` that have depth, and
        those indices (N,)."""
        flat = flat[self.valid.reshape(-1)[flat]]
        v, u = np.divmod(flat, self.depth.shape[1])
        z = self.depth.reshape(-1)[flat].astype(float)
        K = self.intrinsics
        cam = np.stack([z * (u - K[0, 2]) / K[0, 0], z * (v - K[1, 2]) / K[1, 1], z], axis=1)
        T = self.T_world_camera
        return cam @ T[:3, :3].T + T[:3, 3], flat

    def colors(self, flat: np.ndarray) -> np.ndarray:
        """Colours (N, 3) uint8 of flat pixel indices."""
        return self.color.reshape(-1, 3)[flat]


def pixel_grid(shape: tuple[int, int], stride: int) -> np.ndarray:
    """Mask (H, W) of every ``stride``-th pixel in both directions (a subsampled image)."""
    grid = np.zeros(shape, dtype=bool)
    grid[::stride, ::stride] = True
    return grid


def depth_units(depth: np.ndarray, units_per_metre: float) -> np.ndarray:
    """(H, W) uint16 depth in ``units_per_metre`` (1000: millimetres, a 16UC1 topic; 5000: TUM)
    of a depth image [m], rounded, 0 where there is no reading."""
    valid = np.isfinite(depth) & (depth > 0)
    return np.clip(np.round(np.where(valid, depth, 0.0) * units_per_metre), 0, 65535).astype(np.uint16)
