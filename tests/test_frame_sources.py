"""Frame sources: ROS bags (MCAP, SQLite, ROS 1), TUM RGB-D, the transform tree, image messages."""

from __future__ import annotations

import io
import json
from dataclasses import replace

import numpy as np
import pytest
from PIL import Image
from scipy.spatial.transform import Rotation

from semsafe.cli.main import main
from semsafe.exceptions import FrameError
from semsafe.perception.bag_writer import RosMessages, open_writer
from semsafe.perception.frame_source import SourceOptions, open_source
from semsafe.perception.ros_images import color_from_message, depth_from_message
from semsafe.perception.tf_buffer import TransformBuffer, transform_matrix
from semsafe.perception.tum_rgbd import write_tum
from semsafe.world.safety_map import load_safety_map

COPIES = {"mcap": "bag_mcap", "sqlite3": "bag_sqlite3", "ros1": "recording.bag", "tum": "tum"}


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    """The small scene rendered (10 views, 320 x 240, arm in view) as a frame folder and, with
    the same seed, as each other format."""
    from conftest import SMALL_SCENE

    root = tmp_path_factory.mktemp("sources")
    (root / "scene.yaml").write_text(SMALL_SCENE)
    for fmt, name in [("folder", "frames"), *COPIES.items()]:
        argv = ["render", str(root / "scene.yaml"), "-o", str(root / name), "--format", fmt]
        assert main([*argv, "--views", "10", "--width", "320", "--height", "240", "--seed", "4"]) == 0
    return root


def _same_frames(a, b):
    assert a.name == b.name
    assert np.array_equal(a.color, b.color) and np.array_equal(a.depth, b.depth)
    assert np.array_equal(a.intrinsics, b.intrinsics)
    np.testing.assert_allclose(b.T_world_camera, a.T_world_camera, rtol=0, atol=1e-15)
    assert b.masks is not None and np.array_equal(a.masks, b.masks) and a.labels == b.labels
    assert np.array_equal(a.q_robot, b.q_robot)


@pytest.mark.parametrize("fmt", sorted(COPIES))
def test_every_copy_of_a_recording_reads_back_as_the_folders_frames(recording, fmt):
    folder = list(open_source(str(recording / "frames")))
    source = open_source(str(recording / COPIES[fmt]))
    copy = list(source)
    assert len(copy) == len(folder) == 10 == source.expected_frames
    for a, b in zip(folder, copy, strict=True):
        _same_frames(a, b)
    assert source.robot_info == json.loads((recording / "frames" / "robot.json").read_text())
    if fmt != "tum":
        assert [f.time for f in copy] == pytest.approx([i / 30.0 for i in range(10)], abs=1e-9)


def _gauges(safety_map, points):
    """Every envelope's gauge F at ``points``, keyed by (object or region, part index)."""
    out = {}
    for o in safety_map.objects:
        for k, p in enumerate(o.parts):
            out[(o.name, o.label, k)] = p.envelope().gauge(points)[0]
    for r in safety_map.regions:
        for k, p in enumerate(r.parts):
            out[(r.obj, r.relation, k)] = p.envelope().gauge(points)[0]
    return out


@pytest.mark.parametrize("fmt", sorted(COPIES))
def test_every_copy_of_a_recording_perceives_the_same_map(recording, fmt):
    maps = {}
    for name in ("frames", COPIES[fmt]):
        out = recording / f"map_{fmt}_{name}"
        if not out.exists():
            assert main(["perceive", str(recording / name), "--held", "cup of water", "-o", str(out)]) == 0
        maps[name] = load_safety_map(out)
    folder, copy = maps["frames"], maps[COPIES[fmt]]
    assert [(o.name, o.label, o.point_count) for o in copy.objects] == [
        (o.name, o.label, o.point_count) for o in folder.objects
    ]
    assert sorted(o.name for o in folder.objects) == ["balloon", "cup", "laptop"]
    # Same envelopes: a superquadric has several parameter sets for one shape (x and y swapped
    # with a quarter turn), so the shapes are compared by their gauge over the workspace.
    points = np.random.default_rng(0).uniform([0.1, -0.6, 0.0], [0.9, 0.6, 1.2], (4000, 3))
    a, b = _gauges(folder, points), _gauges(copy, points)
    assert a.keys() == b.keys() and len(a) >= 4
    for key in a:
        np.testing.assert_allclose(b[key], a[key], rtol=1e-6, atol=1e-9, err_msg=str(key))
    assert copy.provenance["frame_source"].split()[0] in ("ROS", "TUM")


