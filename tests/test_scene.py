"""Scene files: the documented format, shipped scenes, and errors that name file and field."""

from __future__ import annotations

import numpy as np
import pytest

from semsafe.exceptions import SceneError
from semsafe.sim.scene_setup import SceneSetup
from semsafe.sim.scenes import shipped_scenes
from semsafe.world.scene import load_scene, parse_scene

ISSUE_EXAMPLE = """
name: laptop_books
description: home office desk            # passed to the reasoner later
robot: fr3
objects:                                  # robot base frame, metres, table top at z = 0
  - name: laptop
    parts:                                # one or more primitives; rpy in radians
      - {shape: box, size: [0.32, 0.22, 0.02], position: [0.5, 0.2, 0.01], rpy: [0, 0, 0.2]}   # box: full extents, position = centre
      - {shape: box, size: [0.32, 0.01, 0.21], position: [0.5, 0.31, 0.115], rpy: [-0.2, 0, 0.2]}
  - name: balloon
    parts: [{shape: sphere, size: [0.08], position: [0.5, -0.2, 0.45]}]                     # sphere: radius
  - name: cup
    parts: [{shape: cylinder, size: [0.04, 0.10], position: [0.4, 0.0, 0.05]}]              # cylinder: radius, height
held: {name: cup of water, shape: cylinder, size: [0.04, 0.10]}   # or `held: null` for empty-handed
semantic:                                 # given explicitly here; a later issue infers it
  relations: [[laptop, above]]
  caution: [laptop]
  rotation: constrained                   # or free
"""


def test_the_issue_example_parses_exactly():
    scene = parse_scene(ISSUE_EXAMPLE)
    assert scene.name == "laptop_books" and scene.description == "home office desk"
    laptop = scene.object("laptop")
    assert len(laptop.parts) == 2 and laptop.parts[0].size == (0.32, 0.22, 0.02)
    assert scene.object("balloon").parts[0].shape == "sphere"
    assert scene.held.name == "cup of water" and scene.held.size == (0.04, 0.10)
    assert scene.semantic.relations == (("laptop", "above"),)
    assert scene.semantic.caution == ("laptop",) and scene.semantic.rotation_constrained


def test_every_shipped_scene_loads_and_starts_safe():
    paths = shipped_scenes()
    assert len(paths) >= 9
    for path in paths:
        setup = SceneSetup(load_scene(path))
        filt = setup.make_filter("semantic", 45.0)
        h, _ = filt.constraints.evaluate(filt.kinematics.compute(setup.start_q))
        assert h.min() > 0, path.name


@pytest.mark.parametrize(
    ("change", "field"),
    [
        (("robot: fr3", "robot: ur5"), "robot"),
        (("name: laptop_books", "nmae: laptop_books"), "nmae"),
        (("[[laptop, above]]", "[[sofa, above]]"), "semantic.relations[0]"),
        (("[[laptop, above]]", "[[laptop, over]]"), "semantic.relations[0]"),
        (("caution: [laptop]", "caution: [lamp]"), "semantic.caution[0]"),
        (("rotation: constrained ", "rotation: sideways "), "semantic.rotation"),
        (("size: [0.08]", "size: [0.08, 0.1]"), "objects[1].parts[0].size"),
        (("size: [0.08]", "size: [-0.08]"), "objects[1].parts[0].size"),
        (("shape: sphere", "shape: cone"), "objects[1].parts[0].shape"),
        (
            ("position: [0.5, -0.2, 0.45]", "position: [0.5, .nan, 0.45]"),
            "objects[1].parts[0].position",
        ),
        (
            ("shape: cylinder, size: [0.04, 0.10]}   #", "shape: cylinder, size: [0.04]}   #"),
            "held.size",
        ),
        (("- name: cup\n", "- name: laptop\n"), "objects[2].name"),
    ],
)
def test_errors_name_the_file_and_field(change, field):
    old, new = change
    assert old in ISSUE_EXAMPLE
    with pytest.raises(SceneError) as err:
        parse_scene(ISSUE_EXAMPLE.replace(old, new), "bad.yaml")
    assert err.value.field == field
    assert str(err.value).startswith(f"bad.yaml: {field}:")


def test_unreadable_and_non_yaml_files(tmp_path):
    with pytest.raises(SceneError, match="cannot read"):
        load_scene(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n")
    with pytest.raises(SceneError, match="not valid YAML"):
        load_scene(bad)
    bad.write_text("- just a list\n")
    with pytest.raises(SceneError, match="must be a mapping"):
        load_scene(bad)


def test_empty_handed_scene_has_no_semantic_rows():
    scene = parse_scene(
        ISSUE_EXAMPLE.replace("held: {name: cup of water, shape: cylinder, size: [0.04, 0.10]}", "held: null")
    )
    setup = SceneSetup(scene)
    filt = setup.make_filter("semantic", 45.0)
    assert not [b for b in filt.constraints.barriers if b.kind == "semantic"]
    assert np.array_equal(setup.start_q, setup.robot.q_home)


def test_a_scene_with_another_arm_runs_violation_free():
    from pathlib import Path

    from semsafe.sim.operators import careless_operator
    from semsafe.sim.rollout import Simulation

    scene = load_scene(Path(__file__).parent / "data" / "two_link_scene.yaml")
    setup = SceneSetup(scene)
    assert setup.robot.name == "two_link" and setup.robot.dof == 2
    result = Simulation(setup).run(
        careless_operator(scene, 0), setup.make_filter("semantic", 45.0), 45.0, 3.0
    )
    assert result.violating_steps == 0


def test_start_q_must_match_the_arm():
    bad = ISSUE_EXAMPLE.replace("semantic:", "start_q: [0, 0]\nsemantic:")
    with pytest.raises(SceneError, match="start_q"):
        SceneSetup(parse_scene(bad))
