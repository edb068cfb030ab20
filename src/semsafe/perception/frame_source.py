"""Where frames come from: one interface for folders, bags, TUM RGB-D and live cameras.

A ``FrameSource`` yields ``RGBDFrame``s in time order (colour (H, W, 3) uint8, depth (H, W)
[m], K (3, 3), T_world_camera (4, 4), ``time`` [s] where the source stamps frames), streaming:
a source holds a few frames at a time, never a whole recording. ``robot_info`` is what the
recording says of the robot in the frames and what it holds (``robot.json``'s
{"robot", "held"}), or None. ``open_source(spec, options)`` picks the source from ``spec``:

    a folder                semsafe, Replica or ScanNet layout (``frame_folder``), or TUM
                            RGB-D (``rgb.txt`` + ``depth.txt``, ``tum_rgbd``)
    a .bag file             ROS 1 bag (``ros_bag``)
    a folder with metadata.yaml, or a .mcap / .db3 file
                            ROS 2 bag, MCAP or SQLite (``ros_bag``)
    realsense:[SERIAL]      a live Intel RealSense (``realsense_camera``)
    orbbec:[SERIAL]         a live Orbbec camera (``orbbec_camera``)

The batch pipeline (``semsafe perceive``) and the live map read the same interface.
"""

from __future__ import annotations

from collections.abc import Iterator
from itertools import islice
from pathlib import Path

from semsafe.exceptions import FrameError
from semsafe.perception.rgbd_frame import RGBDFrame
from semsafe.perception.source_options import FrameSource, SourceOptions

__all__ = ["LIVE_PREFIXES", "FolderSource", "FrameSource", "SourceOptions", "open_source"]

LIVE_PREFIXES = ("realsense:", "orbbec:")


class FolderSource:
    """A frame folder (semsafe, Replica or ScanNet layout)."""

    def __init__(self, folder: str | Path, options: SourceOptions) -> None:
        from semsafe.perception.frame_folder import detect_layout, load_robot_info

        self.folder, self.options = Path(folder), options
        self.description = f"{detect_layout(folder)} frames {folder}"
        self.robot_info = load_robot_info(folder)
        images = self.folder / ("results" if (self.folder / "results").is_dir() else "color")
        count = sum(1 for p in images.iterdir() if not p.name.startswith("depth")) if images.is_dir() else 0
        self.expected_frames = options.expected(count)

    def __iter__(self) -> Iterator[RGBDFrame]:
        from semsafe.perception.frame_folder import iter_frames
        from semsafe.perception.wrist_camera import on_wrist

        frames = islice(iter_frames(self.folder, self.options.stride), self.options.max_frames)
        return on_wrist(frames, self.robot_info, self.options)


def open_source(spec: str, options: SourceOptions | None = None) -> FrameSource:
    """The source ``spec`` names (module doc)."""
    options = options or SourceOptions()
    if spec.startswith(LIVE_PREFIXES):
        kind, serial = spec.split(":", 1)
        if kind == "realsense":
            from semsafe.perception.realsense_camera import RealSenseSource

            return RealSenseSource(serial or None, options)
        from semsafe.perception.orbbec_camera import OrbbecSource

        return OrbbecSource(serial or None, options)
    path = Path(spec)
    if not path.exists():
        raise FrameError(spec, "no such folder, bag or camera (realsense:, orbbec:)")
    if path.suffix in (".bag", ".mcap", ".db3") or (path / "metadata.yaml").exists():
        from semsafe.perception.ros_bag import BagSource

        return BagSource(path, options)
    if (path / "rgb.txt").exists() and (path / "depth.txt").exists():
        from semsafe.perception.tum_rgbd import TumSource

        return TumSource(path, options)
    return FolderSource(path, options)