def test_stride_and_max_frames_keep_every_nth_frame_up_to_a_count(recording):
    options = SourceOptions(stride=3, max_frames=3)
    for name in ("frames", *COPIES.values()):
        source = open_source(str(recording / name), options)
        assert [f.name for f in source] == ["000000", "000003", "000006"]
        assert source.expected_frames == 3


# -- bags written by hand: topics, pairing, transforms, encodings ------------------------------


def _bag(path, frames_of_messages, storage="mcap"):
    """A bag of (topic, message, t) written with rosbags' writer."""
    m = RosMessages(storage == "ros1")
    with open_writer(path, storage) as writer:
        conns = {}
        for topic, msg, t in frames_of_messages(m):
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, msg.__msgtype__, typestore=m.store)
            writer.write(conns[topic], round(t * 1e9), m.serialize(msg))
    return path


K = np.array([[50.0, 0, 8], [0, 50.0, 6], [0, 0, 1]])


def _camera(m, t, color_topic="/cam/color/image_raw", depth_t=None, tf=True, frame="cam"):
    color = np.full((12, 16, 3), 100, np.uint8)
    depth = np.full((12, 16), 800, np.uint16)
    head = m.header(t, frame)
    yield color_topic, m.image(head, color, "rgb8"), t
    yield "/cam/depth/camera_info", m.camera_info(head, K, 12, 16), t
    dt = t if depth_t is None else depth_t
    yield "/cam/depth/image_raw", m.image(m.header(dt, frame), depth, "16UC1"), dt
    if tf:
        T = transform_matrix([t, 0, 1], Rotation.from_euler("z", 10 * t, degrees=True).as_quat())
        yield "/tf", m.transforms(m.header(t, "odom"), frame, T), t


def test_a_bags_topics_are_found_or_the_error_names_them(tmp_path):
    def two_colours(m):
        for i in range(3):
            yield from _camera(m, i * 0.1)
            yield from _camera(m, i * 0.1, color_topic="/cam/ir/image_raw", tf=False)

    bag = _bag(tmp_path / "two", two_colours)
    with pytest.raises(
        FrameError, match=r"2 colour image topics, name one with --color-topic.*/cam/ir/image_raw"
    ):
        open_source(str(bag))
    frames = list(open_source(str(bag), SourceOptions(color_topic="/cam/ir/image_raw")))
    assert len(frames) == 3 and np.array_equal(frames[0].intrinsics, K)
    with pytest.raises(FrameError, match=r"no colour image topic '/nope'.*image topics: /cam/color"):
        open_source(str(bag), SourceOptions(color_topic="/nope"))
    with pytest.raises(FrameError, match=r"no frame 'map' in /tf or /tf_static; frames: cam, odom"):
        list(open_source(str(bag), SourceOptions(color_topic="/cam/ir/image_raw", base_frame="map")))


def test_poses_come_from_tf_interpolated_at_the_image_stamp(tmp_path):
    def late_tf(m):  # the transforms run at 10 Hz, the camera at 20 Hz: poses between samples
        for i in range(4):
            yield from _camera(m, 0.05 + 0.1 * i, tf=False)
        for i in range(5):
            t = 0.1 * i
            T = transform_matrix([t, 0, 1], Rotation.from_euler("z", 10 * t, degrees=True).as_quat())
            yield "/tf", m.transforms(m.header(t, "odom"), "cam", T), t

    frames = list(open_source(str(_bag(tmp_path / "tf", late_tf))))
    for f in frames:
        t = f.time
        np.testing.assert_allclose(f.T_world_camera[:3, 3], [t, 0, 1], atol=1e-12)
        angle = Rotation.from_matrix(f.T_world_camera[:3, :3]).as_euler("xyz", degrees=True)[2]
        assert angle == pytest.approx(10 * t, abs=1e-9)

    def beyond(m):  # an image 0.5 s after the last transform: not extrapolated
        yield from _camera(m, 0.0)
        yield from _camera(m, 0.5, tf=False)

    with pytest.raises(
        FrameError, match=r"no transform 'odom' -> 'cam' at t = 0.500 s: /tf has it from 0.000"
    ):
        list(open_source(str(_bag(tmp_path / "beyond", beyond))))


