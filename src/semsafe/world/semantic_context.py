"""The semantic context of a held object in a scene, with a reason for every constraint.

Saved as a human-editable YAML file whose ``semantic:`` block is exactly the scene files'
block, so a reviewed context can be pasted into a scene (or loaded by ``load_context``):

    held: cup of water
    scene: home office desk
    objects: [laptop, books]
    backend: rules
    status: ok
    semantic:
      relations: [[laptop, above], [books, above]]
      caution: [laptop]
      rotation: constrained
    reasons:
      laptop above: cup of water is an open liquid (cup of water); laptop is electronic (laptop)
      caution laptop: ...
      rotation: ...
    unknown: []                 # objects the reasoner could not place, constrained conservatively

Reasons are keyed "OBJECT RELATION", "caution OBJECT" and "rotation"; an engineer who adds
a constraint by hand may leave its reason out ("added by hand" is recorded on loading).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from semsafe.exceptions import SceneError
from semsafe.schema import FieldChecker
from semsafe.world.scene import SemanticSpec, parse_semantic
from semsafe.yaml_text import FlowList, YamlFileError, dump_yaml, read_yaml

_FIELDS = {"held", "scene", "objects", "backend", "status", "semantic", "reasons", "unknown"}
HAND_EDIT = "added by hand"


@dataclass(frozen=True)
class SemanticContext:
    """Unsafe relations, caution objects and the rotation constraint, each with a reason.

    Attributes:
        held: The held object's name ("" or "nothing" when the hand is empty).
        objects: The scene objects' names, in the given order.
        relations: (object, relation) pairs the held object must not enter.
        caution: Objects near which the robot slows down.
        rotation: "constrained" (keep the held object's orientation) or "free".
        reasons: Reason per key: "OBJECT RELATION", "caution OBJECT", "rotation".
        scene: Free-text scene description.
        backend: Which reasoner produced it.
        status: "ok", or what failed (then the context is the conservative fallback).
        unknown: Objects whose names carry no known property; they are constrained
            conservatively (``hazard_rules.UNKNOWN_OBJECT``) and reported.
    """

    held: str
    objects: tuple[str, ...]
    relations: tuple[tuple[str, str], ...] = ()
    caution: tuple[str, ...] = ()
    rotation: str = "free"
    reasons: dict[str, str] = field(default_factory=dict, compare=False)
    scene: str = ""
    backend: str = "rules"
    status: str = "ok"
    unknown: tuple[str, ...] = ()

    def items(self) -> set[tuple[str, ...]]:
        """Scoring items: ("relation", obj, rel), ("caution", obj), ("rotation",) if constrained."""
        out: set[tuple[str, ...]] = {("relation", o, r) for o, r in self.relations}
        out |= {("caution", o) for o in self.caution}
        if self.rotation == "constrained":
            out.add(("rotation",))
        return out

    def reason_for(self, item: tuple[str, ...]) -> str:
        """The reason of one of ``items()`` ("" when it has none): the key "OBJECT RELATION",
        "caution OBJECT" or "rotation"."""
        keys = {"relation": " ".join(item[1:]), "caution": f"caution {' '.join(item[1:])}"}
        return self.reasons.get(keys.get(item[0], item[0]), "")

    def semantic_spec(self) -> SemanticSpec:
        """The scene files' semantic block (what the filter consumes)."""
        return SemanticSpec(tuple(self.relations), tuple(self.caution), self.rotation)

    def to_document(self) -> dict[str, Any]:
        """The YAML document (module doc)."""
        return {
            "held": self.held,
            "scene": self.scene,
            "objects": FlowList(self.objects),
            "backend": self.backend,
            "status": self.status,
            "semantic": {
                "relations": [FlowList([o, r]) for o, r in self.relations],
                "caution": FlowList(self.caution),
                "rotation": self.rotation,
            },
            "reasons": dict(self.reasons),
            "unknown": FlowList(self.unknown),
        }

    def save(self, path: str | Path) -> None:
        """Write the YAML file (module doc)."""
        Path(path).write_text(dump_yaml(self.to_document(), width=1000))


def load_context(path: str | Path) -> SemanticContext:
    """Read a context YAML file; a malformed one raises ``SceneError`` naming the field."""
    path = str(path)
    try:
        doc = read_yaml(path)
    except YamlFileError as exc:
        raise SceneError(path, "", exc.reason) from exc
    return context_from_document(doc, path)


def context_from_document(doc: Any, path: str = "<context>") -> SemanticContext:
    """Validate and build a context from its YAML document."""
    check = FieldChecker(lambda where, message: SceneError(path, where, message))
    if not isinstance(doc, dict):
        raise check.fail("", "must be a mapping")
    check.mapping(doc, "", _FIELDS)
    objects = check.names(doc.get("objects") or [], "objects")
    held = check.string(doc.get("held") or "", "held")
    spec = parse_semantic(doc.get("semantic"), set(objects), path)
    reasons = doc.get("reasons") or {}
    if not isinstance(reasons, dict):
        raise check.fail("reasons", "must be a mapping of constraint to reason")
    keys = [f"{o} {r}" for o, r in spec.relations] + [f"caution {o}" for o in spec.caution]
    keys += ["rotation"] if spec.rotation == "constrained" else []
    full = {k: str(reasons.get(k, HAND_EDIT)) for k in keys}
    unknown = check.names(doc.get("unknown") or [], "unknown", objects, "the context's object names")
    return SemanticContext(
        held=held,
        objects=tuple(objects),
        relations=spec.relations,
        caution=spec.caution,
        rotation=spec.rotation,
        reasons=full,
        scene=str(doc.get("scene") or ""),
        backend=str(doc.get("backend") or "file"),
        status=str(doc.get("status") or "ok"),
        unknown=tuple(unknown),
    )
