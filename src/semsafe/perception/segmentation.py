"""Instance segmentation of RGB-D frames behind one interface: ``segment(frame) -> detections``.

- ``oracle``: the frame's instance masks (rendered, or given in ``masks/``) with their labels.
- ``tabletop`` (default for real data, no model weights): the frame's points in the world
  frame, downsampled to ``voxel``; the table is the largest near-horizontal plane (RANSAC on a
  subsample, |n . z| >= ``min_up``, refined); what stands on it (``min_height`` to
  ``max_height`` above it) is split into Euclidean clusters (``cluster_radius``) whose
  neighbours also agree in chromaticity (r, g, b) / (r + g + b) within ``max_chroma_step``, so
  touching objects of different colours part while the lit and shaded faces of one object
  stay together; every cluster of at least ``min_pixels`` pixels is a detection.
- ``sam``: Segment Anything's automatic mask generator on the colour image, from a
  checkpoint file the user supplies (the ``sam`` extra: ``pip install "semsafe[sam]"``;
  nothing is downloaded). Each mask is a detection without a label.

Every detection also carries a colour embedding (an L2-normalised hue-saturation histogram of
its pixels), the visual term of the fusion's similarity.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np

from semsafe.exceptions import SemsafeError, UnknownNameError
from semsafe.perception.cloud_ops import euclidean_clusters, ransac_plane, voxel_keys
from semsafe.perception.rgbd_frame import RGBDFrame, pixel_grid

SEGMENTERS = ("oracle", "tabletop", "sam")


@dataclass(frozen=True)
class Detection:
    """One segment of one frame: pixel mask (H, W), oracle label or None, embedding (65,)."""

    mask: np.ndarray
    label: str | None
    embedding: np.ndarray
    pixels: np.ndarray | None = None
    """Flat (row-major) indices of the mask's pixels; computed from the mask when not given."""
    connected: bool = False
    """The segmenter guarantees one spatially connected cluster (fusion need not denoise it)."""

    def __post_init__(self) -> None:
        if self.pixels is None:
            object.__setattr__(self, "pixels", np.flatnonzero(self.mask))


class Segmenter(Protocol):
    def segment(self, frame: RGBDFrame) -> list[Detection]: ...


def color_embedding(colors: np.ndarray, hue_bins: int = 16, saturation_bins: int = 4) -> np.ndarray:
    """L2-normalised hue x saturation histogram (hue_bins * saturation_bins + 1,) of colours
    (N, 3) uint8, dark pixels (value < 0.15) in the last bin: brightness, and so shading, is
    left out, so the lit and the shaded side of an object look alike."""
    hue, saturation, value = _hsv(colors.reshape(-1, 3).astype(float) / 255.0)
    h = np.minimum((hue * hue_bins).astype(np.int64), hue_bins - 1)
    sat = np.minimum((saturation * saturation_bins).astype(np.int64), saturation_bins - 1)
    index = np.where(value < 0.15, hue_bins * saturation_bins, h * saturation_bins + sat)
    hist = np.bincount(index, minlength=hue_bins * saturation_bins + 1).astype(float)
    return hist / max(np.linalg.norm(hist), 1e-12)


