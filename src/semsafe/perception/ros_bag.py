"""RGB-D frames from ROS 1 and ROS 2 bags (MCAP or SQLite), read with ``rosbags`` (no ROS).

A frame is a colour image paired with the depth image nearest in header stamp (within
``pair_tolerance``), raw (``sensor_msgs/Image``) or compressed (``ros_images``), with:

- K (3, 3) from the depth stream's ``CameraInfo`` (``<namespace>/camera_info``; the colour's
  when depth has none); depth must be registered to colour (same size, e.g.
  ``aligned_depth_to_color``);
- T_world_camera, the transform base_frame <- camera frame at the stamp from ``/tf`` and
  ``/tf_static`` (``tf_buffer``), the camera frame being the depth header's ``frame_id`` (or
  ``--camera-frame``) and base_frame ``--base-frame`` (default: the root of its tree); with a
  hand-eye transform X = T_tcp_camera instead T_base_tcp(q(t)) @ X, q(t) the
  ``/joint_states`` at the stamp through the robot's kinematics (a camera on the wrist);
- ``q_robot``, the joint states at the stamp (interpolated), for self-masking;
- semsafe's own recordings add ``<namespace>/instance_ids`` (16UC1 instance masks) and a JSON
  {"robot", "held", "labels"}: in a ROS 2 bag's metadata (``custom_data``, key
  ``semsafe.recording``), in a ROS 1 bag on ``/semsafe/recording`` (``std_msgs/String``).

The bag is read in one pass, in time order, so memory holds a few frames whatever its length:
a frame waits only until the transforms (or joint states) that pose it have come. Topics are
found when the bag has one colour and one depth stream; otherwise, and for every missing
topic or transform, a ``FrameError`` names what the bag has.
"""

from __future__ import annotations

import bisect
import json
from collections import deque
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from semsafe.exceptions import FrameError
from semsafe.perception.rgbd_frame import RGBDFrame
from semsafe.perception.ros_images import color_from_message, depth_from_message, ids_from_message
from semsafe.perception.source_options import SourceOptions
from semsafe.perception.tf_buffer import TransformBuffer

