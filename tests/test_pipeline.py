"""The chain from frames to a certified command: robot self-masking, oracle labels, ``semsafe
perceive``, and ``semsafe eval --geometry perceived`` scored against the scene file."""

from __future__ import annotations

import json

import numpy as np
import pytest

from semsafe.cli.main import main
from semsafe.control.certifier.map_filter import filter_from_map
from semsafe.perception.detection_labels import OracleLabelled, majority_label
from semsafe.perception.frame_folder import load_frames
from semsafe.perception.robot_mask import robot_pixels
from semsafe.perception.segmentation import Detection
from semsafe.reasoning.hazard_rules import UNKNOWN_REASON, rules_context
from semsafe.robots.fr3 import fr3_spec
from semsafe.robots.kinematics import kinematics_holding
from semsafe.world.safety_map import load_safety_map


@pytest.fixture(scope="module")
def frames_dir(tmp_path_factory):
    """Ten 640 x 480 views of the small scene with the arm and the held cup in view."""
    from conftest import SMALL_SCENE

    root = tmp_path_factory.mktemp("chain")
    (root / "scene.yaml").write_text(SMALL_SCENE)
    assert main(["render", str(root / "scene.yaml"), "-o", str(root / "frames"), "--views", "10"]) == 0
    return root


def test_rendered_frames_show_the_robot_and_its_pixels_are_removed(frames_dir, small_scene):
    frames = load_frames(frames_dir / "frames")
    assert all(f.q_robot is not None and f.q_robot.shape == (7,) for f in frames)
    kin, _ = kinematics_holding(fr3_spec(), "cylinder", (0.04, 0.10))
    removed = objects_lost = object_pixels = 0
    for f in frames:
        mask = robot_pixels(f, kin)
        removed += int(mask.sum())
        objects_lost += int((mask & (f.masks > 0)).sum())
        object_pixels += int((f.valid & (f.masks > 0)).sum())
        # every removed pixel is within the margin of a robot sphere
        pts, _ = f.points(mask)
        centres = kin.compute(f.q_robot).p_spheres
        gap = np.min(np.linalg.norm(pts[:, None] - centres[None], axis=2) - kin.radii, axis=1)
        assert np.all(gap <= 0.03 + 1e-9)
    assert removed > 5000  # the arm is in view
    assert objects_lost < 0.01 * object_pixels


def test_oracle_labels_are_the_majority_instance_of_a_detection(frames_dir):
    frame = load_frames(frames_dir / "frames")[0]
    ids = frame.masks.reshape(-1)
    laptop = np.flatnonzero(ids == 1)[:700]
    balloon = np.flatnonzero(ids == 2)[:300]
    background = np.flatnonzero(ids == 0)[:2000]
    assert majority_label(frame, np.concatenate([laptop, balloon])) == "laptop"
    assert majority_label(frame, np.concatenate([balloon, background])) is None

    class Whole:
        def segment(self, f):
            mask = f.masks > 0
            return [Detection(mask, "wrong", np.ones(65) / np.sqrt(65))]

    (det,) = OracleLabelled(Whole()).segment(frame)
    assert det.label == frame.labels[int(np.bincount(frame.masks[frame.masks > 0]).argmax())]


def test_unknown_objects_are_constrained_conservatively():
    ctx = rules_context("cup of water", ["laptop", "object_3", "zorblax"])
    assert ctx.unknown == ("object_3", "zorblax")
    for name in ("object_3", "zorblax"):
        assert (name, "above") in ctx.relations and name in ctx.caution
        assert ctx.reasons[f"{name} above"].startswith(UNKNOWN_REASON)
    assert not ctx.reasons["laptop above"].startswith(UNKNOWN_REASON)
    knife = rules_context("knife", ["object_1"])
    assert ("object_1", "around") in knife.relations
    gizmo = rules_context("gizmo", ["laptop", "books"])  # an unknown held object: every hazard
    assert gizmo.unknown == ("gizmo",) and gizmo.rotation == "constrained"
    assert {("laptop", "above"), ("books", "above"), ("books", "around")} <= set(gizmo.relations)
    assert rules_context("pencil", ["books"]).relations == ()  # known and harmless


