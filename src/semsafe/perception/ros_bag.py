"""RGB-D frames from ROS 1 and ROS 2 bags (MCAP or SQLite), read with ``rosbags`` (no ROS).

A frame is a colour image paired with the depth image nearest in header stamp (within
``pair_tolerance``), raw (``sensor_msgs/Image``) or compressed (``ros_images``), with:

- K (3, 3) from the depth stream's ``CameraInfo`` (``<namespace>/camera_info``; the colour's
  when depth has none); depth must be registered to colour (same size, e.g.
  ``aligned_depth_to_color``);
- T_world_camera, the transform base_frame <- camera frame at the stamp from ``/tf`` and
  ``/tf_static`` (``tf_buffer``), the camera frame being the depth header's ``frame_id`` (or
  ``--camera-frame``) and base_frame ``--base-frame`` (default: the root of its tree); with a
  hand-eye transform X = T_flange_camera instead T_base_flange(q(t)) @ X, q(t) the
  ``/joint_states`` at the stamp through the robot's kinematics (a camera on the wrist);
- ``q_robot``, the joint states at the stamp (interpolated), for self-masking;
- semsafe's own recordings add ``<namespace>/instance_ids`` (16UC1 instance masks) and
  ``/semsafe/recording`` (a ``std_msgs/String`` JSON {"robot", "held", "labels"}).

The bag is read twice: once for the small messages (transforms, camera info, joint states),
then streaming the images, so memory holds a few frames whatever the bag's length. Topics are
found when the bag has one colour and one depth stream; otherwise, and for every missing
topic or transform, a ``FrameError`` names what the bag has.
"""

from __future__ import annotations

import json
from collections import deque
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from semsafe.exceptions import FrameError
from semsafe.perception.frame_source import SourceOptions
from semsafe.perception.rgbd_frame import RGBDFrame
from semsafe.perception.ros_images import color_from_message, depth_from_message, ids_from_message
from semsafe.perception.tf_buffer import TransformBuffer

IMAGE_TYPES = ("sensor_msgs/msg/Image", "sensor_msgs/msg/CompressedImage")
RECORDING_TOPIC = "/semsafe/recording"
MASK_SUFFIX = "/instance_ids"


def namespace(topic: str) -> str:
    """The camera namespace of an image topic: ``/cam/color/image_raw[/compressed]`` -> ``/cam/color``."""
    for tail in ("/compressedDepth", "/compressed"):
        if topic.endswith(tail):
            topic = topic[: -len(tail)]
    return topic.rsplit("/", 1)[0]


def stamp_seconds(header) -> float:
    """A header's stamp [s]."""
    return header.stamp.sec + 1e-9 * header.stamp.nanosec


def _matrix_field(msg, lower: str) -> np.ndarray:
    """A CameraInfo array field: ``k`` in ROS 2, ``K`` in ROS 1."""
    return np.asarray(
        getattr(msg, lower, None) if hasattr(msg, lower) else getattr(msg, lower.upper()), float
    )


def _is_depth_topic(topic: str) -> bool:
    return "depth" in topic.lower() and not topic.endswith(MASK_SUFFIX)


