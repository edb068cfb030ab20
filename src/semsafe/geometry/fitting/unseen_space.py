"""The unseen space behind an object's visible surface: what its envelope must hold besides it.

A camera at v that sees the point p of an object's cloud does not see the space behind it, the
ray p + t r, r = (p - v) / |p - v|, t > 0. The object may fill that space as far as nothing
known rules out:

- the support: the ray ends where it meets the surface the object rests on (z = ``support_z``);
- free space another camera saw through: a point of the ray is empty when, seen from another
  camera v', it lies in front of (by more than ``tolerance``) the nearest point v' saw of this
  object in that direction, or when v' saw no point of it in that direction although the
  direction lies near the object's silhouette (within SILHOUETTE_BORDER of its size on every
  side), v' having seen past the object there. Either only inside v''s image, two cells in from
  its border, when its bounds are known (``Viewpoint``: a frame's camera); a bare position is
  taken to see all around. Farther from the silhouette nothing is known;
- the depth prior: an object reaches, horizontally, at most DEPTH_PRIOR times the depth of what
  v sees of it (its extent along the line of sight, horizontally) behind its visible surface.
  From above a camera sees a resting box's, cylinder's or book's whole top, and a sphere from
  its front to where its top turns away (1.57 r of its 2 r from 35 degrees up, 1.27 of the
  prior's 1.5); a low object meets the support first. A ray steeper than 60 degrees reaches
  as far as one at 60 degrees.

``unseen_ends`` gives, for every seen point (at most ``max_rays`` per camera), the far end of
the ray segment from it that no such rule cuts (at the first of RAY_SAMPLES points along it
that is free: the object may reach up to it); a convex envelope that holds the point and
that end holds the whole segment (``cloud_envelope``). A point counts as seen by v when it is
the nearest to v in its direction (a cell of ``cell_factor`` point spacings at its distance),
within ``tolerance``.

The cameras that cast and carve are at most MAX_CAMERAS of those whose image shows at least
MIN_SHOWN of the cloud, spread out (all of them when none does).

Guarantee: every point of the object lies inside an envelope that holds the cloud and these
ends whenever no other object hides part of it from the cameras, every camera given as a bare
position sees the space around it (no image border within the silhouette's border), and it
reaches no farther behind its visible surface than the depth prior; up to the spacing of the
rays (``max_rays`` seeded seen points per camera), which the convex hull of their ends bridges.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.ndimage import minimum_filter

from semsafe.geometry.fitting.single_fit import nearest_neighbours
from semsafe.geometry.fitting.viewpoint import Viewpoint, as_viewpoints

DEPTH_PRIOR = 1.5
"""Largest horizontal depth behind the visible surface, in depths of the seen part (module doc)."""
RAY_SAMPLES = 8
"""Points per ray at which free space is looked up."""
MIN_HORIZONTAL = 0.5
"""A ray steeper than 60 degrees reaches as far as one at 60 degrees (the prior is horizontal)."""
SILHOUETTE_BORDER = 1
"""Border around a camera's view of the object, in its sizes, where empty directions are free."""
MAX_CAMERAS = 6
"""Viewpoints that cast and carve (``_spread``): more add little but time."""
MIN_SHOWN = 0.05
"""Fraction of the cloud a camera's image must show for it to cast and carve (module doc)."""
IMAGE_MARGIN = 2
"""Cells in from a bounded image's border where a camera still carves."""


