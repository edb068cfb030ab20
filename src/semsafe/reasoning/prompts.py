"""Prompts of the ``openai`` backend: instructions, in-context examples, answer schemas.

Every request's user message is one JSON document (the task, the held object, the scene, the
objects and the relations asked about), every answer one JSON object in the schema the task
names; ``llm_reasoner`` validates it.
"""

from __future__ import annotations

import json
from typing import Any

from semsafe.world.relations import REGISTRY, RELATION_GROUPS, RELATIONS

SYSTEM = (
    "You are the common-sense safety reasoner of a robot arm that carries one object through a scene. "
    "For the held object and the scene objects you decide: which spatial relations between the held "
    "object and each scene object are unsafe (the robot must never move the held object into that "
    "region), near which objects the robot must move slowly (caution), and whether the held object must "
    "be kept upright (rotation constrained: open liquids, open flames). Constrain only real hazards: an "
    "open liquid above electronics or papers, a hot liquid above or around people and animals, a flame "
    "around or below anything flammable, a blade around people or balloons, a heavy object above "
    "fragile things or people, a hot solid around flammables or people, metal inside a microwave or a "
    "toaster, aerosols or flammables on or around stoves, heaters and flames, raw meat above "
    "ready-to-eat food, an electrical device above open water. Harmless combinations get no "
    "constraint. Relations (robot base frame, x forward, z up):\n"
    + "\n".join(f"- {r}: {REGISTRY[r].meaning}" for r in RELATIONS)
    + "\nAnswer with one JSON object in the schema the request names, and nothing else. Every reason "
    "is one short sentence naming the property that makes it unsafe."
)

SCHEMAS = {
    "single": {
        "relations": [{"object": "<scene object>", "relation": "<relation>", "reason": "<why>"}],
        "caution": [{"object": "<scene object>", "reason": "<why>"}],
        "rotation": {"constrained": "<true|false>", "reason": "<why>"},
    },
    "relations": {
        "unsafe": [{"relation": "<one of the relations asked>", "reason": "<why>"}],
        "caution": "<true|false>",
        "reason": "<why caution or not>",
    },
    "rotation": {"constrained": "<true|false>", "reason": "<why>"},
}


def request(task: str, held: str, scene: str, **fields: Any) -> str:
    """The user message of one request: a JSON document with the answer schema."""
    return json.dumps({"task": task, "held": held, "scene": scene, **fields, "answer_schema": SCHEMAS[task]})


EXAMPLES: dict[str, list[tuple[str, dict[str, Any]]]] = {
    "single": [
        (
            request("single", "bowl of hot soup", "kitchen table", objects=["tablet", "child", "napkin"]),
            {
                "relations": [
                    {"object": "tablet", "relation": "above", "reason": "spilled soup would ruin the tablet"},
                    {"object": "child", "relation": "above", "reason": "hot soup could scald the child"},
                    {"object": "child", "relation": "around", "reason": "hot soup could scald the child"},
                ],
                "caution": [
                    {"object": "tablet", "reason": "electronics near an open liquid"},
                    {"object": "child", "reason": "a person near a hot liquid"},
                ],
                "rotation": {"constrained": True, "reason": "tilting the bowl spills the soup"},
            },
        ),
        (
            request("single", "wooden spoon", "kitchen counter", objects=["toaster", "cat"]),
            {
                "relations": [],
                "caution": [],
                "rotation": {"constrained": False, "reason": "nothing can spill"},
            },
        ),
    ],
    "relations": [
        (
            request(
                "relations",
                "lit match",
                "study",
                object="newspaper",
                relations=list(RELATION_GROUPS["vertical"]),
            ),
            {
                "unsafe": [
                    {"relation": "below", "reason": "a flame under paper sets it alight"},
                ],
                "caution": True,
                "reason": "paper is flammable",
            },
        ),
        (
            request(
                "relations", "pencil", "office", object="laptop", relations=list(RELATION_GROUPS["proximity"])
            ),
            {"unsafe": [], "caution": False, "reason": "a pencil cannot harm a laptop"},
        ),
    ],
    "rotation": [
        (
            request("rotation", "glass of milk", "kitchen"),
            {"constrained": True, "reason": "milk spills if tilted"},
        ),
        (
            request("rotation", "stapler", "office"),
            {"constrained": False, "reason": "nothing can spill or drip"},
        ),
    ],
}


def messages(task: str, user: str) -> list[dict[str, str]]:
    """System prompt, the task's in-context examples, then the request."""
    out = [{"role": "system", "content": SYSTEM}]
    for question, answer in EXAMPLES[task]:
        out.append({"role": "user", "content": question})
        out.append({"role": "assistant", "content": json.dumps(answer)})
    out.append({"role": "user", "content": user})
    return out
