"""RGB-D frames written as a ROS bag with ``rosbags``' writers: ROS 2 (MCAP or SQLite) or ROS 1.

The topics are those of a RealSense driver with depth aligned to colour, which ``ros_bag``
reads back without being told a topic:

    /camera/color/image_raw                       rgb8
    /camera/color/camera_info                     K of the frames
    /camera/aligned_depth_to_color/image_raw      16UC1 [mm] (0 = no reading)
    /camera/aligned_depth_to_color/camera_info
    /camera/color/instance_ids                    16UC1 instance masks (where frames have them)
    /tf                                           world -> camera_color_optical_frame per frame
    /joint_states                                 the robot's joints (where frames have them)
    /semsafe/recording                            std_msgs/String JSON {"robot", "held", "labels"}
                                                  (ROS 1; ROS 2: the metadata's custom_data)

Every message of a frame carries the frame's stamp: its ``time`` [s], or index / ``rate``.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from semsafe.exceptions import FrameError
from semsafe.perception.rgbd_frame import RGBDFrame, depth_units
from semsafe.perception.ros_images import image_fields

STORAGES = ("mcap", "sqlite3", "ros1")
COLOR, DEPTH = "/camera/color", "/camera/aligned_depth_to_color"
WORLD_FRAME, CAMERA_FRAME = "world", "camera_color_optical_frame"


class RosMessages:
    """Message builders of one typestore (ROS 1 headers carry a ``seq``)."""

    def __init__(self, ros1: bool) -> None:
        from rosbags.typesys import Stores, get_types_from_msg, get_typestore

        self.ros1 = ros1
        self.store = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
        if "tf2_msgs/msg/TFMessage" not in self.store.types:  # not in rosbags' Noetic store
            tf = "geometry_msgs/TransformStamped[] transforms"
            self.store.register(get_types_from_msg(tf, "tf2_msgs/msg/TFMessage"))
        self.types = self.store.types

    def header(self, t: float, frame_id: str, seq: int = 0):
        sec, nanosec = divmod(round(t * 1e9), 10**9)
        stamp = self.types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec)
        extra = {"seq": seq} if self.ros1 else {}
        return self.types["std_msgs/msg/Header"](stamp=stamp, frame_id=frame_id, **extra)

    def image(self, header, array: np.ndarray, encoding: str):
        return self.types["sensor_msgs/msg/Image"](header=header, **image_fields(array, encoding))

    def camera_info(self, header, K: np.ndarray, height: int, width: int):
        P = np.hstack([K, np.zeros((3, 1))]).reshape(-1)
        names = ("D", "K", "R", "P") if self.ros1 else ("d", "k", "r", "p")
        arrays = dict(
            zip(names, (np.zeros(5), K.reshape(-1).astype(float), np.eye(3).reshape(-1), P), strict=True)
        )
        roi = self.types["sensor_msgs/msg/RegionOfInterest"](
            x_offset=0, y_offset=0, height=0, width=0, do_rectify=False
        )
        return self.types["sensor_msgs/msg/CameraInfo"](
            header=header, height=height, width=width, distortion_model="plumb_bob",
            binning_x=0, binning_y=0, roi=roi, **arrays,
        )  # fmt: skip

    def transforms(self, header, child: str, T: np.ndarray):
        g = self.types
        x, y, z, w = Rotation.from_matrix(T[:3, :3]).as_quat()
        tr = g["geometry_msgs/msg/Transform"](
            translation=g["geometry_msgs/msg/Vector3"](x=T[0, 3], y=T[1, 3], z=T[2, 3]),
            rotation=g["geometry_msgs/msg/Quaternion"](x=x, y=y, z=z, w=w),
        )
        stamped = g["geometry_msgs/msg/TransformStamped"](header=header, child_frame_id=child, transform=tr)
        return g["tf2_msgs/msg/TFMessage"](transforms=[stamped])

    def joint_state(self, header, names: list[str], q: np.ndarray):
        empty = np.zeros(0)
        return self.types["sensor_msgs/msg/JointState"](
            header=header, name=names, position=np.asarray(q, float), velocity=empty, effort=empty
        )

    def string(self, text: str):
        return self.types["std_msgs/msg/String"](data=text)

    def serialize(self, msg) -> bytes:
        if self.ros1:
            return self.store.serialize_ros1(msg, msg.__msgtype__)
        return self.store.serialize_cdr(msg, msg.__msgtype__)


def open_writer(path: Path, storage: str):
    if storage == "ros1":
        from rosbags.rosbag1 import Writer

        return Writer(path)
    from rosbags.rosbag2 import StoragePlugin, Writer

    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    return Writer(path, version=9, storage_plugin=plugin)


def write_bag(
    path: str | Path,
    frames: Iterable[RGBDFrame],
    storage: str = "mcap",
    robot_info: dict | None = None,
    joint_names: list[str] | None = None,
    rate: float = 30.0,
) -> int:
    """Write ``frames`` as a bag at ``path`` (a ``.bag`` file for ROS 1, a folder for ROS 2;
    module doc); ``joint_names`` name the entries of ``q_robot`` (default ``joint1``...).
    Returns the number of frames written."""
    if storage not in STORAGES:
        raise FrameError(str(path), f"unknown bag storage {storage!r}; known: {', '.join(STORAGES)}")
    path = Path(path)
    if path.exists():
        raise FrameError(str(path), "exists already: a bag is written to a new path")
    m = RosMessages(storage == "ros1")
    count, labels = 0, {}
    with open_writer(path, storage) as writer:
        conns: dict[str, object] = {}

        def put(topic: str, msg, t: float) -> None:
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, msg.__msgtype__, typestore=m.store)
            writer.write(conns[topic], round(t * 1e9), m.serialize(msg))

        for i, f in enumerate(frames):
            t = f.time if f.time is not None else i / rate
            h, w = f.depth.shape
            head = m.header(t, CAMERA_FRAME, i)
            put(f"{COLOR}/image_raw", m.image(head, f.color, "rgb8"), t)
            put(f"{COLOR}/camera_info", m.camera_info(head, f.intrinsics, h, w), t)
            put(f"{DEPTH}/image_raw", m.image(head, depth_units(f.depth, 1000.0), "16UC1"), t)
            put(f"{DEPTH}/camera_info", m.camera_info(head, f.intrinsics, h, w), t)
            if f.masks is not None:
                put(f"{COLOR}/instance_ids", m.image(head, f.masks.astype(np.uint16), "16UC1"), t)
            put("/tf", m.transforms(m.header(t, WORLD_FRAME, i), CAMERA_FRAME, f.T_world_camera), t)
            if f.q_robot is not None:
                names = joint_names or [f"joint{k + 1}" for k in range(len(f.q_robot))]
                put("/joint_states", m.joint_state(m.header(t, "", i), names, f.q_robot), t)
            labels.update(f.labels)
            count += 1
        if robot_info is not None or labels:
            doc = json.dumps({**(robot_info or {}), "labels": {str(k): v for k, v in sorted(labels.items())}})
            if storage == "ros1":
                put("/semsafe/recording", m.string(doc), 0.0)
            else:
                writer.set_custom_data("semsafe.recording", doc)
    return count