class BagSource:
    """The frames of one bag (module doc)."""

    def __init__(self, path: str | Path, options: SourceOptions) -> None:
        from rosbags.highlevel import AnyReader, AnyReaderError
        from rosbags.typesys import Stores, get_typestore

        self.path, self.options = Path(path), options
        self._open = lambda: AnyReader([self.path], default_typestore=get_typestore(Stores.ROS2_HUMBLE))
        try:
            with self._open() as reader:
                self._choose_topics(reader)
                self._read_small_messages(reader)
        except (AnyReaderError, OSError) as exc:
            raise FrameError(str(path), f"not a readable ROS bag: {exc}") from exc
        kind = "ROS 1 bag" if self.path.suffix == ".bag" else "ROS 2 bag"
        self.description = f"{kind} {path} ({self.color_topic} + {self.depth_topic})"
        self.unpaired = 0

    # -- pass 1 -----------------------------------------------------------------------------
    def _choose_topics(self, reader) -> None:
        types = {c.topic: c.msgtype for c in reader.connections}
        images = sorted(t for t, m in types.items() if m in IMAGE_TYPES and not t.endswith(MASK_SUFFIX))
        listing = ", ".join(images) or "none"

        def pick(given: str | None, depth: bool) -> str:
            what = "depth" if depth else "colour"
            if given is not None:
                if types.get(given) not in IMAGE_TYPES:
                    raise FrameError(
                        given, f"no {what} image topic {given!r} in the bag; image topics: {listing}"
                    )
                return given
            found = [t for t in images if _is_depth_topic(t) == depth]
            if len(found) != 1:
                flag = "--depth-topic" if depth else "--color-topic"
                raise FrameError(
                    str(self.path),
                    f"{len(found)} {what} image topics, name one with {flag}; image topics: {listing}",
                )
            return found[0]

        self.color_topic, self.depth_topic = (
            pick(self.options.color_topic, False),
            pick(self.options.depth_topic, True),
        )
        infos = [t for t, m in types.items() if m == "sensor_msgs/msg/CameraInfo"]
        candidates = [
            namespace(self.depth_topic) + "/camera_info",
            namespace(self.color_topic) + "/camera_info",
        ]
        self.info_topic = next((t for t in candidates if t in infos), infos[0] if len(infos) == 1 else None)
        if self.info_topic is None:
            raise FrameError(
                str(self.path),
                f"no CameraInfo for {self.depth_topic} (looked for {candidates[0]}); "
                f"CameraInfo topics: {', '.join(infos) or 'none'}",
            )
        mask = namespace(self.color_topic) + MASK_SUFFIX
        self.mask_topic = mask if types.get(mask) == "sensor_msgs/msg/Image" else None
        count = sum(c.msgcount for c in reader.connections if c.topic == self.color_topic)
        self.expected_frames = self.options.expected(count)

    def _read_small_messages(self, reader) -> None:
        wanted = {"/tf", "/tf_static", "/joint_states", RECORDING_TOPIC, self.info_topic}
        self.tf = TransformBuffer(tolerance=max(self.options.pair_tolerance, 0.05))
        self.K, self.robot_info, self.labels = None, None, {}
        joint_times, joint_positions = [], []
        for conn, _, raw in reader.messages([c for c in reader.connections if c.topic in wanted]):
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.topic in ("/tf", "/tf_static"):
                for tr in msg.transforms:
                    r, p = tr.transform.rotation, tr.transform.translation
                    self.tf.add(
                        tr.header.frame_id,
                        tr.child_frame_id,
                        stamp_seconds(tr.header),
                        (p.x, p.y, p.z),
                        (r.x, r.y, r.z, r.w),
                        conn.topic == "/tf_static",
                    )
            elif conn.topic == self.info_topic and self.K is None:
                self.K = _matrix_field(msg, "k").reshape(3, 3)
            elif conn.topic == "/joint_states":
                joint_times.append(stamp_seconds(msg.header))
                joint_positions.append(np.asarray(msg.position, float))
            elif conn.topic == RECORDING_TOPIC:
                try:
                    info = json.loads(msg.data)
                except ValueError as exc:
                    raise FrameError(RECORDING_TOPIC, f"not a JSON document: {exc}") from exc
                self.robot_info = {"robot": info.get("robot", "fr3"), "held": info.get("held")}
                self.labels = {int(k): str(v) for k, v in info.get("labels", {}).items()}
        if len({len(q) for q in joint_positions}) > 1:
            raise FrameError("/joint_states", "joint state messages name different numbers of joints")
        order = np.argsort(joint_times, kind="stable")
        self.joint_times = np.asarray(joint_times)[order]
        self.joint_positions = np.array(joint_positions, float)[order] if joint_times else np.zeros((0, 0))
        if self.options.hand_eye is not None and not len(self.joint_times):
            raise FrameError(str(self.path), "--hand-eye needs /joint_states in the bag; it has none")
        self._camera_pose = self._wrist_pose if self.options.hand_eye is not None else self._tf_pose

    # -- per frame --------------------------------------------------------------------------
    def joints_at(self, t: float) -> np.ndarray | None:
        """q (n,) [rad] at t [s], linear between the two joint states around it (exact at a
        sample's stamp); None when the bag has none within the tolerance."""
        times = self.joint_times
        if not len(times) or t < times[0] - self.tf.tolerance or t > times[-1] + self.tf.tolerance:
            return None
        k = int(np.searchsorted(times, t))
        if k < len(times) and times[k] == t:
            return self.joint_positions[k].copy()
        if k == 0 or k == len(times):
            return self.joint_positions[min(k, len(times) - 1)].copy()
        w = (t - times[k - 1]) / (times[k] - times[k - 1])
        return (1 - w) * self.joint_positions[k - 1] + w * self.joint_positions[k]

    def _tf_pose(self, camera_frame: str, t: float, q: np.ndarray | None) -> np.ndarray:
        if not self.tf.frames:
            raise FrameError(
                str(self.path), "no camera poses: the bag has no /tf or /tf_static (or give --hand-eye)"
            )
        base = self.options.base_frame or self.tf.root_of(camera_frame)
        return self.tf.lookup(base, camera_frame, t)

    def _wrist_pose(self, camera_frame: str, t: float, q: np.ndarray | None) -> np.ndarray:
        from semsafe.perception.wrist_camera import flange_pose

        if q is None:
            raise FrameError(
                f"t = {t:.3f} s", "no /joint_states at this frame's time for the wrist camera's pose"
            )
        robot = self.options.robot or (self.robot_info or {}).get("robot", "fr3")
        return flange_pose(robot, q) @ self.options.hand_eye

    def _frame(self, index: int, color_msg, depth_msg, mask_msg) -> RGBDFrame:
        name = f"{index:06d}"
        t = stamp_seconds(color_msg.header)
        camera_frame = self.options.camera_frame or depth_msg.header.frame_id
        q = self.joints_at(t)
        return RGBDFrame(
            name=name,
            color=color_from_message(color_msg, name),
            depth=depth_from_message(depth_msg, name),
            intrinsics=self.K,
            T_world_camera=self._camera_pose(camera_frame, t, q),
            masks=None if mask_msg is None else ids_from_message(mask_msg, name),
            labels=self.labels if mask_msg is not None else {},
            q_robot=q,
            time=t,
        )

    # -- pass 2 -----------------------------------------------------------------------------
    def _paired(self) -> Iterator[tuple]:
        """(colour, depth, mask or None) messages in time order, streaming (module doc)."""
        tol = self.options.pair_tolerance
        colors: deque = deque()
        depths: deque = deque()
        masks: dict[float, object] = {}
        last_mask = -np.inf if self.mask_topic else np.inf
        topics = {self.color_topic, self.depth_topic, self.mask_topic}
        with self._open() as reader:
            conns = [c for c in reader.connections if c.topic in topics]
            stream = ((c.topic, reader.deserialize(raw, c.msgtype)) for c, _, raw in reader.messages(conns))
            for topic, msg in stream:
                t = stamp_seconds(msg.header)
                if topic == self.mask_topic:
                    masks[t], last_mask = msg, max(last_mask, t)
                else:
                    (colors if topic == self.color_topic else depths).append((t, msg))
                while colors:
                    tc, _c = colors[0]
                    while depths and depths[0][0] < tc - tol:
                        depths.popleft()
                    seen = depths and depths[-1][0] >= tc and last_mask >= tc
                    decided = seen or colors[-1][0] > tc + max(1.0, 10 * tol)
                    if not decided:
                        break
                    yield from self._emit(colors.popleft(), depths, masks, tol)
            while colors:
                yield from self._emit(colors.popleft(), depths, masks, tol)

    def _emit(self, color, depths: deque, masks: dict, tol: float) -> Iterator[tuple]:
        tc, c = color
        best = min(depths, key=lambda d: abs(d[0] - tc), default=None)
        if best is None or abs(best[0] - tc) > tol:
            self.unpaired += 1
            return
        while depths and depths[0][0] <= best[0]:
            depths.popleft()
        for old in [t for t in masks if t < tc]:
            del masks[old]
        yield c, best[1], masks.pop(tc, None)

    def __iter__(self) -> Iterator[RGBDFrame]:
        self.unpaired = 0
        return (self._frame(i, *msgs) for i, msgs in self.options.kept(enumerate(self._paired())))