def _hsv(rgb: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hue, saturation and value in [0, 1] (N,) of colours rgb (N, 3) in [0, 1] (the hexcone
    model; hue 0 for greys)."""
    value = rgb.max(axis=1)
    chroma = value - rgb.min(axis=1)
    saturation = np.where(value > 0, chroma / np.maximum(value, 1e-12), 0.0)
    r, g, b = rgb.T
    c = np.maximum(chroma, 1e-12)
    sector = np.where(
        value == r, ((g - b) / c) % 6.0, np.where(value == g, (b - r) / c + 2.0, (r - g) / c + 4.0)
    )
    hue = np.where(chroma > 0, sector / 6.0, 0.0)
    return hue, saturation, value


def _detection(frame: RGBDFrame, mask: np.ndarray, label: str | None, connected: bool = False) -> Detection:
    pixels = np.flatnonzero(mask)
    colors = frame.colors(pixels[:: max(1, len(pixels) // 2000)])
    return Detection(mask, label, color_embedding(colors), pixels, connected)


@dataclass(frozen=True)
class OracleSegmenter:
    """The frame's instance masks; ids without ``min_pixels`` valid pixels are left out."""

    min_pixels: int = 50

    def segment(self, frame: RGBDFrame) -> list[Detection]:
        if frame.masks is None:
            raise SemsafeError(f"frame {frame.name}: the oracle segmenter needs instance masks (masks/)")
        out = []
        for k in np.unique(frame.masks):
            if k == 0:
                continue
            mask = (frame.masks == k) & frame.valid
            if mask.sum() >= self.min_pixels:
                out.append(_detection(frame, mask, frame.labels.get(int(k), f"instance {k}")))
        return out


PLANES_TRIED = 8
"""Planes the tabletop segmenter peels off, largest first, looking for a horizontal one (a
wrist camera facing a monitor and a laptop sees several large upright planes first)."""


class NoTablePlane(SemsafeError):
    """A frame in which the tabletop segmenter finds no horizontal support plane."""


@dataclass(frozen=True)
class TabletopSegmenter:
    """Table-plane removal and Euclidean clustering (module doc); lengths in metres."""

    voxel: float = 0.008
    plane_tolerance: float = 0.008
    min_up: float = 0.85
    min_height: float = 0.008
    max_height: float = 0.8
    cluster_radius: float = 0.015
    max_chroma_step: float = 0.08
    min_pixels: int = 200
    ransac_points: int = 3000
    pixel_stride: int = 3
    seed: int = 0

    def segment(self, frame: RGBDFrame) -> list[Detection]:
        points, flat = frame.points(pixel_grid(frame.depth.shape, self.pixel_stride))
        if len(points) < 3:
            return []
        _, first, voxel_of = np.unique(voxel_keys(points, self.voxel), return_index=True, return_inverse=True)
        centres = points[first]
        rng = np.random.default_rng(self.seed)
        normal, d = self._table(centres, rng)
        height = centres @ normal + d
        above = np.flatnonzero((height > self.min_height) & (height < self.max_height))
        rgb = frame.colors(flat[first[above]]).astype(float) + 1.0
        chroma = rgb / rgb.sum(axis=1, keepdims=True)  # shading scales r, g, b alike
        out = []
        for cluster in euclidean_clusters(
            centres[above], self.cluster_radius, 1, chroma, self.max_chroma_step
        ):
            in_cluster = np.zeros(len(centres), dtype=bool)
            in_cluster[above[cluster]] = True
            pixels = flat[in_cluster[voxel_of]]
            if len(pixels) * self.pixel_stride**2 < self.min_pixels:
                continue
            out.append(_detection(frame, self._fill(pixels, frame), None, connected=True))
        return out

    def _fill(self, pixels: np.ndarray, frame: RGBDFrame) -> np.ndarray:
        """Full-resolution mask (H, W) from the stride grid's pixels: each grid pixel claims
        its stride x stride block where depth agrees within ``cluster_radius``."""
        h, w = frame.depth.shape
        s = self.pixel_stride
        v, u = np.divmod(pixels, w)
        mask = np.zeros((h, w), dtype=bool)
        z = frame.depth
        for dv in range(s):
            for du in range(s):
                vv, uu = np.minimum(v + dv, h - 1), np.minimum(u + du, w - 1)
                ok = np.abs(z[vv, uu] - z[v, u]) < self.cluster_radius
                mask[vv[ok], uu[ok]] = True
        return mask & frame.valid

    def _table(self, points: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, float]:
        """The largest near-horizontal plane, normal pointing up (+z)."""
        sample = points[rng.choice(len(points), min(self.ransac_points, len(points)), replace=False)]
        remaining = sample
        for _ in range(PLANES_TRIED):
            if len(remaining) < 3:
                break
            normal, d, inliers = ransac_plane(remaining, self.plane_tolerance, rng=rng)
            if abs(normal[2]) >= self.min_up:
                return (normal, d) if normal[2] > 0 else (-normal, -d)
            remaining = remaining[~inliers]
        raise NoTablePlane("no table plane found: the tabletop segmenter needs a horizontal support surface")


class SamSegmenter:
    """Segment Anything's automatic masks from a user-supplied checkpoint (module doc)."""

    def __init__(
        self, checkpoint: str, model_type: str = "vit_b", min_pixels: int = 200, **generator_options
    ) -> None:
        try:
            from segment_anything import SamAutomaticMaskGenerator, sam_model_registry
        except ImportError as exc:
            raise SemsafeError(
                'the sam segmenter needs `pip install "semsafe[sam]"` and --sam-checkpoint'
            ) from exc
        if model_type not in sam_model_registry:
            raise UnknownNameError("SAM model type", model_type, sorted(sam_model_registry))
        if not Path(checkpoint).is_file():
            raise SemsafeError(f"SAM checkpoint {checkpoint} is not a file (weights are never downloaded)")
        model = sam_model_registry[model_type](checkpoint=str(checkpoint))
        # generator_options: SamAutomaticMaskGenerator's own (points_per_side, pred_iou_thresh, ...)
        self.generator = SamAutomaticMaskGenerator(model, **generator_options)
        self.min_pixels = min_pixels

    def segment(self, frame: RGBDFrame) -> list[Detection]:
        out = []
        for m in self.generator.generate(frame.color):
            mask = np.asarray(m["segmentation"], bool) & frame.valid
            if mask.sum() >= self.min_pixels:
                out.append(_detection(frame, mask, None))
        return out


def make_segmenter(name: str, sam_checkpoint: str | None = None) -> Segmenter:
    """The segmenter called ``name`` (``SEGMENTERS``)."""
    if name == "oracle":
        return OracleSegmenter()
    if name == "tabletop":
        return TabletopSegmenter()
    if name == "sam":
        if not sam_checkpoint:
            raise SemsafeError("the sam segmenter needs --sam-checkpoint PATH (never downloaded)")
        return SamSegmenter(sam_checkpoint)
    raise UnknownNameError("segmenter", name, SEGMENTERS)
