"""Labels put on any segmenter's detections: the renderer's (oracle) or none at all.

``OracleLabelled(segmenter)`` runs the segmenter, then gives each detection the label of the
instance id that most of its pixels carry in the frame's masks (``RGBDFrame.masks`` and
``labels``): perfect recognition on imperfect segmentation, so a ``tabletop`` map can be scored
end to end without model weights. A detection most of whose pixels are background (id 0:
table, robot, nothing) stays unlabelled. ``Unlabelled(segmenter)`` drops every label, so
every object is unnamed (``object_1``, ...): how a map looks to a reasoner with no labeller.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from semsafe.exceptions import SemsafeError
from semsafe.perception.rgbd_frame import RGBDFrame
from semsafe.perception.segmentation import Detection, Segmenter


def majority_label(frame: RGBDFrame, pixels: np.ndarray) -> str | None:
    """The label of the most frequent instance id over the flat ``pixels``, None for background."""
    if frame.masks is None:
        raise SemsafeError(f"frame {frame.name}: oracle labels need instance masks (masks/)")
    ids = frame.masks.reshape(-1)[pixels]
    if ids.size == 0:
        return None
    winner = int(np.bincount(ids.clip(0)).argmax())
    return None if winner == 0 else frame.labels.get(winner, f"instance {winner}")


@dataclass(frozen=True)
class OracleLabelled:
    """A segmenter whose detections are labelled by majority vote of the instance masks."""

    segmenter: Segmenter

    def segment(self, frame: RGBDFrame) -> list[Detection]:
        return [replace(d, label=majority_label(frame, d.pixels)) for d in self.segmenter.segment(frame)]


@dataclass(frozen=True)
class Unlabelled:
    """A segmenter whose detections carry no label."""

    segmenter: Segmenter

    def segment(self, frame: RGBDFrame) -> list[Detection]:
        return [replace(d, label=None) for d in self.segmenter.segment(frame)]
