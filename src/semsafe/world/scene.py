"""Scene files: YAML in the robot base frame (metres, radians, table top at z = 0).

Fields (``?`` marks optional ones)::

    name: laptop_books
    description?: home office desk          # passed to the reasoner later
    robot?: fr3                             # the built-in FR3 (default), or a robot spec
                                            # YAML (semsafe.robots.loader), relative to the file
    objects:
      - name: laptop
        parts:                              # box: full extents; cylinder: radius, height;
          - {shape: box, size: [..], position: [x, y, z], rpy?: [r, p, y]}   # sphere: radius
        cavity?: {shape: box, ...}          # a container's enclosed empty volume (a microwave's
                                            # inside): the region of its ``inside`` relation
        motion?: [{t: 0.0, offset: [0, 0, 0]}, {t: 4.0, offset: [0, -0.3, 0], yaw?: 0.3}]
        present?: [3.0, 10.0]               # ground truth of a moving scene, never read by the
                                            # filter (``world.object_motion``)
    held?: {name: cup of water, shape: cylinder, size: [0.04, 0.10]}   # or null
    semantic?:
      relations?: [[laptop, above]]
      caution?: [laptop]
      rotation?: constrained                # or free (default)
    start_q?: [7 joint angles]              # default: the robot's home configuration
    workspace?: {z_top?: 1.2, z_bottom?: 0.0}   # bounds of the relation regions
    task?:                                  # a transport task (the kitchen experiment)
      pick: [x, y, z]                       # the held object's centre when picked up: the
                                            # episode starts there
      yaw?: 0.0                             # the grip's turn [rad] about the vertical from the
                                            # home orientation (start_q, unless given, is
                                            # solved for pick and yaw)
      places:                               # where it may be set down: its centre [m], and
        - {name: counter, position: [x, y, z], approach?: [dx, dy, dz]}   # the last leg's
                                            # offset [m] (default 0.12 m above: from the top)

Every error names the file and the field (``SceneError``); unknown fields are errors.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from semsafe.exceptions import SceneError
from semsafe.geometry.rotations import rpy_to_matrix
from semsafe.geometry.shapes.primitives import SHAPES, SIZE_LENGTHS, Primitive
from semsafe.schema import FieldChecker
from semsafe.world.object_motion import ObjectMotion, at_rest
from semsafe.world.relations import RELATIONS, RelationParameters
from semsafe.yaml_text import YamlFileError, load_yaml, read_yaml, yaml_problem

ROBOTS = ("fr3",)
_TOP_FIELDS = {
    "name",
    "description",
    "robot",
    "objects",
    "held",
    "semantic",
    "start_q",
    "workspace",
    "task",
}
DEFAULT_APPROACH = (0.0, 0.0, 0.12)
"""[m] A place is approached from this offset above it unless its ``approach`` says otherwise."""


@dataclass(frozen=True)
class SceneObject:
    """A named object made of primitive parts."""

    name: str
    parts: tuple[Primitive, ...]
    cavity: Primitive | None = None
    """The enclosed empty volume of a container: the region of its ``inside`` relation."""
    motion: ObjectMotion | None = None
    """Its ground-truth motion and presence (``object_motion``); None: at rest, always there."""

    def __post_init__(self) -> None:
        if self.motion is None:
            pivot = np.mean([p.position for p in self.parts], axis=0)
            object.__setattr__(self, "motion", at_rest(pivot))

    def parts_at(self, t: float) -> tuple[Primitive, ...]:
        """Its parts where they are at time t [s] (present or not)."""
        if not self.motion.moves:
            return self.parts
        return tuple(self.motion.moved(p, t) for p in self.parts)

    def cavity_at(self, t: float) -> Primitive | None:
        """Its cavity where it is at time t [s]."""
        if self.cavity is None or not self.motion.moves:
            return self.cavity
        return self.motion.moved(self.cavity, t)


@dataclass(frozen=True)
class HeldObject:
    """The object in the gripper: its centre at the TCP, its axis along the TCP z axis."""

    name: str
    shape: str
    size: tuple[float, ...]


@dataclass(frozen=True)
class SemanticSpec:
    """Semantic constraints given explicitly (a later stage infers them)."""

    relations: tuple[tuple[str, str], ...] = ()
    caution: tuple[str, ...] = ()
    rotation: str = "free"

    @property
    def rotation_constrained(self) -> bool:
        """Whether the pose constraint (soft rotation cost) is on."""
        return self.rotation == "constrained"


@dataclass(frozen=True)
class Place:
    """Where a transport task may set the held object down: its centre [m] (3,), reached
    through ``position + approach`` [m] (3,) on the last leg."""

    name: str
    position: np.ndarray
    approach: np.ndarray


@dataclass(frozen=True)
class TransportTask:
    """Carry the held object from ``pick`` [m] (3,) (its centre), gripped with the home TCP
    orientation turned by ``yaw`` [rad] about the vertical, to one of ``places``."""

    pick: np.ndarray
    places: tuple[Place, ...]
    yaw: float = 0.0

    def place(self, name: str) -> Place:
        """The place called ``name``."""
        for place in self.places:
            if place.name == name:
                return place
        raise KeyError(name)


@dataclass(frozen=True)
class Scene:
    """A parsed, validated scene file."""

    name: str
    objects: tuple[SceneObject, ...]
    held: HeldObject | None
    semantic: SemanticSpec
    description: str = ""
    robot: str = "fr3"
    """``fr3`` or the path of a robot spec YAML file."""
    start_q: np.ndarray | None = None
    workspace: RelationParameters = field(default_factory=RelationParameters)
    task: TransportTask | None = None
    path: str = "<scene>"

    def object(self, name: str) -> SceneObject:
        """The object called ``name``."""
        for ob in self.objects:
            if ob.name == name:
                return ob
        raise KeyError(name)

    @property
    def dynamic(self) -> bool:
        """Whether some object moves, appears or leaves (``object_motion``)."""
        return any(o.motion.dynamic for o in self.objects)

    def relation_regions(self, name: str, relation: str, t: float = 0.0) -> list[Primitive]:
        """The exact forbidden region of ``relation`` to object ``name`` (boxes or round parts)
        where the object is at time t [s]."""
        from semsafe.world.relation_regions import relation_regions

        ob = self.object(name)
        return relation_regions(list(ob.parts_at(t)), relation, self.workspace, ob.cavity_at(t))


class _Reader(FieldChecker):
    """Validates one document, raising SceneError(path, field, message)."""

    def __init__(self, path: str) -> None:
        super().__init__(lambda where, message: SceneError(path, where, message))
        self.path = path

    def part(self, value: Any, where: str) -> Primitive:
        d = self.mapping(value, where, {"shape", "size", "position", "rpy"}, {"shape", "size", "position"})
        shape = d["shape"]
        if shape not in SHAPES:
            raise self.fail(f"{where}.shape", f"must be one of {', '.join(SHAPES)}, got {shape!r}")
        size = self.numbers(d["size"], f"{where}.size", SIZE_LENGTHS[shape])
        if np.any(size <= 0):
            raise self.fail(f"{where}.size", f"sizes must be positive, got {size.tolist()}")
        pos = self.numbers(d["position"], f"{where}.position", 3)
        rpy = self.numbers(d.get("rpy", [0, 0, 0]), f"{where}.rpy", 3)
        return Primitive(shape, tuple(size), pos, rpy_to_matrix(rpy))

    def held(self, value: Any) -> HeldObject | None:
        if value is None:
            return None
        d = self.mapping(value, "held", {"name", "shape", "size"}, {"name", "shape", "size"})
        name = self.text(d["name"], "held.name")
        shape = d["shape"]
        if shape not in SHAPES:
            raise self.fail("held.shape", f"must be one of {', '.join(SHAPES)}, got {shape!r}")
        size = self.numbers(d["size"], "held.size", SIZE_LENGTHS[shape])
        if np.any(size <= 0):
            raise self.fail("held.size", f"sizes must be positive, got {size.tolist()}")
        return HeldObject(name, shape, tuple(float(s) for s in size))

    def semantic(self, value: Any, names: set[str]) -> SemanticSpec:
        if value is None:
            return SemanticSpec()
        d = self.mapping(value, "semantic", {"relations", "caution", "rotation"}, set())
        rels = d.get("relations") or []
        if not isinstance(rels, list):
            raise self.fail("semantic.relations", "must be a list of [object, relation] pairs")
        relations = []
        for i, pair in enumerate(rels):
            where = f"semantic.relations[{i}]"
            if not (isinstance(pair, list) and len(pair) == 2 and all(isinstance(p, str) for p in pair)):
                raise self.fail(where, f"must be [object, relation], got {pair!r}")
            obj, rel = pair
            if obj not in names:
                raise self.fail(where, f"unknown object {obj!r}; objects: {', '.join(sorted(names))}")
            if rel not in RELATIONS:
                raise self.fail(where, f"unknown relation {rel!r}; valid: {', '.join(RELATIONS)}")
            relations.append((obj, rel))
        caution = d.get("caution") or []
        if not isinstance(caution, list):
            raise self.fail("semantic.caution", "must be a list of object names")
        for i, obj in enumerate(caution):
            if not isinstance(obj, str):
                raise self.fail(f"semantic.caution[{i}]", f"must be an object name, got {obj!r}")
            if obj not in names:
                raise self.fail(
                    f"semantic.caution[{i}]",
                    f"unknown object {obj!r}; objects: {', '.join(sorted(names))}",
                )
        rotation = d.get("rotation", "free")
        if not isinstance(rotation, str) or rotation not in ("constrained", "free"):
            raise self.fail("semantic.rotation", f"must be constrained or free, got {rotation!r}")
        return SemanticSpec(tuple(relations), tuple(caution), rotation)

    def scene(self, doc: Any) -> Scene:
        d = self.mapping(doc, "", _TOP_FIELDS, {"name", "objects"})
        name = self.text(d["name"], "name")
        robot = d.get("robot", "fr3")
        if not isinstance(robot, str):
            raise self.fail("robot", "must be fr3 or the path of a robot spec YAML file")
        if robot not in ROBOTS:
            spec_path = (Path(self.path).parent / robot) if self.path != "<scene>" else Path(robot)
            if spec_path.suffix not in (".yaml", ".yml") or not spec_path.is_file():
                raise self.fail(
                    "robot", f"unknown robot {robot!r}; valid: {', '.join(ROBOTS)} or a robot spec .yaml file"
                )
            robot = str(spec_path)
        if not isinstance(d["objects"], list):
            raise self.fail("objects", "must be a list of objects")
        objects = []
        for i, ob in enumerate(d["objects"]):
            where = f"objects[{i}]"
            od = self.mapping(ob, where, {"name", "parts", "cavity", "motion", "present"}, {"name", "parts"})
            oname = self.text(od["name"], f"{where}.name")
            if oname in {o.name for o in objects} or oname == "table":
                raise self.fail(f"{where}.name", f"duplicate or reserved object name {oname!r}")
            if not isinstance(od["parts"], list) or not od["parts"]:
                raise self.fail(f"{where}.parts", "must be a non-empty list of primitives")
            parts = tuple(self.part(p, f"{where}.parts[{k}]") for k, p in enumerate(od["parts"]))
            cavity = None if od.get("cavity") is None else self.part(od["cavity"], f"{where}.cavity")
            if cavity is not None and cavity.shape != "box":
                raise self.fail(f"{where}.cavity.shape", f"a cavity is a box, got {cavity.shape!r}")
            pivot = np.mean([p.position for p in parts], axis=0)
            motion = self.motion(od.get("motion"), od.get("present"), pivot, where)
            objects.append(SceneObject(oname, parts, cavity, motion))
        names = {o.name for o in objects}
        start_q = None
        if d.get("start_q") is not None:
            start_q = self.numbers(d["start_q"], "start_q")
        ws = d.get("workspace") or {}
        wd = self.mapping(ws, "workspace", {"z_top", "z_bottom"}, set())
        bounds = {k: float(self.numbers([v], f"workspace.{k}", 1)[0]) for k, v in wd.items()}
        try:
            workspace = RelationParameters(**bounds)
        except (ValueError, TypeError) as exc:
            raise self.fail("workspace", str(exc)) from exc
        return Scene(
            name=name,
            objects=tuple(objects),
            held=self.held(d.get("held")),
            semantic=self.semantic(d.get("semantic"), names),
            description=str(d.get("description", "")),
            robot=robot,
            start_q=start_q,
            workspace=workspace,
            task=self.task(d.get("task")),
            path=self.path,
        )

    def motion(self, waypoints: Any, present: Any, pivot: np.ndarray, where: str) -> ObjectMotion:
        """An object's ``motion`` and ``present`` fields (``object_motion``)."""
        times, offsets, yaws = [], [], []
        if waypoints is not None:
            if not isinstance(waypoints, list) or not waypoints:
                raise self.fail(f"{where}.motion", "must be a non-empty list of {t, offset, yaw?} waypoints")
            for k, item in enumerate(waypoints):
                at = f"{where}.motion[{k}]"
                d = self.mapping(item, at, {"t", "offset", "yaw"}, {"t", "offset"})
                t = float(self.numbers([d["t"]], f"{at}.t", 1)[0])
                if t < 0.0 or (times and t <= times[-1]):
                    previous = f"after the previous {times[-1]:g} s" if times else "at least 0"
                    raise self.fail(
                        f"{at}.t", f"waypoint times must increase strictly: {t:g} s is not {previous}"
                    )
                times.append(t)
                offsets.append(self.numbers(d["offset"], f"{at}.offset", 3))
                yaws.append(float(self.numbers([d.get("yaw", 0.0)], f"{at}.yaw", 1)[0]))
        interval = (0.0, np.inf)
        if present is not None:
            if not isinstance(present, list) or len(present) != 2:
                raise self.fail(f"{where}.present", f"must be [t_on, t_off] in seconds, got {present!r}")
            on = float(self.numbers([present[0]], f"{where}.present", 1)[0])
            off = np.inf if present[1] in (None, ".inf") else present[1]
            if not isinstance(off, int | float) or isinstance(off, bool):
                raise self.fail(f"{where}.present", f"t_off must be a number or null, got {off!r}")
            if not (0.0 <= on < off):
                raise self.fail(
                    f"{where}.present", f"must be [t_on, t_off] with 0 <= t_on < t_off, got {present!r}"
                )
            interval = (on, float(off))
        return ObjectMotion(
            np.array(times, float),
            np.array(offsets, float).reshape(-1, 3),
            np.array(yaws, float),
            pivot,
            interval,
        )

    def task(self, value: Any) -> TransportTask | None:
        if value is None:
            return None
        d = self.mapping(value, "task", {"pick", "yaw", "places"}, {"pick", "places"})
        pick = self.numbers(d["pick"], "task.pick", 3)
        yaw = float(self.numbers([d.get("yaw", 0.0)], "task.yaw", 1)[0])
        if not isinstance(d["places"], list) or not d["places"]:
            raise self.fail("task.places", "must be a non-empty list of places")
        places: list[Place] = []
        for i, item in enumerate(d["places"]):
            where = f"task.places[{i}]"
            pd = self.mapping(item, where, {"name", "position", "approach"}, {"name", "position"})
            name = self.text(pd["name"], f"{where}.name")
            if name in {p.name for p in places}:
                raise self.fail(f"{where}.name", f"duplicate place name {name!r}")
            position = self.numbers(pd["position"], f"{where}.position", 3)
            approach = self.numbers(pd.get("approach", list(DEFAULT_APPROACH)), f"{where}.approach", 3)
            places.append(Place(name, position, approach))
        return TransportTask(pick, tuple(places), yaw)


def parse_scene(text: str, path: str = "<scene>") -> Scene:
    """Parse and validate scene YAML text."""
    try:
        doc = load_yaml(text)
    except yaml.YAMLError as exc:
        raise SceneError(path, "", yaml_problem(exc)) from exc
    return _Reader(path).scene(doc)


def load_scene(path: str | Path) -> Scene:
    """Load and validate a scene file."""
    try:
        doc = read_yaml(path)
    except YamlFileError as exc:
        raise SceneError(str(path), "", exc.reason) from exc
    return _Reader(str(path)).scene(doc)


def parse_semantic(value: Any, object_names: set[str], path: str = "<semantic>") -> SemanticSpec:
    """Validate a ``semantic:`` block (as in scene files) against the scene's object names."""
    return _Reader(path).semantic(value, object_names)


def parse_held(value: Any, path: str = "<held>") -> HeldObject | None:
    """Validate a ``held:`` mapping (as in scene files); None stays None."""
    return _Reader(path).held(value)