class _CameraView:
    """A camera's z-buffer of a cloud: the nearest distance seen in every direction cell.

    Directions are pinhole coordinates (u, w) on the plane at unit distance along the camera's
    mean direction to the cloud; cells are ``cell`` wide there."""

    def __init__(self, view: Viewpoint, points: np.ndarray, cell: float) -> None:
        self.view = view
        self.viewpoint = view.position
        axis = points.mean(axis=0) - self.viewpoint
        self.axis = axis / np.linalg.norm(axis)
        helper = np.array([0.0, 0.0, 1.0]) if abs(self.axis[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
        e1 = np.cross(self.axis, helper)
        self.e1 = e1 / np.linalg.norm(e1)
        self.e2 = np.cross(self.axis, self.e1)
        self.cell = cell
        ij, depth, ahead = self._cells(points)
        lo = ij[ahead].min(axis=0) if ahead.any() else np.zeros(2, dtype=np.int64)
        hi = ij[ahead].max(axis=0) if ahead.any() else np.zeros(2, dtype=np.int64)
        border = (hi - lo + 1) * SILHOUETTE_BORDER  # empty cells there: the camera saw past the object
        self.origin = lo - border
        shape = hi - lo + 1 + 2 * border
        nearest = np.full(tuple(shape), np.inf)
        local = ij[ahead] - self.origin
        np.minimum.at(nearest, (local[:, 0], local[:, 1]), depth[ahead])
        self.point_depth = np.where(ahead, depth, np.inf)
        self.point_nearest = np.full(len(points), np.inf)
        self.point_nearest[ahead] = nearest[local[:, 0], local[:, 1]]
        # a neighbour's nearest point bounds the free space of a cell (so one empty cell in a
        # sparse cloud is no hole to see through)
        self.surface = minimum_filter(nearest, size=3, mode="constant", cval=np.inf)

    def _cells(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        d = points - self.viewpoint
        along = d @ self.axis
        ahead = along > 1e-9
        safe = np.where(ahead, along, 1.0)
        ij = np.floor(np.column_stack([d @ self.e1, d @ self.e2]) / safe[:, None] / self.cell).astype(
            np.int64
        )
        return ij, np.linalg.norm(d, axis=1), ahead

    def seen(self, tolerance: float) -> np.ndarray:
        """Mask of the cloud's points nearest to the camera in their cell, within ``tolerance``."""
        return self.point_depth <= self.point_nearest + tolerance

    def sees_through(self, points: np.ndarray, tolerance: float) -> np.ndarray:
        """Mask of ``points`` (M, 3) that lie in front of the surface the camera saw there, inside
        its image."""
        ij, depth, ahead = self._cells(points)
        local = ij - self.origin
        inside = ahead & np.all((local >= 0) & (local < np.array(self.surface.shape)), axis=1)
        inside &= self.view.shows(points, IMAGE_MARGIN * self.cell)
        surface = np.full(len(points), -np.inf)
        surface[inside] = self.surface[local[inside, 0], local[inside, 1]]
        return depth < surface - tolerance  # an empty cell's surface is at infinity


def _seen_depth(points: np.ndarray, axis: np.ndarray) -> float:
    """The 1 ... 99 % extent [m] of ``points`` (N, 3) along the horizontal part of the line of
    sight ``axis`` (3,); for a camera looking straight down, the largest horizontal extent."""
    horizontal = axis[:2] / max(float(np.linalg.norm(axis[:2])), 1e-12)
    if np.linalg.norm(axis[:2]) < 1e-3:
        angles = np.linspace(0.0, np.pi, 36, endpoint=False)
        directions = np.stack([np.cos(angles), np.sin(angles)])
    else:
        directions = horizontal[:, None]
    lo, hi = np.percentile(points[:, :2] @ directions, [1.0, 99.0], axis=0)
    return float(np.max(hi - lo))


def _spread(views: list[Viewpoint], k: int) -> list[Viewpoint]:
    """At most ``k`` of ``views``, spread out by position: the first, then each time the one
    farthest from those taken (a sweep of 60 views looks from a few directions)."""
    at = np.array([v.position for v in views])
    chosen = [0]
    gap = np.linalg.norm(at - at[0], axis=1)
    while len(chosen) < min(k, len(views)) and gap.max() > 0.0:
        chosen.append(int(np.argmax(gap)))
        gap = np.minimum(gap, np.linalg.norm(at - at[chosen[-1]], axis=1))
    return [views[i] for i in chosen]


def _showing(views: list[Viewpoint], points: np.ndarray) -> list[Viewpoint]:
    """The ``views`` whose image shows at least MIN_SHOWN of ``points`` (all when none does)."""
    showing = [v for v in views if v.shows(points).mean() >= MIN_SHOWN]
    return showing or views


def unseen_ends(
    points: np.ndarray,
    viewpoints: np.ndarray | Sequence[Viewpoint],
    support_z: float | None = None,
    tolerance: float | None = None,
    cell_factor: float = 2.0,
    max_rays: int = 250,
    seed: int = 0,
) -> tuple[np.ndarray, np.ndarray]:
    """(far ends (M, 3), the index (M,) into ``points`` of the seen point each starts from) of
    the unseen ray segments behind the cloud ``points`` (N, 3) seen from ``viewpoints`` (camera
    positions (V, 3) or ``Viewpoint``s), in the cloud's units (module doc). ``tolerance``
    defaults to three point spacings (the median nearest-neighbour distance)."""
    pts = np.asarray(points, dtype=float)
    views = as_viewpoints(viewpoints)
    if len(pts) < 2 or len(views) == 0:
        return np.zeros((0, 3)), np.zeros(0, dtype=np.int64)
    gaps = nearest_neighbours(pts, 1)[0][:, 0]
    if not np.any(gaps > 0.0):
        return np.zeros((0, 3)), np.zeros(0, dtype=np.int64)
    spacing = float(np.median(gaps[gaps > 0.0]))  # duplicates (two views of one point) aside
    tol = 3.0 * spacing if tolerance is None else tolerance
    rng = np.random.default_rng(seed)
    cameras = []
    for v in _spread(_showing(views, pts), MAX_CAMERAS):
        distance = float(np.median(np.linalg.norm(pts - v.position, axis=1)))
        cameras.append(_CameraView(v, pts, cell_factor * spacing / distance))
    ends, sources = [], []
    for k, cam in enumerate(cameras):
        seen_mask = cam.seen(tol)
        seen = np.flatnonzero(seen_mask)
        if len(seen) == 0:
            continue
        if len(seen) > max_rays:
            seen = rng.choice(seen, max_rays, replace=False)
        p = pts[seen]
        rays = p - cam.viewpoint
        rays /= np.linalg.norm(rays, axis=1, keepdims=True)
        horizontal = np.maximum(np.linalg.norm(rays[:, :2], axis=1), MIN_HORIZONTAL)
        reach = DEPTH_PRIOR * _seen_depth(pts[seen_mask], cam.axis) / horizontal
        if support_z is not None:
            down = rays[:, 2] < -1e-9
            to_support = np.where(down, (p[:, 2] - support_z) / np.where(down, -rays[:, 2], 1.0), np.inf)
            reach = np.minimum(reach, np.maximum(to_support, 0.0))
        t = reach[:, None] * (np.arange(1, RAY_SAMPLES + 1) / RAY_SAMPLES)[None, :]
        samples = p[:, None, :] + t[:, :, None] * rays[:, None, :]
        free = np.zeros(t.shape, dtype=bool)
        for j, other in enumerate(cameras):
            if j != k:
                free |= other.sees_through(samples.reshape(-1, 3), tol).reshape(t.shape)
        # the segment ends at the first free sample (the object may reach up to it), else at
        # the last one
        last = np.where(free.any(axis=1), np.argmax(free, axis=1), RAY_SAMPLES - 1)
        ends.append(samples[np.arange(len(p)), last])
        sources.append(seen)
    if not ends:
        return np.zeros((0, 3)), np.zeros(0, dtype=np.int64)
    return np.vstack(ends), np.concatenate(sources)