def test_perceive_writes_a_safety_map_from_frames(frames_dir, capsys):
    out = frames_dir / "map"
    argv = [
        "perceive",
        str(frames_dir / "frames"),
        "--held",
        "cup of water",
        "-o",
        str(out),
        "--scene",
        "desk",
    ]
    assert main(argv) == 0
    captured = capsys.readouterr()
    for stage in ("map", "fit", "reason", "regions"):
        assert f"] {stage}" in captured.err
    safety_map = load_safety_map(out)
    assert sorted(o.name for o in safety_map.objects) == ["balloon", "cup", "laptop"]  # no robot parts
    assert all(o.label_source == "oracle" and o.confidence > 0.8 for o in safety_map.objects)
    assert safety_map.held.name == "cup of water" and safety_map.held.shape == "cylinder"
    assert (
        "laptop",
        "above",
    ) in safety_map.context.relations and safety_map.context.rotation == "constrained"
    assert {(r.obj, r.relation) for r in safety_map.regions} == set(safety_map.context.relations)
    assert set(safety_map.provenance["seconds"]) >= {"map", "fit", "reason", "regions"}
    assert safety_map.provenance["robot_pixels_removed"] is True
    assert (out / "safety_map.png").stat().st_size > 10_000
    # At the home pose the cup is clear of the true laptop column but inside the perceived one's
    # envelope (grown by the cup's spheres and the margins): the filter leads it out.
    result = filter_from_map(safety_map).step(fr3_spec().q_home, np.zeros(7))
    assert not result.status.stopped and np.isfinite(result.u_cert).all()


def test_perceive_with_unnamed_objects_constrains_all_and_warns(frames_dir, capsys):
    out = frames_dir / "unnamed"
    argv = [
        "perceive",
        str(frames_dir / "frames"),
        "--held",
        "cup of water",
        "--labels",
        "none",
        "-o",
        str(out),
    ]
    assert main([*argv, "--json"]) == 0
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    names = [o["name"] for o in doc["objects"]]
    assert len(names) >= 3 and all(n.startswith("object_") for n in names)
    assert doc["context"]["unknown"] == names
    assert {o for o, r in doc["context"]["semantic"]["relations"] if r == "above"} == set(names)
    assert all(v.startswith(UNKNOWN_REASON) for k, v in doc["context"]["reasons"].items() if k != "rotation")
    assert captured.err.count("unknown object") >= len(names)


def _eval(frames_dir, capsys, *extra):
    argv = ["eval", str(frames_dir / "scene.yaml"), "--geometry", "perceived", "--views", "10"]
    argv += ["--episodes", "1", "--duration", "2", "--workers", "1", "--json", *extra]
    assert main(argv) == 0
    (scene,) = json.loads(capsys.readouterr().out)["scenes"]
    return scene


def test_eval_from_pixels_scores_every_stage(frames_dir, capsys):
    scene = _eval(frames_dir, capsys)
    assert scene["perception"] | {"assignment": None, "missed_objects": None, "merged_objects": None} == {
        "matched": 3,
        "missed": 0,
        "merged": 0,
        "spurious": 0,
        "assignment": None,
        "missed_objects": None,
        "merged_objects": None,
    }
    # The scene's block asks for [balloon, below] too, which no hazard rule infers for a cup of
    # water: 3 of its 4 items (laptop above, caution laptop, rotation) are recalled, all correct.
    assert scene["reasoning"] == {"precision": 1.0, "recall": 0.75}
    assert scene["map"]["relations"] == [["laptop", "above"]]
    assert scene["geometry"]["coverage"] > 0.97
    assert scene["results"]["semantic"]["violating_steps"] == 0


