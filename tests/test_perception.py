"""Perception: frames, folders, point-cloud operations, segmentation, fusion, maps, commands."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from semsafe.cli.main import main
from semsafe.exceptions import FrameError, SemsafeError
from semsafe.perception.cloud_ops import (
    dense_clusters,
    euclidean_clusters,
    ransac_plane,
    voxel_downsample,
)
from semsafe.perception.frame_folder import load_frames, save_frames
from semsafe.perception.fusion import FusionParameters, MapBuilder
from semsafe.perception.object_map import load_map
from semsafe.perception.rgbd_frame import RGBDFrame
from semsafe.perception.segmentation import Detection, OracleSegmenter, TabletopSegmenter, make_segmenter

K = np.array([[100.0, 0.0, 2.0], [0.0, 50.0, 1.0], [0.0, 0.0, 1.0]])


def frame(depth, pose=None, masks=None, name="000000", labels=None, color=None):
    depth = np.asarray(depth, np.float32)
    color = np.zeros((*depth.shape, 3), np.uint8) if color is None else color
    return RGBDFrame(name, color, depth, K, np.eye(4) if pose is None else pose, masks, labels or {})


def test_back_projection_matches_a_hand_computed_frame():
    depth = np.zeros((3, 4))
    depth[2, 3] = 2.0  # pixel u = 3, v = 2
    depth[0, 0] = np.nan  # no reading: skipped
    pose = np.eye(4)
    pose[:3, :3] = [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]  # camera z forward = world x
    pose[:3, 3] = [0.1, 0.2, 0.3]
    points, flat = frame(depth, pose).points()
    # camera point: x = 2 (3 - 2) / 100 = 0.02, y = 2 (2 - 1) / 50 = 0.04, z = 2
    # world = R @ (0.02, 0.04, 2) + t = (2, -0.02, -0.04) + (0.1, 0.2, 0.3)
    np.testing.assert_allclose(points, [[2.1, 0.18, 0.26]], atol=1e-12)
    assert flat.tolist() == [2 * 4 + 3]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"color": np.zeros((2, 4, 3), np.uint8)}, "sizes differ"),
        ({"masks": np.zeros((3, 5), np.int32)}, "sizes differ"),
        ({"pose": np.full((4, 4), np.nan)}, "finite 4x4"),
        ({"pose": np.diag([2.0, 1, 1, 1])}, "not a rotation"),
    ],
)
def test_bad_frames_name_the_frame_and_the_problem(kwargs, message):
    with pytest.raises(FrameError, match=message) as err:
        frame(np.ones((3, 4)), **kwargs)
    assert err.value.frame == "000000"


def test_frame_folder_round_trip_and_bad_folders(tmp_path):
    rng = np.random.default_rng(0)
    frames = [
        frame(
            rng.uniform(0.3, 2.0, (6, 8)).round(3),
            np.eye(4),
            rng.integers(0, 3, (6, 8)).astype(np.int32),
            f"{k:06d}",
            {1: "cup", 2: "laptop"},
            rng.integers(0, 255, (6, 8, 3)).astype(np.uint8),
        )
        for k in range(3)
    ]
    frames[1].depth[0, 0] = 0.0  # a missing pixel stays missing
    save_frames(tmp_path / "f", frames)
    back = load_frames(tmp_path / "f")
    assert [b.name for b in back] == ["000000", "000001", "000002"]
    for a, b in zip(frames, back, strict=True):
        np.testing.assert_allclose(b.depth, a.depth, atol=5e-4)
        np.testing.assert_array_equal(b.color, a.color)
        np.testing.assert_array_equal(b.masks, a.masks)
        np.testing.assert_allclose(b.intrinsics, K)
    assert back[0].labels == {1: "cup", 2: "laptop"} and not back[1].valid[0, 0]
    assert len(load_frames(tmp_path / "f", stride=2)) == 2
    (tmp_path / "f" / "poses" / "000001.txt").unlink()
    with pytest.raises(FrameError, match="missing pose") as err:
        load_frames(tmp_path / "f")
    assert err.value.frame == "000001"
    Image.fromarray(np.zeros((5, 8), np.uint16)).save(tmp_path / "f" / "depth" / "000002.png")
    np.savetxt(tmp_path / "f" / "poses" / "000001.txt", np.eye(4))
    with pytest.raises(FrameError, match="sizes differ"):
        load_frames(tmp_path / "f")
    np.savetxt(tmp_path / "f" / "poses" / "000001.txt", np.full((4, 4), -np.inf))
    with pytest.raises(FrameError, match="not finite"):
        load_frames(tmp_path / "f")
    with pytest.raises(FrameError, match="no known frame layout"):
        load_frames(tmp_path)


def test_replica_and_scannet_layouts(tmp_path):
    replica = tmp_path / "replica"
    (replica / "results").mkdir(parents=True)
    Image.fromarray(np.full((4, 6, 3), 7, np.uint8)).save(replica / "results" / "frame000000.jpg")
    Image.fromarray(np.full((4, 6), 6553, np.uint16)).save(replica / "results" / "depth000000.png")
    pose = np.eye(4)
    pose[:3, 3] = [1, 2, 3]
    np.savetxt(replica / "traj.txt", pose.reshape(1, 16))
    cam = {"camera": {"w": 6, "h": 4, "fx": 3.0, "fy": 3.0, "cx": 2.5, "cy": 1.5, "scale": 6553.5}}
    (replica / "cam_params.json").write_text(json.dumps(cam))
    (f,) = load_frames(replica)
    assert f.depth[0, 0] == pytest.approx(6553 / 6553.5) and f.T_world_camera[0, 3] == 1
    scannet = tmp_path / "scannet"
    for sub in ("color", "depth", "pose", "intrinsic"):
        (scannet / sub).mkdir(parents=True)
    Image.fromarray(np.full((8, 12, 3), 200, np.uint8)).save(scannet / "color" / "0.jpg")  # larger colour
    Image.fromarray(np.full((4, 6), 1500, np.uint16)).save(scannet / "depth" / "0.png")
    np.savetxt(scannet / "pose" / "0.txt", np.eye(4))
    np.savetxt(scannet / "intrinsic" / "intrinsic_depth.txt", np.diag([3.0, 3.0, 1.0, 1.0]))
    (g,) = load_frames(scannet)
    assert g.color.shape == (4, 6, 3) and g.depth[0, 0] == pytest.approx(1.5)


def test_cloud_operations():
    rng = np.random.default_rng(1)
    pts = rng.uniform(0, 0.01, (100, 3))
    down, _ = voxel_downsample(pts, 0.02)
    np.testing.assert_allclose(down, [pts.mean(axis=0)])  # one voxel, its centroid
    blobs = np.vstack([rng.normal(0, 0.005, (200, 3)), rng.normal(0.5, 0.005, (100, 3))])
    clusters = euclidean_clusters(blobs, 0.02)
    assert [len(c) for c in clusters] == [200, 100]
    noisy = np.vstack([rng.normal(0, 0.01, (500, 3)), rng.uniform(-1, 1, (20, 3))])
    keep = dense_clusters(noisy, 0.02, 8)
    assert keep[:500].mean() > 0.98 and keep[500:].mean() < 0.2
    plane = np.column_stack([rng.uniform(-1, 1, (300, 2)), 0.3 + rng.normal(0, 0.001, 300)])
    normal, d, inliers = ransac_plane(np.vstack([plane, rng.uniform(-1, 1, (100, 3))]), 0.005, rng=rng)
    assert abs(abs(normal[2]) - 1) < 1e-3 and abs(abs(d) - 0.3) < 2e-3 and inliers[:300].all()


def _patch_frame(name, x0, x1, label_of, pose_shift=0.0):
    """A camera 1 m above a table looking down at flat patches (depth 0.9 m, 1.5 mm per pixel)
    over columns [x0, x1) of a 40 x 100 image, one instance id per patch."""
    depth = np.full((40, 100), 1.0, np.float32)
    masks = np.zeros((40, 100), np.int32)
    for k, (a, b) in enumerate(zip(x0, x1, strict=True), start=1):
        depth[10:30, a:b] = 0.9
        masks[10:30, a:b] = k
    pose = np.eye(4)
    pose[:3, :3] = np.diag([1.0, -1.0, -1.0])  # looking down (-z)
    pose[:3, 3] = [pose_shift, 0.0, 1.0]
    color = np.full((40, 100, 3), 100, np.uint8)
    color[masks > 0] = (200, 50, 50)
    labels = {k: label_of[k - 1] for k in range(1, len(x0) + 1)}
    return RGBDFrame(
        name, color, depth, np.array([[600.0, 0, 50], [0, 600.0, 20], [0, 0, 1]]), pose, masks, labels
    )


def test_fusion_associates_across_views_and_keeps_separate_objects_apart():
    params = FusionParameters(min_points=5, dbscan_min_points=3, min_detections=2, pixel_stride=1)
    builder = MapBuilder(params)
    for k in range(4):  # the camera moves 7.5 mm a frame, the patches 5 pixels back: same objects
        f = _patch_frame(
            f"{k}", [20 - 5 * k, 70 - 5 * k], [40 - 5 * k, 90 - 5 * k], ["box", "book"], 0.0075 * k
        )
        builder.add(f, OracleSegmenter(min_pixels=10).segment(f))
    result = builder.finish()
    assert sorted(o.name for o in result.objects) == ["book", "box"]
    assert all(o.detections == 4 for o in result.objects)


def test_fusion_merges_over_segmented_detections_and_respects_labels():
    params = FusionParameters(min_points=5, dbscan_min_points=3, min_detections=1, pixel_stride=1)
    # Frame 0 sees one patch whole; frame 1 sees its halves as two detections (over-segmented).
    whole = _patch_frame("0", [20], [60], ["box"])
    halves = _patch_frame("1", [20, 40], [40, 60], ["box", "box"])
    builder = MapBuilder(params)
    for f in (whole, halves):
        dets = OracleSegmenter(min_pixels=10).segment(f)
        builder.add(f, [Detection(d.mask, None, d.embedding) for d in dets])  # unlabelled
    assert len(builder.finish().objects) == 1
    # The same geometry under two different oracle labels never merges.
    builder = MapBuilder(params)
    for name, label in (("0", "box"), ("1", "lamp")):
        f = _patch_frame(name, [20], [60], [label])
        builder.add(f, OracleSegmenter(min_pixels=10).segment(f))
    assert sorted(o.label for o in builder.finish().objects) == ["box", "lamp"]


def test_objects_seen_once_are_dropped():
    params = FusionParameters(min_points=5, dbscan_min_points=3, min_detections=2, pixel_stride=1)
    builder = MapBuilder(params)
    for k in range(3):
        f = _patch_frame(
            f"{k}", [5] + ([40] if k == 0 else []), [20] + ([55] if k == 0 else []), ["box", "ghost"]
        )
        builder.add(f, OracleSegmenter(min_pixels=10).segment(f))
    assert [o.name for o in builder.finish().objects] == ["box"]


def test_segmenters_need_their_inputs():
    with pytest.raises(SemsafeError, match="instance masks"):
        OracleSegmenter().segment(frame(np.ones((3, 4))))
    with pytest.raises(SemsafeError, match="sam-checkpoint"):
        make_segmenter("sam")
    with pytest.raises(SemsafeError, match="unknown segmenter"):
        make_segmenter("magic")


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    """Twelve noisy 320 x 240 views of the small test scene, written by ``semsafe render``:
    ``frames`` with the arm and the held object in view, ``frames_hidden`` without them (for
    the fusion's own tests)."""
    from conftest import SMALL_SCENE

    root = tmp_path_factory.mktemp("render")
    (root / "scene.yaml").write_text(SMALL_SCENE)
    for folder, extra in (("frames", []), ("frames_hidden", ["--hide-robot"])):
        argv = ["render", str(root / "scene.yaml"), "-o", str(root / folder), "--views", "12", *extra]
        assert main([*argv, "--width", "320", "--height", "240"]) == 0
    return root


@pytest.mark.parametrize("segmenter", ["oracle", "tabletop"])
def test_render_then_map_finds_every_object(rendered, segmenter, capsys, small_scene):
    capsys.readouterr()
    out = rendered / f"map_{segmenter}"
    assert main(["map", str(rendered / "frames"), "-o", str(out), "--segmenter", segmenter, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["frames"] == 12 and doc["fps"] > 0
    truth = {o.name: np.mean([p.position for p in o.parts], axis=0) for o in small_scene.objects}
    assert len(doc["objects"]) == len(truth)
    for o in doc["objects"]:
        nearest = min(truth, key=lambda n: np.linalg.norm(truth[n][:2] - np.array(o["centroid"][:2])))
        assert np.linalg.norm(truth[nearest][:2] - np.array(o["centroid"][:2])) < 0.05
        assert o["name"] == o["label"] == nearest  # named by the rendered masks, as perceive names them
    fused = load_map(out)
    for o in fused.objects:
        parts = small_scene.object(o.name).parts if segmenter == "oracle" else None
        if parts:
            d = np.min([np.abs(p.signed_distance(o.points)) for p in parts], axis=0)
            assert np.mean(d) < 0.005  # fused points lie on the true surface
    assert (out / "top_view.png").exists()


def test_rendered_frames_have_masks_labels_and_consistent_geometry(rendered, small_scene):
    frames = load_frames(rendered / "frames")
    assert len(frames) == 12 and frames[0].depth.shape == (240, 320)
    assert frames[0].labels == {1: "laptop", 2: "balloon", 3: "cup"}
    cup = small_scene.object("cup").parts[0]
    seen = [f.points(f.masks == 3)[0] for f in frames]
    d = np.abs(cup.signed_distance(np.vstack(seen)))
    assert np.median(d) < 0.003  # noisy depth, exact poses


def test_map_file_formats_round_trip(rendered, tmp_path):
    frames = load_frames(rendered / "frames_hidden", stride=3)
    builder = MapBuilder()
    for f in frames:
        builder.add(f, TabletopSegmenter().segment(f))
    object_map = builder.finish()
    object_map.save(tmp_path / "m.npz")
    back = load_map(tmp_path / "m.npz")
    assert [o.name for o in back.objects] == [o.name for o in object_map.objects]
    for a, b in zip(object_map.objects, back.objects, strict=True):
        np.testing.assert_allclose(a.points, b.points)
    with pytest.raises(FrameError, match="not an object map"):
        load_map(tmp_path / "missing")


def test_scannet200_categories_are_the_benchmark_list():
    from semsafe.perception.clip_labels import scannet200_categories

    names = scannet200_categories()
    assert len(names) == len(set(names)) == 200
    assert {"wall", "floor", "laptop", "cup", "ball", "candle", "paper towel roll"} <= set(names)


def test_clip_labeller_labels_map_objects_from_their_crops(rendered, small_scene):
    """Stand-in encoders in a shared space (a crop's mean colour; each category's colour as the
    oracle masks show it): the tabletop map's unlabelled objects get the category of the true
    object they lie on, from the crops fusion kept."""
    from semsafe.perception.clip_labels import CROPS_PER_OBJECT, ClipLabeller

    frames = load_frames(rendered / "frames_hidden")
    f0 = frames[0]
    colour = {name: f0.color[f0.masks == k].mean(axis=0) for k, name in f0.labels.items()}
    prompts = {f"a photo of a {name}.": c for name, c in colour.items()}
    builder = MapBuilder(FusionParameters(crops_per_object=CROPS_PER_OBJECT))
    for f in frames:
        builder.add(f, TabletopSegmenter().segment(f))
    object_map = builder.finish()
    assert all(o.label == "object" for o in object_map.objects)
    for o in object_map.objects:
        assert 1 <= len(o.crops) <= CROPS_PER_OBJECT
        assert all(c.dtype == np.uint8 and c.shape[2] == 3 and max(c.shape[:2]) <= 256 for _, c in o.crops)
    labeller = ClipLabeller(
        lambda crops: np.array([c.reshape(-1, 3).mean(axis=0) for c in crops]),
        lambda texts: np.array([prompts[t] for t in texts]),
        categories=list(colour),
    )
    chosen = labeller.label(object_map)
    truth = {o.name: np.mean([p.position for p in o.parts], axis=0) for o in small_scene.objects}
    for o in object_map.objects:
        centre = o.points.mean(axis=0)
        nearest = min(truth, key=lambda n: np.linalg.norm(truth[n][:2] - centre[:2]))
        assert o.label == nearest == o.name.split("_")[0]
        assert chosen[o.name][0] == nearest and -1.0 <= chosen[o.name][1] <= 1.0


def test_clip_checkpoint_must_be_a_local_file(tmp_path):
    from semsafe.perception.clip_labels import ClipLabeller

    with pytest.raises(SemsafeError, match=r"semsafe\[clip\]|not a file"):
        ClipLabeller.from_checkpoint(tmp_path / "missing.bin")


def test_clip_labeller_runs_an_openclip_model_from_a_local_checkpoint(tmp_path):
    """With the clip extra installed: a randomly initialised OpenCLIP model saved to a file
    stands in for the user's weights (its labels are arbitrary; the plumbing is real)."""
    open_clip = pytest.importorskip("open_clip")
    torch = pytest.importorskip("torch")
    from semsafe.perception.clip_labels import ClipLabeller, scannet200_categories

    net = open_clip.create_model("ViT-B-32", pretrained=None)
    torch.save(net.state_dict(), tmp_path / "weights.pt")
    labeller = ClipLabeller.from_checkpoint(tmp_path / "weights.pt", "ViT-B-32")
    builder = MapBuilder(
        FusionParameters(min_points=5, dbscan_min_points=3, pixel_stride=1, crops_per_object=3)
    )
    for k in range(2):
        f = _patch_frame(f"{k}", [20, 70], [40, 90], ["a", "b"])
        builder.add(f, [Detection(d.mask, None, d.embedding) for d in OracleSegmenter(10).segment(f)])
    object_map = builder.finish()
    chosen = labeller.label(object_map)
    assert len(chosen) == 2 and all(category in scannet200_categories() for category, _ in chosen.values())


def test_sam_segmenter_runs_a_local_checkpoint(tmp_path):
    """With the sam extra installed: a randomly initialised ViT-B saved to a file stands in for
    the user's checkpoint, every candidate mask let through (its masks are arbitrary; the
    wrapping is real): masks of the frame's size, on valid depth only, of at least min_pixels."""
    torch = pytest.importorskip("torch")
    segment_anything = pytest.importorskip("segment_anything")
    from semsafe.perception.segmentation import SamSegmenter

    torch.manual_seed(0)
    torch.save(segment_anything.sam_model_registry["vit_b"]().state_dict(), tmp_path / "sam.pth")
    segmenter = SamSegmenter(
        str(tmp_path / "sam.pth"),
        min_pixels=20,
        points_per_side=4,
        pred_iou_thresh=-1e9,
        stability_score_thresh=-1e9,
        box_nms_thresh=1.0,
    )
    depth = np.full((40, 100), 0.9, np.float32)
    depth[:, :10] = 0.0  # no reading: never in a mask
    f = frame(depth, color=np.random.default_rng(0).integers(0, 255, (40, 100, 3), dtype=np.uint8))
    detections = segmenter.segment(f)
    assert detections
    for d in detections:
        assert d.mask.shape == (40, 100) and not d.mask[:, :10].any() and d.mask.sum() >= 20
    with pytest.raises(SemsafeError, match="not a file"):
        SamSegmenter(str(tmp_path / "missing.pth"))


def test_a_frame_that_shows_no_table_is_left_out_not_fatal(rendered):
    """A wrist camera may look away from the table: that frame is skipped (and named), the
    others are fused; with no frame showing the table the error stands."""
    from semsafe.perception.fusion import build_map
    from semsafe.perception.segmentation import NoTablePlane

    frames = load_frames(rendered / "frames_hidden", stride=4)
    wall_pose = np.eye(4)
    wall_pose[:3, :3] = [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]  # looking along +x: an upright wall
    wall = RGBDFrame(
        "wall", frames[0].color, np.ones((240, 320), np.float32), frames[0].intrinsics, wall_pose
    )
    segmenter = make_segmenter("tabletop")
    skipped: list[str] = []
    with_wall, _ = build_map([wall, *frames], segmenter, skipped=skipped)
    alone, _ = build_map(frames, segmenter)
    assert skipped == ["wall"] and with_wall.frames == alone.frames == len(frames)
    assert [o.label for o in with_wall.objects] == [o.label for o in alone.objects]
    with pytest.raises(NoTablePlane, match="no table plane found"):
        build_map([wall], segmenter)
