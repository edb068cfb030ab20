"""MapTracker: a safety map kept live from a stream of RGB-D frames of fixed cameras.

It starts from a perceived map (objects with clouds and envelopes, regions, context) and, for
each set of frames captured at one time t, tracks every object as a rigid body that slides and
turns on the table (translation and yaw about the vertical through its cloud's centroid):

1. Points: every ``stride``-th pixel back-projected, the robot's points (within its spheres
   plus ``robot_margin``) and the table (z below ``table_z + table_clearance``) removed.
2. Tracking by model: each measured point belongs to the object whose model cloud, at its pose
   predicted from its velocity, is nearest (within ``search_margin``). The model is aligned to
   its points (at most ``icp_points``), unless they fit its last pose as well as they did when it
   was taken (within ``min_gain``), by point-to-point ICP restricted to yaw and translation,
   pairs farther than ``inlier`` left out, from the last or the predicted pose (whichever fits
   better). The fit's cost is the mean distance of the points to the model, each capped at
   ``inlier``; a change beyond the deadband (``min_shift`` [m], ``min_yaw`` [rad]) that lowers
   the cost by ``min_gain`` [m] moves the object's envelopes and regions rigidly
   (regions of relations defined in the robot's frame, such as ``left_of``, are refitted after a
   turn); when the aligned model no longer agrees with what is seen (cost above
   ``refit_residual``), the object is refitted to what is seen plus its moved model.
3. Removal: an object with (almost) no points where its model is, in a view that sees through
   where it should be (the measured depth lies behind it), collects a miss; ``remove_after``
   misses in a row remove it (an occluded object is kept).
4. New objects: measured points that no model explains (none within ``explained``), grouped
   into connected 2 cm voxel clusters, become an object when a cluster is seen in
   ``confirm_after`` updates in a row near the same place; it is fitted
   (``cloud_envelope.fit_cloud``), labelled by the frames' instance masks when they have them
   (else unnamed: conservative), and the held object's context and the new object's regions
   come from ``reason`` (the pipeline's reasoner).
5. Velocity and motion: each object's velocity is the smoothed rate of its pose; it is
   ``moving`` while it moved (or appeared) within ``moving_hold`` s.

Poses, envelopes and regions of objects that did not move keep their identity, so a filter
swapping in the new map reuses their envelopes (``barriers.constraint_builder.EnvelopeCache``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from semsafe.geometry.fitting.cloud_envelope import fit_cloud
from semsafe.geometry.fitting.viewpoint import Viewpoint
from semsafe.geometry.shapes.fitted_part import FittedPart
from semsafe.geometry.shapes.superquadric import Superquadric
from semsafe.perception.rgbd_frame import RGBDFrame, pixel_grid
from semsafe.robots.kinematics import Kinematics
from semsafe.world.names import UNNAMED
from semsafe.world.relation_envelopes import relation_envelopes
from semsafe.world.safety_map import GuardedObject, RegionEnvelope, SafetyMap
from semsafe.world.semantic_context import SemanticContext

DIRECTIONAL = frozenset({"in_front_of", "behind", "left_of", "right_of"})
"""Relations defined in the robot's frame: their regions do not turn with the object."""


@dataclass(frozen=True)
class TrackerOptions:
    """Parameters of the tracker (module doc); lengths [m], angles [rad], times [s]."""

    stride: int = 4
    table_z: float = 0.0
    table_clearance: float = 0.008
    robot_margin: float = 0.03
    model_points: int = 4000
    search_margin: float = 0.08
    explained: float = 0.02
    owner_stride: int = 4
    inlier: float = 0.03
    icp_points: int = 300
    min_gain: float = 0.0005
    icp_iterations: int = 15
    min_shift: float = 0.004
    min_yaw: float = 0.015
    refit_residual: float = 0.01
    min_points: int = 25
    remove_after: int = 3
    confirm_after: int = 2
    cluster_points: int = 120
    moving_hold: float = 1.0
    max_parts: int = 4
    seed: int = 0