IMAGE_TYPES = ("sensor_msgs/msg/Image", "sensor_msgs/msg/CompressedImage")
RECORDING_TOPIC = "/semsafe/recording"
RECORDING_KEY = "semsafe.recording"
FLUSH = object()
WAIT = 1.0
"""[s] The longest a paired frame waits for the transforms and joint states that pose it."""
"""The end of the stream (``BagSource._paired``)."""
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
    return np.asarray(getattr(msg, lower) if hasattr(msg, lower) else getattr(msg, lower.upper()), float)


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
                self._read_recording_info(reader)
        except (AnyReaderError, OSError) as exc:
            raise FrameError(str(path), f"not a readable ROS bag: {exc}") from exc
        kind = "ROS 1 bag" if self.path.suffix == ".bag" else "ROS 2 bag"
        self.description = f"{kind} {path} ({self.color_topic} + {self.depth_topic})"
        self.unpaired = 0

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
        self.topics = {t for t in (self.color_topic, self.depth_topic, self.mask_topic, self.info_topic) if t}
        self.topics |= {t for t in ("/tf", "/tf_static", "/joint_states") if t in types}
        if self.options.hand_eye is not None and "/joint_states" not in types:
            raise FrameError(str(self.path), "--hand-eye needs /joint_states in the bag; it has none")
        if self.options.hand_eye is None and "/tf" not in types and "/tf_static" not in types:
            raise FrameError(
                str(self.path), "no camera poses: the bag has no /tf or /tf_static (or give --hand-eye)"
            )

    def _read_recording_info(self, reader) -> None:
        """semsafe's recording info: a ROS 2 bag's metadata ``custom_data``, or the topic (read
        alone: ROS 1 and SQLite index messages by topic)."""
        self.robot_info, self.labels = None, {}
        metadata = getattr(getattr(reader.readers[0], "storage", None), "metadata", None)  # ROS 2 only
        custom = getattr(metadata, "custom", None) or {}
        text = custom.get(RECORDING_KEY)
        if text is None:
            conns = [c for c in reader.connections if c.topic == RECORDING_TOPIC]
            for conn, _, raw in reader.messages(conns) if conns else ():
                text = reader.deserialize(raw, conn.msgtype).data
        if text is None:
            return
        try:
            info = json.loads(text)
        except ValueError as exc:
            raise FrameError(RECORDING_TOPIC, f"not a JSON document: {exc}") from exc
        self.robot_info = {"robot": info.get("robot", "fr3"), "held": info.get("held")}
        self.labels = {int(k): str(v) for k, v in info.get("labels", {}).items()}

    # -- the stream -------------------------------------------------------------------------
    def __iter__(self) -> Iterator[RGBDFrame]:
        """One pass over the bag (module doc): transforms, joint states and camera info are
        taken as they come; a paired frame waits until ``/tf`` (or, on the wrist,
        ``/joint_states``) has reached its stamp, so its pose is interpolated, not guessed."""
        self.unpaired = 0
        self.tf = TransformBuffer(tolerance=max(self.options.pair_tolerance, 0.05))
        self.K, self.joint_times, self.joint_positions = None, [], []
        waiting: deque = deque()
        index = 0
        with self._open() as reader:
            conns = [c for c in reader.connections if c.topic in self.topics]
            pairs = self._paired(
                (c.topic, reader.deserialize(raw, c.msgtype)) for c, _, raw in reader.messages(conns)
            )
            for item in pairs:
                if item is not None and item is not FLUSH:
                    if index % self.options.stride == 0:
                        waiting.append((index, item))
                    index += 1
                newest = stamp_seconds(waiting[-1][1][0].header) if waiting else -np.inf
                while waiting and (
                    item is FLUSH or self._posable(stamp_seconds(waiting[0][1][0].header), newest)
                ):
                    i, msgs = waiting.popleft()
                    yield self._frame(i, *msgs)
                    self._forget_before(stamp_seconds(msgs[0].header) - WAIT)
                    if (
                        self.options.max_frames is not None
                        and i // self.options.stride + 1 >= self.options.max_frames
                    ):
                        return

    def _forget_before(self, t: float) -> None:
        """Let go of transforms and joint states older than t [s] (the frames still to come are
        later): memory stays flat however long the bag."""
        self.tf.forget(t)
        k = max(bisect.bisect_left(self.joint_times, t) - 1, 0)
        if k:
            del self.joint_times[:k], self.joint_positions[:k]

    def _posable(self, t: float, newest: float) -> bool:
        """Whether the streams that pose a frame at t (``/tf``, ``/joint_states``) have reached
        t, or the newest frame is ``WAIT`` past it (those streams have stopped)."""
        if newest > t + WAIT:
            return True
        joints = "/joint_states" not in self.topics or (self.joint_times and self.joint_times[-1] >= t)
        tf = self.options.hand_eye is not None or "/tf" not in self.topics or self.tf.latest >= t
        return bool(joints and tf)

    def _take(self, topic: str, msg) -> None:
        """A small message into the stream's state."""
        if topic in ("/tf", "/tf_static"):
            for tr in msg.transforms:
                r, p = tr.transform.rotation, tr.transform.translation
                self.tf.add(
                    tr.header.frame_id,
                    tr.child_frame_id,
                    stamp_seconds(tr.header),
                    (p.x, p.y, p.z),
                    (r.x, r.y, r.z, r.w),
                    topic == "/tf_static",
                )
        elif topic == self.info_topic:
            self.K = _matrix_field(msg, "k").reshape(3, 3)
        elif topic == "/joint_states":
            q = np.asarray(msg.position, float)
            if self.joint_positions and len(q) != len(self.joint_positions[-1]):
                raise FrameError("/joint_states", "joint state messages name different numbers of joints")
            t = stamp_seconds(msg.header)
            k = bisect.bisect_left(self.joint_times, t)
            self.joint_times.insert(k, t)
            self.joint_positions.insert(k, q)

    def joints_at(self, t: float) -> np.ndarray | None:
        """q (n,) [rad] at t [s], linear between the two joint states around it (exact at a
        sample's stamp); None when the bag has none within the tolerance."""
        times, tol = self.joint_times, self.tf.tolerance
        if not times or t < times[0] - tol or t > times[-1] + tol:
            return None
        k = bisect.bisect_left(times, t)
        if k < len(times) and times[k] == t:
            return self.joint_positions[k].copy()
        if k == 0 or k == len(times):
            return self.joint_positions[min(k, len(times) - 1)].copy()
        w = (t - times[k - 1]) / (times[k] - times[k - 1])
        return (1 - w) * self.joint_positions[k - 1] + w * self.joint_positions[k]

    def _pose(self, name: str, camera_frame: str, t: float, q: np.ndarray | None) -> np.ndarray:
        if self.options.hand_eye is None:
            base = self.options.base_frame or self.tf.root_of(camera_frame)
            return self.tf.lookup(base, camera_frame, t)
        from semsafe.perception.wrist_camera import wrist_pose

        return wrist_pose(name, q, self.robot_info, self.options)

    def _frame(self, index: int, color_msg, depth_msg, mask_msg) -> RGBDFrame:
        name = f"{index:06d}"
        t = stamp_seconds(color_msg.header)
        if self.K is None:
            raise FrameError(
                name, f"no {self.info_topic} message before this frame: its intrinsics are unknown"
            )
        q = self.joints_at(t)
        return RGBDFrame(
            name=name,
            color=color_from_message(color_msg, name),
            depth=depth_from_message(depth_msg, name),
            intrinsics=self.K,
            T_world_camera=self._pose(name, self.options.camera_frame or depth_msg.header.frame_id, t, q),
            masks=None if mask_msg is None else ids_from_message(mask_msg, name),
            labels=self.labels if mask_msg is not None else {},
            q_robot=q,
            time=t,
        )

    def _paired(self, stream) -> Iterator:
        """Per message: a (colour, depth, mask or None) triple once one is paired, else None;
        ``FLUSH`` at the end. Small messages go to ``_take``. Colour pairs with the depth image
        nearest in stamp within the tolerance, decided once a later depth (and mask) has come."""
        tol = self.options.pair_tolerance
        colors: deque = deque()
        depths: deque = deque()
        masks: dict[float, object] = {}
        last_mask = -np.inf if self.mask_topic else np.inf
        for topic, msg in stream:
            if topic not in (self.color_topic, self.depth_topic, self.mask_topic):
                self._take(topic, msg)
                yield None
                continue
            t = stamp_seconds(msg.header)
            if topic == self.mask_topic:
                masks[t], last_mask = msg, max(last_mask, t)
            else:
                (colors if topic == self.color_topic else depths).append((t, msg))
            emitted = False
            while colors:
                tc = colors[0][0]
                while depths and depths[0][0] < tc - tol:
                    depths.popleft()
                seen = depths and depths[-1][0] >= tc and last_mask >= tc
                if not (seen or colors[-1][0] > tc + max(1.0, 10 * tol)):
                    break
                for triple in self._emit(colors.popleft(), depths, masks, tol):
                    emitted = True
                    yield triple
            if not emitted:
                yield None
        while colors:
            yield from self._emit(colors.popleft(), depths, masks, tol)
        yield FLUSH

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
