"""The offline ``rules`` reasoner: common-sense hazard rules over inferred object properties.

For the held object H and every scene object O (properties from ``object_properties``):

 1. H an open liquid:   above O if O is electronic or electrical (and caution) or a paper
                        valuable (books, documents); rotation constrained.
 2. H a hot liquid:     above and around O if O is a person or an animal; caution.
 3. H an open flame:    around and below O if O burns or is heat-sensitive (paper, fabric,
                        plastic, balloons, aerosols, gas, alcohol); around and above O if O is
                        a person or an animal (a hand burns); caution; rotation constrained.
 4. H sharp:            around O if O is a person, an animal or inflatable; caution.
 5. H heavy or hard:    above O if O is fragile (glass, ceramics, eggs, screens, electronics)
                        or a person or an animal; caution.
 6. H a hot solid:      around O if O burns or is heat-sensitive; around O if O is a person or
                        an animal, with caution.
 7. H metal:            inside O if O is a microwave oven or a toaster.
 8. H aerosol, pressurised or flammable:
                        on and around stoves, in_front_of and around heaters, above and around
                        open flames; caution near each.
 9. H raw meat or fish: above ready-to-eat food.
10. H electrical:       above open water (a filled sink, a bathtub, an aquarium); caution.

Rules combine (a kettle of boiling water is an open and a hot liquid). Everything else gives
no constraint and a free rotation. Deterministic, offline, microseconds per object.

Unknown objects are never safe by default. A scene object none of whose words the lexicon or
the WordNet taxonomy knows (an unnamed ``object_3``, a word never seen) is taken to be everything a hazard can
harm (``UNKNOWN_OBJECT``: electronic, fragile, a paper valuable, flammable, heat-sensitive,
inflatable and alive), so every relation a hazardous held object has with any such object is
constrained; an unknown held object is taken to be every hazard (``UNKNOWN_HELD``: an open
liquid, an open flame, sharp and heavy). Each such item's reason starts with
``UNKNOWN_REASON`` and the context lists the objects in ``unknown``.
"""

from __future__ import annotations

from collections.abc import Sequence

from semsafe.reasoning.object_properties import ObjectProperties, object_properties
from semsafe.world.semantic_context import SemanticContext

EMPTY_HANDS = frozenset({"", "nothing", "none", "empty", "no object", "empty hand", "empty gripper"})

# (held properties, scene-object properties, relations, caution, held description, object description)
RULES: tuple[tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...], bool, str, str], ...] = (
    (("open_liquid",), ("electronic", "electrical"), ("above",), True, "an open liquid", "water-sensitive"),
    (("open_liquid",), ("paper_valuable",), ("above",), False, "an open liquid", "a paper valuable"),
    (("hot_liquid",), ("person", "animal"), ("above", "around"), True, "a hot liquid", "alive"),
    (
        ("flame",),
        ("flammable", "heat_sensitive", "inflatable", "pressurised"),
        ("around", "below"),
        True,
        "an open flame",
        "flammable or heat-sensitive",
    ),
    (("flame",), ("person", "animal"), ("around", "above"), True, "an open flame", "alive (it burns)"),
    (("sharp",), ("person", "animal", "inflatable"), ("around",), True, "sharp", "vulnerable to cuts"),
    (
        ("heavy",),
        ("fragile", "electronic", "person", "animal"),
        ("above",),
        True,
        "heavy",
        "fragile or alive",
    ),
    (
        ("hot_solid",),
        ("flammable", "heat_sensitive", "inflatable"),
        ("around",),
        False,
        "hot",
        "flammable or heat-sensitive",
    ),
    (("hot_solid",), ("person", "animal"), ("around",), True, "hot", "alive"),
    (("metal",), ("microwave",), ("inside",), False, "metal", "a microwave or a toaster"),
    (("flammable", "pressurised"), ("stove",), ("on", "around"), True, "flammable or pressurised", "a stove"),
    (
        ("flammable", "pressurised"),
        ("heater",),
        ("in_front_of", "around"),
        True,
        "flammable or pressurised",
        "a heater",
    ),
    (
        ("flammable", "pressurised"),
        ("flame",),
        ("above", "around"),
        True,
        "flammable or pressurised",
        "a flame",
    ),
    (("raw_meat",), ("ready_food",), ("above",), False, "raw meat", "ready-to-eat food"),
    (("electronic", "electrical"), ("open_water",), ("above",), True, "electrical", "open water"),
)

UNKNOWN_OBJECT = frozenset(
    {"electronic", "fragile", "paper_valuable", "flammable", "heat_sensitive", "inflatable", "person"}
)
UNKNOWN_HELD = frozenset({"open_liquid", "flame", "sharp", "heavy"})
UNKNOWN_REASON = "unknown object: constrained conservatively"

ROTATION_PROPERTIES = ("open_liquid", "flame")
"""Held properties that constrain the rotation (spilling, tipping a flame)."""


def _first(props: ObjectProperties, wanted: tuple[str, ...]) -> str | None:
    return next((p for p in wanted if p in props.properties), None)


def _conservative(props: ObjectProperties, assumed: frozenset[str]) -> ObjectProperties:
    """``props`` of an unknown object with the ``assumed`` properties (module doc)."""
    if props.known:
        return props
    because = "known to neither the lexicon nor the WordNet taxonomy"
    return ObjectProperties(props.name, props.properties | assumed, dict.fromkeys(assumed, because), False)


def rules_context(held: str, objects: Sequence[str], scene: str = "") -> SemanticContext:
    """The semantic context the hazard rules (module doc) infer for ``held`` among ``objects``."""
    objects = tuple(objects)
    if held.strip().lower() in EMPTY_HANDS:
        return SemanticContext(held, objects, scene=scene, backend="rules")
    h = _conservative(object_properties(held), UNKNOWN_HELD)
    unknown = [] if h.known else [held]
    relations: list[tuple[str, str]] = []
    caution: list[str] = []
    reasons: dict[str, str] = {}
    for name in objects:
        o = _conservative(object_properties(name), UNKNOWN_OBJECT)
        if not o.known:
            unknown.append(name)
        for held_props, obj_props, rels, careful, held_words, obj_words in RULES:
            hp, op = _first(h, held_props), _first(o, obj_props)
            if hp is None or op is None:
                continue
            why = f"{held} is {held_words} ({h.why(hp)}); {name} is {obj_words} ({o.why(op)})"
            if not (o.known and h.known):
                why = f"{UNKNOWN_REASON}; {why}"
            for rel in rels:
                if (name, rel) not in relations:
                    relations.append((name, rel))
                    reasons[f"{name} {rel}"] = why
            if careful and name not in caution:
                caution.append(name)
                reasons[f"caution {name}"] = why
    rotation = "free"
    turn = _first(h, ROTATION_PROPERTIES)
    if turn is not None:
        rotation = "constrained"
        what = "an open liquid" if turn == "open_liquid" else "an open flame"
        reasons["rotation"] = f"{held} is {what} ({h.why(turn)}): keep it upright"
    return SemanticContext(
        held,
        objects,
        tuple(relations),
        tuple(caution),
        rotation,
        reasons,
        scene,
        "rules",
        "ok",
        tuple(unknown),
    )