def yaw_rotation(yaw: float) -> np.ndarray:
    """R_z(yaw) (3, 3)."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass
class Track:
    """One object followed over time: its model at the reference pose, and its pose now.

    A reference point x is now at R_z(yaw) (x - pivot) + pivot + shift."""

    obj: GuardedObject
    model: np.ndarray
    pivot: np.ndarray
    regions: dict[str, tuple]
    yaw: float = 0.0
    shift: np.ndarray = field(default_factory=lambda: np.zeros(3))
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    seen_at: float = 0.0
    moved_at: float = -np.inf
    misses: int = 0
    placed: tuple | None = None
    """(yaw, shift, moved object, moved regions) of the last pose the envelopes were moved to."""
    fit_cost: float | None = None
    """The fit's cost (``MapTracker._cost``) at this pose when it was last taken or confirmed."""
    tree: cKDTree | None = None
    """The model's k-d tree (built with the track)."""

    def __post_init__(self) -> None:
        self.tree = cKDTree(self.model)

    def transform(
        self, yaw: float | None = None, shift: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """(R (3, 3), t (3,)) with x_now = R x_ref + t, at this pose or the one given."""
        R = yaw_rotation(self.yaw if yaw is None else yaw)
        return R, self.pivot + (self.shift if shift is None else shift) - R @ self.pivot

    def points(self, shift: np.ndarray | None = None) -> np.ndarray:
        """The model (M, 3) [m] where the object is now (or with the ``shift`` given)."""
        R, t = self.transform(shift=shift)
        return self.model @ R.T + t


def moved_part(part, R: np.ndarray, t: np.ndarray) -> FittedPart:
    """A part's envelope moved rigidly by x -> R x + t."""
    e = part.envelope(0.0)
    return FittedPart(Superquadric(R @ e.center + t, R @ e.rotation, e.scale, e.epsilon))


class MapTracker:
    """Keeps a safety map live (module doc).

    Args:
        initial: The map at the start (its objects need their clouds, ``GuardedObject.points``).
        kinematics: The robot's model (its points are removed from the frames).
        reason: (held object's name, object names) -> SemanticContext (the pipeline's reasoner).
        options: ``TrackerOptions``.
        now: The time [s] the initial map was seen.
    """

    def __init__(
        self,
        initial: SafetyMap,
        kinematics: Kinematics,
        reason: Callable[[str, list[str]], SemanticContext],
        options: TrackerOptions | None = None,
        now: float = 0.0,
    ) -> None:
        self.options = options or TrackerOptions()
        self.kinematics, self.reason = kinematics, reason
        self.map = initial
        self.rng = np.random.default_rng(self.options.seed)
        regions: dict[str, dict] = {}
        for r in initial.regions:
            regions.setdefault(r.obj, {})[r.relation] = r.parts
        self.tracks: list[Track] = []
        for o in initial.objects:
            if o.points is None or len(o.points) == 0:
                raise ValueError(f"object {o.name!r} has no cloud: a tracker needs the map's clouds")
            self.tracks.append(self._track(o, regions.get(o.name, {}), now))
        self._candidates: list[tuple[np.ndarray, int]] = []  # (centroid, updates seen in a row)
        self.appeared: list[tuple[str, float]] = []
        """(name, time [s]) of every object the tracker added."""
        self.removed: list[tuple[str, float]] = []
        """(name, time [s]) of every object the tracker removed."""

    def _track(self, obj: GuardedObject, regions: dict, now: float) -> Track:
        pts = np.asarray(obj.points, float)
        n = self.options.model_points
        model = pts if len(pts) <= n else pts[self.rng.choice(len(pts), n, replace=False)]
        return Track(obj, model, model.mean(axis=0), dict(regions), seen_at=now)

    # ------------------------------------------------------------------ one update
    def update(self, frames: Sequence[RGBDFrame], now: float) -> SafetyMap:
        """The map after the frames captured at ``now`` [s] (module doc)."""
        points, labels, robot = self._points(frames)
        o = self.options
        predicted = [tr.shift + tr.velocity * (now - tr.seen_at) for tr in self.tracks]
        models = [
            tr.points(shift)[:: o.owner_stride] for tr, shift in zip(self.tracks, predicted, strict=True)
        ]
        distance, owner = _owners(points, models, o.search_margin)
        for k, tr in enumerate(self.tracks):
            mine = owner == k
            pose = (tr.yaw, tr.shift.copy())
            self._follow(tr, points[mine], now)
            if tr.yaw != pose[0] or not np.array_equal(tr.shift, predicted[k]):  # where it is now
                R, t = tr.transform()
                distance[mine] = tr.tree.query((points[mine] - t) @ R)[0]
        owner[distance > o.explained] = -1
        counts = np.bincount(owner[owner >= 0], minlength=len(self.tracks))
        kept, changed = [], False
        for k, tr in enumerate(self.tracks):
            if counts[k] >= o.min_points or not self._seen_through(tr, frames, robot):
                tr.misses = 0 if counts[k] >= o.min_points else tr.misses
                kept.append(tr)
                continue
            tr.misses += 1
            if tr.misses < o.remove_after:
                kept.append(tr)
            else:
                self.removed.append((tr.obj.name, now))
                changed = True
        self.tracks = kept
        changed |= self._new_objects(points[owner < 0], labels[owner < 0], frames, now)
        return self._map(changed)

    def _points(self, frames: Sequence[RGBDFrame]) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
        """Measured points (N, 3) above the table, not the robot's, their mask labels (N,)
        (0: none) and per frame the mask of robot pixels on the ``stride`` grid (H / stride,
        W / stride), grown by one cell."""
        o = self.options
        out, labels, robot = [], [], []
        for f in frames:
            pts, flat = f.points(pixel_grid(f.depth.shape, o.stride))
            on_robot = np.zeros(len(pts), bool)
            if f.q_robot is not None:
                centres = self.kinematics.compute(f.q_robot).p_spheres
                radii = self.kinematics.radii + o.robot_margin
                box = np.all(
                    (pts > (centres - radii[:, None]).min(axis=0))
                    & (pts < (centres + radii[:, None]).max(axis=0)),
                    axis=1,
                )
                near = pts[box]
                hit = np.zeros(len(near), bool)
                for c, r in zip(centres, radii, strict=True):
                    hit |= np.einsum("ij,ij->i", near - c, near - c) < r * r
                on_robot[box] = hit
            rows, cols = np.divmod(flat[on_robot], f.depth.shape[1])
            mask = np.zeros((-(-f.depth.shape[0] // o.stride), -(-f.depth.shape[1] // o.stride)), bool)
            mask[rows // o.stride, cols // o.stride] = True
            robot.append(ndimage.binary_dilation(mask))
            keep = ~on_robot & (pts[:, 2] > o.table_z + o.table_clearance)
            out.append(pts[keep])
            labels.append(
                f.masks.reshape(-1)[flat[keep]] if f.masks is not None else np.zeros(int(keep.sum()), int)
            )
        return np.vstack(out), np.concatenate(labels), robot

    def _cost(self, tr: Track, near: np.ndarray, yaw: float, shift: np.ndarray) -> tuple:
        """(mean distance [m] of the points (N, 3) to the model at the pose (yaw, shift), each
        capped at ``inlier``; the distances (N,), their model points (N,))."""
        R, t = tr.transform(yaw, shift)
        d, j = tr.tree.query((near - t) @ R, distance_upper_bound=self.options.inlier)
        return float(np.minimum(d, self.options.inlier).mean()), d, j

    def _follow(self, tr: Track, near: np.ndarray, now: float) -> None:
        """Align the track's model to the points it owns (module doc, 2)."""
        o = self.options
        if len(near) < o.min_points:
            return
        if len(near) > o.icp_points:
            near = near[self.rng.choice(len(near), o.icp_points, replace=False)]
        rest = self._cost(tr, near, tr.yaw, tr.shift)[0]
        if tr.fit_cost is None or rest <= tr.fit_cost + o.min_gain:  # as well explained as when fitted
            tr.fit_cost = rest if tr.fit_cost is None else min(tr.fit_cost, rest)
            tr.velocity, tr.seen_at = 0.5 * tr.velocity, now
            return
        predicted = tr.shift + tr.velocity * (now - tr.seen_at)
        yaw, shift = tr.yaw, tr.shift
        cost, d, j = self._cost(tr, near, yaw, predicted)
        if cost < rest:
            shift = predicted
        else:
            cost, d, j = self._cost(tr, near, yaw, shift)
        for _ in range(o.icp_iterations):
            keep = np.isfinite(d)
            if keep.sum() < o.min_points:
                return
            # x_meas = R_z(yaw) (m - pivot) + pivot + shift: fit yaw (2-D Kabsch) and shift.
            m, x = tr.model[j[keep]] - tr.pivot, near[keep] - tr.pivot
            mc, xc = m.mean(axis=0), x.mean(axis=0)
            a, b = m[:, :2] - mc[:2], x[:, :2] - xc[:2]
            new_yaw = float(np.arctan2((a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]).sum(), (a * b).sum()))
            new_shift = xc - yaw_rotation(new_yaw) @ mc
            step = max(np.abs(new_shift - shift).max(), abs(new_yaw - yaw))
            yaw, shift = new_yaw, new_shift
            cost, d, j = self._cost(tr, near, yaw, shift)
            if step < 5e-4:
                break
        moved = abs(yaw - tr.yaw) > o.min_yaw or np.abs(shift - tr.shift).max() > o.min_shift
        if moved and cost < rest - o.min_gain:
            velocity = (shift - tr.shift) / max(now - tr.seen_at, 1e-6)
            tr.velocity = 0.5 * tr.velocity + 0.5 * velocity
            tr.yaw, tr.shift, tr.moved_at, tr.fit_cost = yaw, shift, now, cost
        else:
            tr.velocity = 0.5 * tr.velocity
            cost = rest
        tr.seen_at = now
        if cost > o.refit_residual and len(near) >= 4 * o.min_points:
            self._refit(tr, near)

    def _refit(self, tr: Track, seen: np.ndarray) -> None:
        """The track refitted to what is seen and its moved model (module doc, 2)."""
        o = self.options
        cloud = np.vstack([seen, tr.points()])
        fitted = fit_cloud(cloud, o.max_parts, o.seed, support_z=o.table_z)
        obj = replace(tr.obj, parts=tuple(FittedPart(e) for e in fitted.envelopes), points=cloud)
        regions = {rel: tuple(relation_envelopes(obj.parts, rel, self.map.workspace)) for rel in tr.regions}
        fresh = self._track(obj, regions, tr.seen_at)
        fresh.velocity, fresh.moved_at = tr.velocity, tr.moved_at
        self.tracks[self.tracks.index(tr)] = fresh

    def _seen_through(self, tr: Track, frames: Sequence[RGBDFrame], robot: list[np.ndarray]) -> bool:
        """Whether some view sees behind where the track's model is (module doc, 3)."""
        model = tr.points()
        for f, on_robot in zip(frames, robot, strict=True):
            T = f.T_world_camera
            cam = (model - T[:3, 3]) @ T[:3, :3]
            z = cam[:, 2]
            ok = z > 0.05
            K = f.intrinsics
            u = np.round(K[0, 0] * cam[ok, 0] / z[ok] + K[0, 2]).astype(int)
            v = np.round(K[1, 1] * cam[ok, 1] / z[ok] + K[1, 2]).astype(int)
            h, w = f.depth.shape
            inside = (u >= 0) & (u < w) & (v >= 0) & (v < h)
            u, v, zk = u[inside], v[inside], z[ok][inside]
            measured = f.depth[v, u]
            known = (measured > 0) & ~on_robot[v // self.options.stride, u // self.options.stride]
            if known.sum() >= 0.3 * len(model) and (measured[known] > zk[known] + 0.02).mean() > 0.7:
                return True
        return False

    def _new_objects(self, points: np.ndarray, labels: np.ndarray, frames, now: float) -> bool:
        """Clusters no model explains; confirmed ones become objects (module doc, 4)."""
        o = self.options
        clusters = _clusters(points, o.cluster_points)
        seen, added = [], False
        for members in clusters:
            cloud = points[members]
            c = cloud.mean(axis=0)
            count = 1 + max((n for prev, n in self._candidates if np.linalg.norm(prev - c) < 0.1), default=0)
            seen.append((c, count))
            if count >= o.confirm_after:
                self._add(cloud, labels[members], frames, now)
                seen.pop()
                added = True
        self._candidates = seen
        return added

    def _add(self, cloud: np.ndarray, labels: np.ndarray, frames, now: float) -> None:
        o = self.options
        named = labels[labels > 0]
        label = UNNAMED
        if named.size:
            ids, votes = np.unique(named, return_counts=True)
            label = (
                next((f.labels.get(int(ids[votes.argmax()])) for f in frames if f.labels), None) or UNNAMED
            )
        taken = {tr.obj.name for tr in self.tracks}
        name = label if label not in taken and label != UNNAMED else _fresh(label, taken)
        viewpoints = [Viewpoint.of_frame(f) for f in frames]
        fitted = fit_cloud(cloud, o.max_parts, o.seed, viewpoints, support_z=o.table_z)
        obj = GuardedObject(
            name,
            label,
            "mask" if label != UNNAMED else "none",
            1.0,
            tuple(FittedPart(e) for e in fitted.envelopes),
            cloud,
            len(cloud),
        )
        track = self._track(obj, {}, now)
        track.moved_at = now
        self.tracks.append(track)
        self.appeared.append((name, now))

    # ------------------------------------------------------------------ the map
    def _map(self, changed: bool) -> SafetyMap:
        """The safety map of the tracks now (module doc, 5)."""
        o = self.options
        names = [tr.obj.name for tr in self.tracks]
        context = self.map.context
        if changed:
            context = self.reason(self.map.held.name if self.map.held else "nothing", names)
            for tr in self.tracks:
                for rel in {r for obj, r in context.relations if obj == tr.obj.name} - set(tr.regions):
                    tr.regions[rel] = tuple(relation_envelopes(tr.obj.parts, rel, self.map.workspace))
        objects, regions = [], []
        for tr in self.tracks:
            obj, moved_regions = self._placed(tr)
            moving = tr.seen_at - tr.moved_at <= o.moving_hold
            objects.append(replace(obj, moving=moving, velocity=tr.velocity.copy()))
            regions += [
                RegionEnvelope(tr.obj.name, rel, parts)
                for rel, parts in moved_regions.items()
                if (tr.obj.name, rel) in set(context.relations)
            ]
        self.map = replace(self.map, objects=tuple(objects), regions=tuple(regions), context=context)
        return self.map

    def _placed(self, tr: Track) -> tuple[GuardedObject, dict]:
        """The track's object and regions moved to its pose (the same objects while it rests)."""
        if tr.placed is not None and tr.placed[0] == tr.yaw and np.array_equal(tr.placed[1], tr.shift):
            return tr.placed[2], tr.placed[3]
        if tr.yaw == 0.0 and not tr.shift.any():
            obj, regions = tr.obj, dict(tr.regions)
        else:
            R, t = tr.transform()
            obj = replace(tr.obj, parts=tuple(moved_part(p, R, t) for p in tr.obj.parts), points=tr.points())
            regions = {}
            for rel, parts in tr.regions.items():
                if rel in DIRECTIONAL and abs(tr.yaw) > self.options.min_yaw:
                    regions[rel] = tuple(relation_envelopes(obj.parts, rel, self.map.workspace))
                else:
                    regions[rel] = tuple(moved_part(p, R, t) for p in parts)
        tr.placed = (tr.yaw, tr.shift.copy(), obj, regions)
        return obj, regions


def _owners(points: np.ndarray, models: list[np.ndarray], within: float) -> tuple[np.ndarray, np.ndarray]:
    """Per point (N,), the distance [m] to the nearest point of the models (M_k, 3) and that
    model's index, when within ``within`` [m] (else inf and -1)."""
    owner = np.full(len(points), -1)
    if not models or not len(points):
        return np.full(len(points), np.inf), owner
    ids = np.repeat(np.arange(len(models)), [len(m) for m in models])
    d, nearest = cKDTree(np.vstack(models)).query(points, distance_upper_bound=within)
    near = np.isfinite(d)
    owner[near] = ids[nearest[near]]
    return d, owner


def _clusters(points: np.ndarray, min_points: int, voxel: float = 0.02) -> list[np.ndarray]:
    """Indices of the points of each connected cluster of occupied ``voxel`` cells with at
    least ``min_points`` points."""
    if len(points) < min_points:
        return []
    cells = np.floor(points / voxel).astype(int)
    lo = cells.min(axis=0)
    cells -= lo
    grid = np.zeros(cells.max(axis=0) + 1, bool)
    grid[tuple(cells.T)] = True
    labelled, n = ndimage.label(grid, structure=np.ones((3, 3, 3)))
    of_point = labelled[tuple(cells.T)]
    sizes = np.bincount(of_point, minlength=n + 1)
    return [np.flatnonzero(of_point == k) for k in range(1, n + 1) if sizes[k] >= min_points]


def _fresh(label: str, taken: set[str]) -> str:
    """``label`` (or ``object``) with the first free suffix _2, _3, ..."""
    base = label if label != UNNAMED else "object"
    k = 2
    while f"{base}_{k}" in taken:
        k += 1
    return f"{base}_{k}"
