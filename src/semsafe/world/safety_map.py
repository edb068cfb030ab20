"""SafetyMap: everything the online filter needs about a scene and the held object, nothing more.

It is the one artefact between understanding a scene and guarding motion: the pipeline
(``semsafe.pipeline``) writes it from camera frames, a person reviews and edits it, and
``control.certifier.map_filter.filter_from_map`` builds the filter from it and a robot alone. A folder::

    safety_map.yaml     objects (name, label, label source and confidence, point count,
                        envelopes), held object, the semantic context (relations, caution,
                        rotation, each with its reason; unknown objects), the relation regions
                        as envelopes, the workspace bounds and the provenance
    clouds/NNN_NAME.ply each object's fused point cloud [m] (optional)
    safety_map.png      top view and 3-D view with envelopes and forbidden regions (optional;
                        ``viz.safety_map_view.save_safety_map_picture`` draws it)

An envelope is a scene-file part (``{shape: box|cylinder|sphere, size, position, rpy}``, the
exact primitive) or a fitted superquadric (``{shape: superquadric, center, rpy, scale,
epsilon}``, already conservative); positions in metres in the robot base frame, rpy [rad].

Hand edits: delete a relation or a caution object from ``context.semantic`` and reload, and
its region is dropped; add one, and its region is computed on loading from the object's
envelopes (``relation_envelopes``) and its reason recorded as "added by hand". Any malformed
field raises ``SafetyMapError`` naming the file and the field.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from semsafe.exceptions import InvalidInputError, PointCloudError, SafetyMapError, SceneError
from semsafe.geometry.pointcloud_io import load_points, save_points
from semsafe.geometry.rotations import matrix_to_rpy, rpy_to_matrix
from semsafe.geometry.shapes.fitted_part import FittedPart
from semsafe.geometry.shapes.primitives import SHAPES, Primitive
from semsafe.geometry.shapes.superquadric import Superquadric
from semsafe.world.relations import RelationParameters
from semsafe.world.scene import HeldObject, Scene, _Reader
from semsafe.world.semantic_context import SemanticContext, context_from_document
from semsafe.yaml_text import FlowList, YamlFileError, dump_yaml, read_yaml

MAP_FILE = "safety_map.yaml"
PICTURE_FILE = "safety_map.png"
FORMAT_VERSION = 1
Part = Primitive | FittedPart


@dataclass(frozen=True)
class GuardedObject:
    """One scene object as the filter sees it.

    Attributes:
        name: Unique name (what the context's constraints refer to).
        label: What the labeller recognised ("object" when unnamed).
        label_source: ``scene``, ``oracle``, ``names``, ``clip`` or ``none``.
        confidence: Share of the object's detections that voted for ``label``, in [0, 1].
        parts: Envelopes (primitives or fitted superquadrics).
        points: The fused cloud (N, 3) [m], or None (a scene file's object).
        point_count: Points the envelopes were fitted to (0 for primitives).
        alive: A person or part of one (a hand, a forearm): trusted only within the people's
            speed bound (``control.certifier.speed_bounds``).
        moving: A live map saw it move recently (``perception.map_tracker``).
        velocity: Its estimated velocity (3,) [m/s] in a live map, or None.
    """

    name: str
    label: str
    label_source: str
    confidence: float
    parts: tuple[Part, ...]
    points: np.ndarray | None = field(default=None, repr=False, compare=False)
    point_count: int = 0
    alive: bool = False
    moving: bool = False
    velocity: np.ndarray | None = field(default=None, repr=False, compare=False)


@dataclass(frozen=True)
class RegionEnvelope:
    """The forbidden region of one (object, relation): the parts the held object must not enter."""

    obj: str
    relation: str
    parts: tuple[Part, ...]


@dataclass(frozen=True)
class SafetyMap:
    """Objects with envelopes, the held object, its semantic context and regions (module doc)."""

    objects: tuple[GuardedObject, ...]
    held: HeldObject | None
    context: SemanticContext
    regions: tuple[RegionEnvelope, ...]
    workspace: RelationParameters = field(default_factory=RelationParameters)
    provenance: dict[str, Any] = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        names = [o.name for o in self.objects]
        if len(set(names)) != len(names):
            raise InvalidInputError(f"object names must be unique, got {names}")
        unknown = sorted(({o for o, _ in self.context.relations} | set(self.context.caution)) - set(names))
        if unknown:
            raise InvalidInputError(f"the context names objects the map does not have: {unknown}")

    def object(self, name: str) -> GuardedObject:
        """The object called ``name``."""
        for o in self.objects:
            if o.name == name:
                return o
        raise KeyError(name)

    def save(self, folder: str | Path) -> Path:
        """Write the folder (module doc); returns the YAML file's path."""
        root = Path(folder)
        (root / "clouds").mkdir(parents=True, exist_ok=True)
        objects = []
        for k, o in enumerate(self.objects):
            entry = {
                "name": o.name,
                "label": o.label,
                "label_source": o.label_source,
                "confidence": round(float(o.confidence), 4),
                "points": int(o.point_count),
                "envelopes": [_part_document(p) for p in o.parts],
            }
            if o.points is not None:
                entry["cloud"] = f"clouds/{k:03d}_{re.sub(r'[^A-Za-z0-9_-]+', '_', o.name)}.ply"
                save_points(root / entry["cloud"], o.points)
            objects.append(entry)
        held = None
        if self.held is not None:
            held = {"name": self.held.name, "shape": self.held.shape, "size": FlowList(self.held.size)}
        doc = {
            "safety_map": FORMAT_VERSION,
            "held": held,
            "workspace": {k: float(v) for k, v in vars(self.workspace).items()},
            "objects": objects,
            "context": self.context.to_document(),
            "regions": [
                {"object": r.obj, "relation": r.relation, "envelopes": [_part_document(p) for p in r.parts]}
                for r in self.regions
            ],
            "provenance": _plain(self.provenance),
        }
        path = root / MAP_FILE
        path.write_text(dump_yaml(doc))
        return path


def _plain(value: Any) -> Any:
    """``value`` with NumPy scalars and arrays turned into plain Python (for YAML)."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def _part_document(part: Part) -> dict[str, Any]:
    if isinstance(part, Primitive):
        return {
            "shape": part.shape,
            "size": FlowList(part.size),
            "position": FlowList(part.position.tolist()),
            "rpy": FlowList(matrix_to_rpy(part.rotation).tolist()),
        }
    sq = part.superquadric
    return {
        "shape": "superquadric",
        "center": FlowList(sq.center.tolist()),
        "rpy": FlowList(matrix_to_rpy(sq.rotation).tolist()),
        "scale": FlowList(sq.scale.tolist()),
        "epsilon": FlowList(sq.epsilon.tolist()),
    }


class _MapReader(_Reader):
    """Validates one safety map document with the scene files' reader (parts, numbers, held
    object), raising SafetyMapError(path, field, message)."""

    def __init__(self, path: str, root: Path) -> None:
        super().__init__(path)
        self.root = root

    def fail(self, where: str, message: str) -> SafetyMapError:
        return SafetyMapError(self.path, where, message)

    def part(self, value: Any, where: str) -> Part:
        """A scene file's primitive, or a fitted superquadric (module doc)."""
        shape = value.get("shape") if isinstance(value, dict) else None
        if shape in SHAPES:
            return super().part(value, where)
        if shape != "superquadric":
            raise self.fail(
                f"{where}.shape", f"must be superquadric or one of {', '.join(SHAPES)}, got {shape!r}"
            )
        fields = {"shape", "center", "rpy", "scale", "epsilon"}
        d = self.mapping(value, where, fields, fields)
        try:
            return FittedPart(
                Superquadric(
                    self.numbers(d["center"], f"{where}.center", 3),
                    rpy_to_matrix(self.numbers(d["rpy"], f"{where}.rpy", 3)),
                    self.numbers(d["scale"], f"{where}.scale", 3),
                    self.numbers(d["epsilon"], f"{where}.epsilon", 2),
                )
            )
        except InvalidInputError as exc:
            raise self.fail(where, str(exc)) from exc

    def parts(self, value: Any, where: str) -> tuple[Part, ...]:
        if not isinstance(value, list):
            raise self.fail(where, "must be a list of envelopes")
        return tuple(self.part(p, f"{where}[{k}]") for k, p in enumerate(value))

    def guarded(self, value: Any, where: str) -> GuardedObject:
        optional = {"label", "label_source", "confidence", "points", "cloud"}
        d = self.mapping(value, where, {"name", "envelopes"} | optional, {"name", "envelopes"})
        name = d["name"]
        if not isinstance(name, str) or not name.strip():
            raise self.fail(f"{where}.name", "must be a non-empty string")
        parts = self.parts(d["envelopes"], f"{where}.envelopes")
        if not parts:
            raise self.fail(f"{where}.envelopes", "an object needs at least one envelope")
        confidence = d.get("confidence", 1.0)
        if not (isinstance(confidence, int | float) and 0.0 <= confidence <= 1.0):
            raise self.fail(f"{where}.confidence", f"must be a number in [0, 1], got {confidence!r}")
        points = None
        if d.get("cloud") is not None:
            try:
                points = load_points(self.root / str(d["cloud"]))
            except PointCloudError as exc:
                raise self.fail(f"{where}.cloud", exc.reason) from exc
        count = d.get("points", 0 if points is None else len(points))
        if not (isinstance(count, int) and count >= 0):
            raise self.fail(f"{where}.points", f"must be a count, got {count!r}")
        label = str(d.get("label") or name)
        return GuardedObject(
            name, label, str(d.get("label_source") or "file"), float(confidence), parts, points, count
        )

    def safety_map(self, doc: Any) -> SafetyMap:
        fields = {"safety_map", "held", "workspace", "objects", "context", "regions", "provenance"}
        d = self.mapping(doc, "", fields, {"safety_map", "objects", "context"})
        if d["safety_map"] != FORMAT_VERSION:
            raise self.fail(
                "safety_map", f"unsupported format version {d['safety_map']!r} (this is {FORMAT_VERSION})"
            )
        held = self.held(d.get("held"))
        ws = self.mapping(d.get("workspace") or {}, "workspace", set(vars(RelationParameters())), set())
        try:
            workspace = RelationParameters(
                **{k: self.numbers([v], f"workspace.{k}", 1)[0] for k, v in ws.items()}
            )
        except (TypeError, ValueError) as exc:
            raise self.fail("workspace", str(exc)) from exc
        if not isinstance(d["objects"], list):
            raise self.fail("objects", "must be a list of objects")
        objects = [self.guarded(o, f"objects[{k}]") for k, o in enumerate(d["objects"])]
        names = [o.name for o in objects]
        for k, n in enumerate(names):
            if n in names[:k]:
                raise self.fail(f"objects[{k}].name", f"duplicate object name {n!r}")
        try:
            context = context_from_document(d["context"], self.path)
        except SceneError as exc:
            raise self.fail(f"context.{exc.field}".rstrip("."), exc.message) from exc
        strangers = sorted(set(context.objects) - set(names))
        if strangers:
            raise self.fail(
                "context.objects", f"unknown object {strangers[0]!r}; objects: {', '.join(names)}"
            )
        regions = self.regions(d.get("regions") or [], context)
        provenance = d.get("provenance") or {}
        if not isinstance(provenance, dict):
            raise self.fail("provenance", "must be a mapping")
        stored = {(r.obj, r.relation) for r in regions}
        wanted = [r for r in regions if (r.obj, r.relation) in set(context.relations)]
        added = [pair for pair in context.relations if pair not in stored]
        if added:
            from semsafe.world.relation_envelopes import relation_envelopes

            by_name = {o.name: o for o in objects}
            for obj, rel in added:
                wanted.append(
                    RegionEnvelope(obj, rel, tuple(relation_envelopes(by_name[obj].parts, rel, workspace)))
                )
            provenance = {**provenance, "regions_computed_on_loading": [list(p) for p in added]}
        order = {pair: k for k, pair in enumerate(context.relations)}
        wanted.sort(key=lambda r: order[(r.obj, r.relation)])
        return SafetyMap(tuple(objects), held, context, tuple(wanted), workspace, provenance)

    def regions(self, value: Any, context: SemanticContext) -> list[RegionEnvelope]:
        if not isinstance(value, list):
            raise self.fail("regions", "must be a list of regions")
        out = []
        for k, r in enumerate(value):
            d = self.mapping(
                r, f"regions[{k}]", {"object", "relation", "envelopes"}, {"object", "relation", "envelopes"}
            )
            if d["object"] not in context.objects:
                raise self.fail(f"regions[{k}].object", f"unknown object {d['object']!r}")
            out.append(
                RegionEnvelope(
                    str(d["object"]),
                    str(d["relation"]),
                    self.parts(d["envelopes"], f"regions[{k}].envelopes"),
                )
            )
        return out


def load_safety_map(folder: str | Path) -> SafetyMap:
    """Read a safety map folder (or its ``safety_map.yaml``); see the module doc."""
    root = Path(folder)
    path = root if root.suffix in (".yaml", ".yml") else root / MAP_FILE
    try:
        doc = read_yaml(path)
    except YamlFileError as exc:
        raise SafetyMapError(str(path), "", exc.reason) from exc
    return _MapReader(str(path), path.parent).safety_map(doc)


def is_safety_map(path: str | Path) -> bool:
    """Whether ``path`` is a safety map folder (holds ``safety_map.yaml``)."""
    return (Path(path) / MAP_FILE).is_file()


def safety_map_from_scene(scene: Scene, t: float = 0.0) -> SafetyMap:
    """The idealised map of a scene file at time t [s]: the primitives of the objects present
    then, where they are, as envelopes, its ``semantic:`` block as the context (reason "given in
    the scene file") and the exact relation boxes as regions."""
    present = [o for o in scene.objects if o.motion.is_present(t)]
    names = tuple(o.name for o in present)
    spec = scene.semantic
    relations = tuple((o, r) for o, r in spec.relations if o in names)
    caution = tuple(o for o in spec.caution if o in names)
    given = "given in the scene file"
    reasons = {f"{o} {r}": given for o, r in relations} | {f"caution {o}": given for o in caution}
    if spec.rotation_constrained:
        reasons["rotation"] = given
    context = SemanticContext(
        scene.held.name if scene.held else "",
        names,
        relations,
        caution,
        spec.rotation,
        reasons,
        scene.description,
        "scene file",
    )
    objects = tuple(GuardedObject(o.name, o.name, "scene", 1.0, o.parts_at(t)) for o in present)
    regions = tuple(
        RegionEnvelope(obj, rel, tuple(scene.relation_regions(obj, rel, t))) for obj, rel in relations
    )
    return SafetyMap(objects, scene.held, context, regions, scene.workspace, {"source": scene.path})