def test_colour_pairs_with_the_nearest_depth_within_the_tolerance(tmp_path):
    def offsets(m):  # depth 5 ms late, then 60 ms late (no pair at 20 ms tolerance)
        yield from _camera(m, 0.0, depth_t=0.005)
        yield from _camera(m, 0.1, depth_t=0.16)
        yield from _camera(m, 0.2, depth_t=0.2)

    source = open_source(str(_bag(tmp_path / "pairs", offsets)))
    frames = list(source)
    assert [round(f.time, 3) for f in frames] == [0.0, 0.2]
    assert source.unpaired == 1
    assert [f.name for f in frames] == ["000000", "000001"]


def test_a_ros1_bag_of_foreign_topics_reads(tmp_path):
    bag = _bag(tmp_path / "foreign.bag", lambda m: (x for i in range(3) for x in _camera(m, 0.1 * i)), "ros1")
    frames = list(open_source(str(bag)))
    assert len(frames) == 3 and frames[0].depth[0, 0] == pytest.approx(0.8)
    assert frames[0].q_robot is None and frames[0].masks is None


class _Msg:
    def __init__(self, **fields):
        self.__dict__.update(fields)


def _raw(array, encoding, big=False, pad=0):
    a = np.ascontiguousarray(array)
    a = a.astype(a.dtype.newbyteorder(">")) if big else a
    rows = a.reshape(a.shape[0], -1).view(np.uint8)
    rows = np.hstack([rows, np.zeros((rows.shape[0], pad), np.uint8)])
    h, w = a.shape[:2]
    return _Msg(
        height=h, width=w, encoding=encoding, is_bigendian=int(big), step=rows.shape[1], data=rows.ravel()
    )


def test_image_messages_of_every_encoding_decode_to_rgb_and_metres():
    rgb = np.arange(2 * 3 * 3, dtype=np.uint8).reshape(2, 3, 3)
    assert np.array_equal(color_from_message(_raw(rgb, "rgb8", pad=3), "f"), rgb)
    assert np.array_equal(color_from_message(_raw(rgb[:, :, ::-1], "bgr8"), "f"), rgb)
    rgba = np.concatenate([rgb, np.full((2, 3, 1), 255, np.uint8)], axis=2)
    assert np.array_equal(color_from_message(_raw(rgba[:, :, [2, 1, 0, 3]], "bgra8"), "f"), rgb)
    assert np.array_equal(color_from_message(_raw(rgb[:, :, 0], "mono8"), "f")[:, :, 1], rgb[:, :, 0])
    mm = np.array([[0, 1000], [1234, 65535]], np.uint16)
    for big in (False, True):
        np.testing.assert_allclose(
            depth_from_message(_raw(mm, "16UC1", big=big), "f"), mm / 1000.0, rtol=1e-7
        )
    metres = np.array([[np.nan, 0.5], [1.25, 0.0]], np.float32)
    np.testing.assert_array_equal(depth_from_message(_raw(metres, "32FC1"), "f"), metres)
    png = io.BytesIO()
    Image.fromarray(rgb).save(png, format="PNG")
    compressed = _Msg(format="png", data=np.frombuffer(png.getvalue(), np.uint8))
    assert np.array_equal(color_from_message(compressed, "f"), rgb)
    png16 = io.BytesIO()
    Image.fromarray(mm).save(png16, format="PNG")
    cdepth = _Msg(
        format="16UC1; compressedDepth png", data=np.frombuffer(bytes(12) + png16.getvalue(), np.uint8)
    )
    np.testing.assert_allclose(depth_from_message(cdepth, "f"), mm / 1000.0, rtol=1e-7)
    with pytest.raises(FrameError, match=r"colour encoding 'yuv422' is not read"):
        color_from_message(_raw(rgb[:, :, :2], "yuv422"), "f")
    with pytest.raises(FrameError, match=r"depth encoding 'rgb8' is not read"):
        depth_from_message(_raw(rgb, "rgb8"), "f")
    with pytest.raises(FrameError, match=r"holds 5 bytes"):
        color_from_message(
            _Msg(height=2, width=3, encoding="rgb8", is_bigendian=0, step=9, data=np.zeros(5, np.uint8)), "f"
        )


