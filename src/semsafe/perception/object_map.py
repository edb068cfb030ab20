"""The object-level map: one fused point cloud, label and embedding per object.

On disk either a folder (``index.json`` and one ``NAME.ply`` per object, points in the world
frame [m]) or a single ``.npz``. ``summary`` gives the ``semsafe map --json`` document and
``viz.object_map_view`` draws a PNG of the map seen from above.
"""

from __future__ import annotations

import json
import logging
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from semsafe.exceptions import FrameError
from semsafe.geometry.fitting.cloud_units import implausible_extent
from semsafe.geometry.pointcloud_io import load_points, save_points

log = logging.getLogger(__name__)


@dataclass
class MapObject:
    """One fused object: points (N, 3) [m], colours (N, 3) uint8, label votes, embedding."""

    name: str
    points: np.ndarray
    colors: np.ndarray
    embedding: np.ndarray
    label_votes: dict[str, int] = field(default_factory=dict)
    detections: int = 1
    crops: list[tuple[int, np.ndarray]] = field(default_factory=list, repr=False)
    """(mask pixels, RGB crop (h, w, 3) uint8) of the object's largest detections, kept in
    memory for an image labeller (``clip_labels``); not saved with the map."""

    @property
    def label(self) -> str:
        """The most voted label ("object" when no detection had one)."""
        return max(self.label_votes, key=lambda k: (self.label_votes[k], k)) if self.label_votes else "object"

    def summary(self) -> dict[str, Any]:
        lo, hi = self.points.min(axis=0), self.points.max(axis=0)
        return {
            "name": self.name,
            "label": self.label,
            "points": len(self.points),
            "centroid": self.points.mean(axis=0).round(4).tolist(),
            "extent": (hi - lo).round(4).tolist(),
        }


@dataclass
class ObjectMap:
    """The objects of a map and how many frames built it."""

    objects: list[MapObject]
    frames: int = 0

    def summary(self) -> list[dict[str, Any]]:
        return [o.summary() for o in self.objects]

    def name_by_labels(self) -> None:
        """Name every object by its label, numbered where several share one (cup_1, cup_2)."""
        counts: dict[str, int] = {}
        for o in self.objects:
            counts[o.label] = counts.get(o.label, 0) + 1
        seen: dict[str, int] = {}
        for o in self.objects:
            seen[o.label] = seen.get(o.label, 0) + 1
            o.name = o.label if counts[o.label] == 1 else f"{o.label}_{seen[o.label]}"

    def rename(self, names: dict[str, str]) -> None:
        """Give objects the user's names (``{old name or label: new name}``)."""
        for o in self.objects:
            new = names.get(o.name) or names.get(o.label)
            if new:
                o.name = new
                o.label_votes = {new: o.detections}

    def save(self, path: str | Path) -> None:
        """Write a folder (index.json + one .ply per object) or, for ``*.npz``, one file."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.suffix == ".npz":
            arrays: dict[str, np.ndarray] = {}
            for k, o in enumerate(self.objects):
                arrays[f"points_{k}"], arrays[f"colors_{k}"], arrays[f"embedding_{k}"] = (
                    o.points,
                    o.colors,
                    o.embedding,
                )
            np.savez_compressed(path, index=np.array(json.dumps(self._index())), **arrays)
            return
        path.mkdir(parents=True, exist_ok=True)
        index = self._index()
        for o, entry in zip(self.objects, index["objects"], strict=True):
            save_points(path / entry["file"], o.points)
        (path / "index.json").write_text(json.dumps(index, indent=1))

    def _index(self) -> dict[str, Any]:
        files = [f"{k:03d}_{re.sub(r'[^A-Za-z0-9_-]+', '_', o.name)}.ply" for k, o in enumerate(self.objects)]
        return {
            "frames": self.frames,
            "objects": [
                {
                    "name": o.name,
                    "label_votes": o.label_votes,
                    "detections": o.detections,
                    "embedding": o.embedding.tolist(),
                    "file": f,
                }
                for o, f in zip(self.objects, files, strict=True)
            ],
        }


def load_map(path: str | Path) -> ObjectMap:
    """Read a map written by ``ObjectMap.save``; problems raise ``FrameError`` naming the file."""
    path = Path(path)
    try:
        if path.suffix == ".npz":
            with np.load(path) as data:
                index = json.loads(str(data["index"]))
                arrays = [(data[f"points_{k}"], data[f"colors_{k}"]) for k in range(len(index["objects"]))]
            for (pts, _), entry in zip(arrays, index["objects"], strict=True):
                if warning := implausible_extent(pts):
                    log.warning("%s, object %s: %s", path, entry.get("name"), warning)
        else:
            index = json.loads((path / "index.json").read_text())
            arrays = []
            for entry in index["objects"]:
                pts = load_points(path / entry["file"])
                arrays.append((pts, np.full((len(pts), 3), 128, np.uint8)))
        objects = [
            MapObject(
                e["name"],
                np.asarray(pts, float),
                np.asarray(col, np.uint8),
                np.asarray(e["embedding"], float),
                {str(k): int(v) for k, v in e["label_votes"].items()},
                int(e["detections"]),
            )
            for e, (pts, col) in zip(index["objects"], arrays, strict=True)
        ]
    except (OSError, KeyError, ValueError, TypeError) as exc:
        raise FrameError(str(path), f"not an object map: {exc}") from exc
    return ObjectMap(objects, int(index.get("frames", 0)))
