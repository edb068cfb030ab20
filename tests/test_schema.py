"""One schema helper for every YAML reader (issue 29): the same fault, the same one-line error."""

from __future__ import annotations

import pytest

from semsafe.exceptions import DatasetError, RobotModelError, SceneError
from semsafe.reasoning.benchmark import load_dataset
from semsafe.robots.loader import load_robot
from semsafe.schema import FieldChecker
from semsafe.world.scene import parse_scene
from semsafe.world.semantic_context import load_context

SCENE = "name: x\nobjects: []\n"
CONTEXT = "held: knife\nobjects: [cup]\n"
ROBOT = "model: m.xml\njoints: [a]\ntcp: {body: b}\nhome: [0]\nv_max: [1]\nspheres: []\n"
DATASET = "cases:\n  - {id: c1, held: knife, objects: [cup], expected: {}}\n"


def read(kind: str, text: str, tmp_path):
    path = tmp_path / f"{kind}.yaml"
    path.write_text(text)
    reader = {"scene": lambda: parse_scene(text, str(path)), "context": lambda: load_context(path)}
    reader |= {"robot": lambda: load_robot(path), "dataset": lambda: load_dataset(path)}
    return reader[kind]()


@pytest.mark.parametrize(
    ("kind", "text", "error"),
    [
        ("scene", SCENE + "colour: red\n", SceneError),
        ("context", CONTEXT + "colour: red\n", SceneError),
        ("robot", ROBOT + "colour: red\n", RobotModelError),
    ],
)
def test_an_unknown_field_reads_the_same_in_every_file(kind, text, error, tmp_path):
    with pytest.raises(error) as caught:
        read(kind, text, tmp_path)
    message = str(caught.value)
    assert message.startswith(str(tmp_path / f"{kind}.yaml")) and "\n" not in message
    assert ": colour: unknown field; valid fields: " in message


@pytest.mark.parametrize(
    ("kind", "text", "field"),
    [
        ("robot", "joints: [a]\ntcp: {body: b}\nhome: [0]\nv_max: [1]\nspheres: []\n", "model"),
        ("dataset", "cases:\n  - {id: c1, held: knife, objects: [cup]}\n", "expected"),
        ("scene", "objects: []\n", "name"),
    ],
)
def test_a_missing_field_reads_the_same_in_every_file(kind, text, field, tmp_path):
    with pytest.raises(
        (SceneError, RobotModelError, DatasetError), match=f": {field}: required field missing$"
    ):
        read(kind, text, tmp_path)


@pytest.mark.parametrize(
    ("kind", "text", "field"),
    [
        ("context", "held: knife\nobjects: [cup, 3]\n", "objects"),
        ("dataset", "cases:\n  - {id: c1, held: knife, objects: [cup, 3], expected: {}}\n", "objects"),
    ],
)
def test_a_bad_name_list_reads_the_same_in_every_file(kind, text, field, tmp_path):
    with pytest.raises((SceneError, DatasetError), match=f": {field}: must be a list of object names$"):
        read(kind, text, tmp_path)


def test_numbers_are_checked_alike_in_a_scene_and_a_robot_spec(tmp_path):
    part = "objects:\n  - name: cup\n    parts: [{shape: box, size: [1, 1], position: [0, 0, 0]}]\n"
    with pytest.raises(SceneError, match=r"objects\[0\]\.parts\[0\]\.size: must have 3 values, got 2$"):
        read("scene", "name: x\n" + part, tmp_path)
    model = tmp_path / "m.xml"
    model.write_text(
        '<mujoco><worldbody><body name="b"><joint name="a"/><geom size="0.1"/></body></worldbody></mujoco>'
    )
    with pytest.raises(RobotModelError, match=r"v_max: must have 1 values, got 2$"):
        read("robot", ROBOT.replace("v_max: [1]", "v_max: [1, 2]"), tmp_path)
    with pytest.raises(RobotModelError, match=r"home: values must be finite$"):
        read("robot", ROBOT.replace("home: [0]", "home: [.nan]"), tmp_path)


def test_a_checker_raises_the_readers_own_error():
    check = FieldChecker(lambda where, message: KeyError(f"{where} | {message}"))
    with pytest.raises(KeyError, match=r"a\.b \| must be a non-empty string"):
        check.text("  ", "a.b")
    assert check.mapping({"x": 1}, "", {"x", "y"}, {"x"}) == {"x": 1}