def test_the_transform_tree_chains_static_and_moving_edges():
    tf = TransformBuffer(tolerance=0.01)
    quarter = Rotation.from_euler("z", 90, degrees=True).as_quat()
    tf.add("world", "base", 0.0, [1, 0, 0], quarter, static=True)
    tf.add("base", "flange", 0.0, [0, 0, 0], [0, 0, 0, 1], static=False)
    tf.add(
        "base", "flange", 1.0, [0, 0, 2], Rotation.from_euler("x", 90, degrees=True).as_quat(), static=False
    )
    tf.add("flange", "camera", 0.0, [0, 0, 0.1], [0, 0, 0, 1], static=True)
    T = tf.lookup("world", "camera", 0.5)  # halfway: 1 m up and 45 degrees about x
    expected = (
        transform_matrix([1, 0, 0], quarter)
        @ transform_matrix([0, 0, 1], Rotation.from_euler("x", 45, degrees=True).as_quat())
        @ transform_matrix([0, 0, 0.1], [0, 0, 0, 1])
    )
    np.testing.assert_allclose(T, expected, atol=1e-12)
    np.testing.assert_allclose(tf.lookup("camera", "world", 0.5), np.linalg.inv(expected), atol=1e-12)
    np.testing.assert_allclose(tf.lookup("flange", "camera", 7.0)[:3, 3], [0, 0, 0.1])  # static: any time
    with pytest.raises(FrameError, match=r"from 0\.000 to 1\.000 s"):
        tf.lookup("world", "camera", 1.5)
    for t in (1.5, 2.0, 2.5):
        tf.add("base", "flange", t, [0, 0, 2 + t], [0, 0, 0, 1], static=False)
    before = tf.lookup("world", "camera", 1.75)
    tf.forget(1.6)  # a stream's memory: what no later frame needs goes, the rest looks up the same
    np.testing.assert_array_equal(tf.lookup("world", "camera", 1.75), before)
    with pytest.raises(FrameError, match=r"from 1\.500 to 2\.500 s"):
        tf.lookup("world", "camera", 0.5)
    tf.add("map", "other", 0.0, [0, 0, 0], [0, 0, 0, 1], static=True)
    with pytest.raises(FrameError, match="not connected"):
        tf.lookup("world", "other", 0.0)
    with pytest.raises(FrameError, match="two parents"):
        tf.add("map", "base", 0.0, [0, 0, 0], [0, 0, 0, 1], static=True)


def test_tum_folders_associate_by_time_and_skip_what_has_no_depth_or_pose(tmp_path, recording):
    frames = list(open_source(str(recording / "frames")))[:4]
    stamped = [replace(f, time=10.0 + i) for i, f in enumerate(frames)]
    root = tmp_path / "rgbd_dataset_freiburg1_desk"
    write_tum(root, stamped)
    (root / "intrinsics.txt").unlink()
    rgb = (root / "rgb.txt").read_text().splitlines()
    rgb.append("13.500000 rgb/13.000000.png")  # no depth within 20 ms
    (root / "rgb.txt").write_text("\n".join(rgb) + "\n")
    depth = (root / "depth.txt").read_text().replace("11.000000 depth", "11.015000 depth")
    (root / "depth.txt").write_text(depth)  # 15 ms off: still paired
    truth = (root / "groundtruth.txt").read_text().splitlines()
    (root / "groundtruth.txt").write_text("\n".join(truth[:-1]) + "\n")  # no pose for 13.0
    source = open_source(str(root))
    got = list(source)
    assert [f.time for f in got] == [10.0, 11.0, 12.0] and source.skipped == 2
    assert got[0].intrinsics[0, 0] == 517.3  # freiburg1 by the folder's name
    assert np.array_equal(got[1].depth, frames[1].depth)
    (root.parent / "plain").mkdir()
    for name in ("rgb.txt", "depth.txt", "groundtruth.txt"):
        (root.parent / "plain" / name).write_text((root / name).read_text())
    with pytest.raises(FrameError, match="K is unknown"):
        open_source(str(root.parent / "plain"))
