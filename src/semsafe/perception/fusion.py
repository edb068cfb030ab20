"""Multi-view fusion of detections into objects, as in ConceptGraphs (Gu et al. 2024).

Each detection becomes a world point cloud (back-projected, voxel-downsampled to ``voxel``,
its large DBSCAN clusters kept unless its segmenter already made it one cluster). Against every object it gets

    geometric score  g = fraction of its points within ``overlap_radius`` of the object's,
    semantic score   s = cosine similarity of the embeddings (colour histograms),

and joins the best object when g + s >= ``merge_threshold`` with g >= ``min_overlap``, and
oracle labels (if both have one) agree; otherwise it starts a new object. Every
``denoise_every`` frames each object is voxel-downsampled and cut to its large DBSCAN
clusters (``dbscan_eps``, ``dbscan_min_points``; clusters under a tenth of the largest go).
At the end objects seen in fewer than ``min_detections`` frames are dropped, and a merge
pass joins over-segmented objects: two objects whose labels agree become one when their
overlap (the larger of the two directed scores) reaches ``final_overlap``, or when their
embeddings agree (cosine >= ``final_similarity``) and their boxes intersect in at least
``final_box_overlap`` of the smaller box (the two sides of a ball, seen from opposite views,
share no surface), until no pair does. With ``crops_per_object`` > 0 (off by default) each
object keeps the colour crops of that many of its largest detections, for an image labeller
(``clip_labels``).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from semsafe.perception.cloud_ops import dense_clusters, voxel_downsample
from semsafe.perception.object_map import MapObject, ObjectMap
from semsafe.perception.rgbd_frame import RGBDFrame
from semsafe.perception.segmentation import Detection, Segmenter


@dataclass(frozen=True)
class FusionParameters:
    """Thresholds of the fusion (module doc); lengths in metres."""

    voxel: float = 0.004
    overlap_radius: float = 0.015
    merge_threshold: float = 1.1
    min_overlap: float = 0.25
    denoise_every: int = 10
    dbscan_eps: float = 0.02
    dbscan_min_points: int = 8
    min_detections: int = 2
    final_overlap: float = 0.5
    final_box_overlap: float = 0.5
    final_similarity: float = 0.8
    min_points: int = 30
    overlap_samples: int = 500
    pixel_stride: int = 3
    crops_per_object: int = 0


TREE_REBUILD_GROWTH = 1.25


@dataclass
class _Object:
    """A map object with its search structures, rebuilt lazily after it changes."""

    obj: MapObject
    tree: cKDTree | None = None
    tree_points: int = 0
    box: np.ndarray | None = None

    def changed(self) -> None:
        """The points were replaced (denoised, merged): rebuild both structures."""
        self.tree, self.box = None, None

    def grew(self, points: np.ndarray) -> None:
        """``points`` (N, 3) were added: the box grows to hold them; the tree is rebuilt once
        the object has TREE_REBUILD_GROWTH times the points it was built on (until then a
        detection is scored against the object as it was a few views ago, whose surface the
        new points mostly repeat)."""
        if self.box is not None:
            self.box = np.array(
                [np.minimum(self.box[0], points.min(axis=0)), np.maximum(self.box[1], points.max(axis=0))]
            )

    def bounds(self) -> np.ndarray:
        """Axis-aligned box (2, 3) [m] of the object's points."""
        if self.box is None:
            self.box = np.array([self.obj.points.min(axis=0), self.obj.points.max(axis=0)])
        return self.box

    def overlap(self, points: np.ndarray, radius: float, samples: int) -> float:
        """Fraction of ``points`` within ``radius`` of the object, estimated on at most
        ``samples`` evenly spaced points (+-2 % at 500) against every third object point
        (their spacing, ~3 voxels, stays well below ``radius``)."""
        if self.tree is None or len(self.obj.points) > TREE_REBUILD_GROWTH * self.tree_points:
            self.tree, self.tree_points = cKDTree(self.obj.points[::3]), len(self.obj.points)
        probe = points[:: max(1, len(points) // samples)]
        return float(np.mean(self.tree.query(probe, distance_upper_bound=radius)[0] <= radius))


def _box_containment(a: _Object, b: _Object) -> float:
    """Volume of the intersection of the two objects' boxes over the smaller box's volume."""
    (lo_a, hi_a), (lo_b, hi_b) = a.bounds(), b.bounds()
    inter = np.prod(np.clip(np.minimum(hi_a, hi_b) - np.maximum(lo_a, lo_b), 0.0, None))
    smaller = min(np.prod(hi_a - lo_a), np.prod(hi_b - lo_b))
    return float(inter / smaller) if smaller > 0 else 0.0


def _crop(frame: RGBDFrame, det: Detection, longest: int = 256) -> np.ndarray:
    """The colour image (h, w, 3) inside the detection's pixel box, every k-th pixel so that
    its longest side is at most ``longest`` (an image labeller resizes it anyway)."""
    v, u = np.divmod(det.pixels, det.mask.shape[1])
    box = frame.color[v.min() : v.max() + 1, u.min() : u.max() + 1]
    step = max(1, -(-max(box.shape[:2]) // longest))
    return box[::step, ::step].copy()


def _labels_agree(a: str | None, b: MapObject) -> bool:
    return a is None or not b.label_votes or a == b.label


def _absorb(target: MapObject, other: MapObject, crops: int) -> None:
    """Fuse ``other`` into ``target``: points, colours, label votes, detections, the largest
    ``crops`` crops, and the embedding as the detection-weighted mean (re-normalised)."""
    target.crops = sorted(target.crops + other.crops, key=lambda c: -c[0])[:crops]
    target.points = np.vstack([target.points, other.points])
    target.colors = np.vstack([target.colors, other.colors])
    mean = target.detections * target.embedding + other.detections * other.embedding
    target.embedding = mean / max(np.linalg.norm(mean), 1e-12)
    target.detections += other.detections
    for label, n in other.label_votes.items():
        target.label_votes[label] = target.label_votes.get(label, 0) + n


class MapBuilder:
    """Incremental fusion: ``add(frame, detections)`` per frame, then ``finish()``."""

    def __init__(self, params: FusionParameters | None = None) -> None:
        self.params = params or FusionParameters()
        self.objects: list[_Object] = []
        self.frames = 0

    def _cloud(self, frame: RGBDFrame, det: Detection):
        p = self.params
        s = p.pixel_stride  # every s-th pixel: at 1 m they are ~5 mm apart, about the voxel
        v, u = np.divmod(det.pixels, det.mask.shape[1])
        points, flat = frame.points_at(det.pixels[(v % s == 0) & (u % s == 0)])
        points, colors = voxel_downsample(points, p.voxel, frame.colors(flat))
        if len(points) < p.min_points:
            return None
        if det.connected:  # already one Euclidean cluster (tabletop)
            return points, colors
        keep = dense_clusters(points, p.dbscan_eps, p.dbscan_min_points)
        return points[keep], colors[keep]

    def _near(self, lo: np.ndarray, hi: np.ndarray) -> list[_Object]:
        """The objects whose boxes come within ``overlap_radius`` of the box [lo, hi]."""
        if not self.objects:
            return []
        r = self.params.overlap_radius
        boxes = np.array([o.bounds() for o in self.objects])  # (M, 2, 3)
        close = np.all(boxes[:, 0] - r <= hi, axis=1) & np.all(lo <= boxes[:, 1] + r, axis=1)
        return [o for o, c in zip(self.objects, close, strict=True) if c]

    def add(self, frame: RGBDFrame, detections: list[Detection]) -> None:
        """Fuse one frame's detections (module doc)."""
        p = self.params
        for det in detections:
            cloud = self._cloud(frame, det)
            if cloud is None:
                continue
            points, colors = cloud
            best, best_score = None, -np.inf
            for o in self._near(points.min(axis=0), points.max(axis=0)):
                if not _labels_agree(det.label, o.obj):
                    continue
                g = o.overlap(points, p.overlap_radius, p.overlap_samples)
                if g < p.min_overlap:
                    continue
                score = g + float(det.embedding @ o.obj.embedding)
                if score > best_score:
                    best, best_score = o, score
            votes = {det.label: 1} if det.label is not None else {}
            crops = [(len(det.pixels), _crop(frame, det))] if p.crops_per_object > 0 else []
            seen = MapObject("", points, colors, det.embedding.copy(), votes, crops=crops)
            if best is not None and best_score >= p.merge_threshold:
                _absorb(best.obj, seen, p.crops_per_object)
                best.grew(points)
            else:
                self.objects.append(_Object(seen))
        self.frames += 1
        if self.frames % p.denoise_every == 0:
            self._denoise()

    def _denoise(self) -> None:
        p = self.params
        for o in self.objects:
            pts, col = voxel_downsample(o.obj.points, p.voxel, o.obj.colors)
            keep = dense_clusters(pts, p.dbscan_eps, p.dbscan_min_points)
            o.obj.points, o.obj.colors = pts[keep], col[keep]
            o.changed()

    def _mergeable_pair(self, objects: list[_Object]) -> tuple[int, int] | None:
        """The first pair (i < j) the final merge pass joins (module doc), or None."""
        p = self.params
        for i, a in enumerate(objects):
            for j in range(i + 1, len(objects)):
                b = objects[j]
                if a.obj.label_votes and b.obj.label_votes and a.obj.label != b.obj.label:
                    continue
                overlap = max(
                    a.overlap(b.obj.points, p.overlap_radius, p.overlap_samples),
                    b.overlap(a.obj.points, p.overlap_radius, p.overlap_samples),
                )
                similar = float(a.obj.embedding @ b.obj.embedding) >= p.final_similarity
                if overlap >= p.final_overlap or (similar and _box_containment(a, b) >= p.final_box_overlap):
                    return i, j
        return None

    def finish(self) -> ObjectMap:
        """Denoise, drop rarely seen objects, merge over-segmented ones, name them."""
        p = self.params
        self._denoise()
        objects = [o for o in self.objects if o.obj.detections >= p.min_detections]
        while (pair := self._mergeable_pair(objects)) is not None:
            i, j = pair
            _absorb(objects[i].obj, objects[j].obj, p.crops_per_object)
            objects[i].changed()
            del objects[j]
        self.objects = objects
        self._denoise()
        result = ObjectMap([o.obj for o in objects], self.frames)
        result.name_by_labels()
        return result


def build_map(
    frames: Iterable[RGBDFrame],
    segmenter: Segmenter,
    params: FusionParameters | None = None,
    progress: Callable[[int], None] | None = None,
    skipped: list[str] | None = None,
) -> tuple[ObjectMap, float]:
    """Segment and fuse ``frames``; returns the map and the frames per second achieved. A frame
    in which the segmenter finds no table plane (``NoTablePlane``: the camera looked away from
    the table) is left out and its name appended to ``skipped``; when every frame is, the error
    is raised."""
    from semsafe.perception.segmentation import NoTablePlane

    builder = MapBuilder(params)
    elapsed, last_error, skipped = 0.0, None, skipped if skipped is not None else []
    for k, frame in enumerate(frames):
        t0 = time.perf_counter()
        try:
            builder.add(frame, segmenter.segment(frame))
        except NoTablePlane as exc:
            skipped.append(frame.name)
            last_error = exc
        elapsed += time.perf_counter() - t0
        if progress is not None:
            progress(k + 1)
    if last_error is not None and builder.frames == 0:
        raise last_error
    t0 = time.perf_counter()
    result = builder.finish()
    elapsed += time.perf_counter() - t0
    return result, builder.frames / max(elapsed, 1e-9)