def test_eval_from_pixels_with_unnamed_objects_never_passes_silently(frames_dir, capsys):
    scene = _eval(frames_dir, capsys, "--labels", "none")
    assert scene["perception"]["missed"] == 0
    # every object unknown: constrained as everything a hazard can harm, so the one item
    # recalled with names (laptop above) is recalled too, among many conservative ones
    assert scene["reasoning"]["recall"] == 0.75 and scene["reasoning"]["precision"] < 1.0
    assert len(scene["map"]["unknown"]) == len(scene["map"]["objects"]) >= 3
    assert scene["results"]["semantic"]["violating_steps"] == 0


def test_a_balloon_that_most_frames_of_the_sweep_cut_or_miss_is_held_whole():
    """Random scene 55367: a balloon high at the side, at (0.52, -0.44, 0.44) m, that 10 of the
    16 frames do not show and the other 6 show 2-63 % of. Told only the cameras' positions, the
    frames that looked elsewhere were taken to have seen past it, and its perceived envelope
    held 77 % of it; told their image bounds, every envelope holds the whole object."""
    from semsafe.sim.perceived_map import perceived_safety_map
    from semsafe.sim.perception_score import score_safety_map
    from semsafe.sim.random_scenes import random_scene

    scene = random_scene(55367)
    balloon = next(o for o in scene.objects if o.name == "balloon")
    assert balloon.parts[0].position[2] > 0.4
    score = score_safety_map(perceived_safety_map(scene), scene)
    assert score.matched == len(scene.objects)
    assert min(score.coverage_by_object.values()) >= 0.999, score.coverage_by_object


def test_the_score_leaves_out_true_surface_buried_inside_another_object(monkeypatch):
    """A scene file may let two objects overlap (the desk's phone lies half under the laptop's
    base). An envelope that holds the phone's part outside the laptop holds all that a camera
    can see of it: it scores 1.0 (below 0.7 if the buried half counted); one that leaves out a
    visible strip scores less."""
    from semsafe.geometry.shapes.fitted_part import FittedPart
    from semsafe.geometry.shapes.superquadric import Superquadric
    from semsafe.sim import perception_score
    from semsafe.sim.perception_score import score_safety_map
    from semsafe.world.safety_map import GuardedObject, SafetyMap, safety_map_from_scene
    from semsafe.world.scene import parse_scene

    scene = parse_scene(
        """
name: overlap
robot: fr3
objects:
  - name: laptop
    parts: [{shape: box, size: [0.30, 0.20, 0.02], position: [0.60, 0.0, 0.01]}]
  - name: phone
    parts: [{shape: box, size: [0.16, 0.08, 0.01], position: [0.45, 0.0, 0.005]}]
"""
    )
    ideal = safety_map_from_scene(scene)
    rng = np.random.default_rng(0)

    def guarded(name, centre, half):
        points = rng.uniform(centre - half, centre + half, (400, 3))
        box = Superquadric.enclosing_box(centre, np.eye(3), half, 0.02)
        return GuardedObject(name, name, "scene", 1.0, (FittedPart(box),), points, len(points))

    laptop = guarded("laptop", np.array([0.60, 0.0, 0.01]), np.array([0.152, 0.102, 0.012]))
    phone_out = guarded("phone", np.array([0.42, 0.0, 0.005]), np.array([0.052, 0.042, 0.007]))
    safety_map = SafetyMap((laptop, phone_out), None, ideal.context, (), scene.workspace)
    score = score_safety_map(safety_map, scene)
    assert score.coverage_by_object["laptop"] == 1.0
    assert score.coverage_by_object["phone"] == 1.0
    strip = guarded("phone", np.array([0.43, 0.0, 0.005]), np.array([0.032, 0.042, 0.007]))
    score = score_safety_map(SafetyMap((laptop, strip), None, ideal.context, (), scene.workspace), scene)
    assert score.coverage_by_object["phone"] < 0.95  # x 0.37 ... 0.40 seen, not held
    monkeypatch.setattr(perception_score, "BURIED", np.inf)  # the buried half counted
    assert score_safety_map(safety_map, scene).coverage_by_object["phone"] < 0.7
