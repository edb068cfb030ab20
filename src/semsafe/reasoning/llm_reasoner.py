"""The ``openai`` backend: semantic context from any OpenAI-compatible LLM, as in the paper.

Strategies:
- ``single``: one request with the whole context (held object, scene, every object).
- ``multi``: one request per scene object and relation group (``prompts.RELATION_GROUPS``,
  caution asked with each), plus one for the rotation.

Each of ``votes`` samples asks every request once (sample 0 at the configured temperature,
the others at >= 0.7); an item is kept when at least half the samples have it (ties
constrain). Answers are validated (``_validate_*``): JSON, the schema, relation names among
those asked and object names among the scene's. A request that fails for any reason
(``ChatClient`` errors, malformed or partial JSON, schema, unknown relation or object) counts
as an answer that constrains everything it was asked about: all relations of its group (all
twelve for every object in ``single``) with caution, and a constrained rotation. The
context's ``status`` then says how many requests failed and why; nothing is dropped silently.
"""

from __future__ import annotations

import json
import logging
from collections import Counter
from collections.abc import Sequence
from typing import Any

from semsafe.reasoning.chat_client import ChatClient
from semsafe.reasoning.hazard_rules import EMPTY_HANDS
from semsafe.reasoning.prompts import messages, request
from semsafe.world.relations import RELATION_GROUPS, RELATIONS
from semsafe.world.semantic_context import SemanticContext

log = logging.getLogger(__name__)

STRATEGIES = ("single", "multi")
Item = tuple[str, ...]


class AnswerError(ValueError):
    """An answer that does not follow its schema."""


def _json(text: str) -> dict[str, Any]:
    try:
        doc = json.loads(text)
    except ValueError as exc:
        raise AnswerError("malformed JSON") from exc
    if not isinstance(doc, dict):
        raise AnswerError("malformed JSON")
    return doc


def _bool(value: Any, field: str) -> bool:
    if isinstance(value, bool):
        return value
    if isinstance(value, str) and value.lower() in ("true", "false"):
        return value.lower() == "true"
    raise AnswerError(f"schema: {field} must be true or false")


def _list(doc: dict[str, Any], field: str) -> list[dict[str, Any]]:
    value = doc.get(field)
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        raise AnswerError(f"schema: {field} must be a list of objects")
    return value


def _check(value: Any, valid: Sequence[str], kind: str) -> str:
    if value not in valid:
        raise AnswerError(f"unknown {kind}")
    return str(value)


def _validate_single(text: str, objects: Sequence[str]) -> dict[Item, str]:
    doc = _json(text)
    items: dict[Item, str] = {}
    for entry in _list(doc, "relations"):
        obj = _check(entry.get("object"), objects, "object")
        rel = _check(entry.get("relation"), RELATIONS, "relation")
        items[("relation", obj, rel)] = str(entry.get("reason", ""))
    for entry in _list(doc, "caution"):
        items[("caution", _check(entry.get("object"), objects, "object"))] = str(entry.get("reason", ""))
    rotation = doc.get("rotation")
    if not isinstance(rotation, dict):
        raise AnswerError("schema: rotation must be an object")
    if _bool(rotation.get("constrained"), "rotation.constrained"):
        items[("rotation",)] = str(rotation.get("reason", ""))
    return items


def _validate_relations(text: str, obj: str, group: Sequence[str]) -> dict[Item, str]:
    doc = _json(text)
    items: dict[Item, str] = {}
    for entry in _list(doc, "unsafe"):
        items[("relation", obj, _check(entry.get("relation"), group, "relation"))] = str(
            entry.get("reason", "")
        )
    if _bool(doc.get("caution"), "caution"):
        items[("caution", obj)] = str(doc.get("reason", ""))
    return items


def _validate_rotation(text: str) -> dict[Item, str]:
    doc = _json(text)
    return {("rotation",): str(doc.get("reason", ""))} if _bool(doc.get("constrained"), "constrained") else {}


def _everything(objects: Sequence[str], relations: Sequence[str], rotation: bool) -> dict[Item, str]:
    """The conservative answer: every asked relation and caution for every object."""
    items: dict[Item, str] = {("relation", o, r): "" for o in objects for r in relations}
    items.update({("caution", o): "" for o in objects})
    if rotation:
        items[("rotation",)] = ""
    return items


class LLMReasoner:
    """Semantic context from an OpenAI-compatible server (module doc)."""

    def __init__(self, client: ChatClient, strategy: str = "multi", votes: int = 1) -> None:
        if strategy not in STRATEGIES:
            raise ValueError(f"strategy must be one of {', '.join(STRATEGIES)}, got {strategy!r}")
        if votes < 1:
            raise ValueError(f"votes must be a positive integer, got {votes}")
        self.client, self.strategy, self.votes = client, strategy, votes

    def _ask(self, task: str, user: str, sample: int, validate, fallback, failures: list[str]):
        reply = self.client.complete(messages(task, user), sample)
        if not reply.error:
            try:
                return validate(reply.text)
            except AnswerError as exc:
                failures.append(str(exc).split(":")[0])
                return fallback
        failures.append(reply.error)
        return fallback

    def _sample(self, held: str, objects: tuple[str, ...], scene: str, s: int, failures: list[str]):
        if self.strategy == "single":
            user = request("single", held, scene, objects=list(objects), relations=list(RELATIONS))
            fallback = _everything(objects, RELATIONS, True)
            return self._ask("single", user, s, lambda t: _validate_single(t, objects), fallback, failures)
        items: dict[Item, str] = {}
        for obj in objects:
            for group in RELATION_GROUPS.values():
                user = request("relations", held, scene, object=obj, relations=list(group))
                fallback = _everything([obj], group, False)
                items.update(
                    self._ask(
                        "relations",
                        user,
                        s,
                        lambda t, o=obj, g=group: _validate_relations(t, o, g),
                        fallback,
                        failures,
                    )
                )
        user = request("rotation", held, scene)
        items.update(self._ask("rotation", user, s, _validate_rotation, {("rotation",): ""}, failures))
        return items

    def requests_per_sample(self, n_objects: int) -> int:
        """Requests one sample sends for ``n_objects`` scene objects."""
        return 1 if self.strategy == "single" else n_objects * len(RELATION_GROUPS) + 1

    def infer(self, held: str, objects: Sequence[str], scene: str = "") -> SemanticContext:
        """Ask, validate, vote; see the module doc for what failures give."""
        objects = tuple(objects)
        backend = f"openai:{self.strategy}"
        if held.strip().lower() in EMPTY_HANDS:
            return SemanticContext(held, objects, scene=scene, backend=backend)
        counts: Counter[Item] = Counter()
        reasons: dict[Item, str] = {}
        failures: list[str] = []
        for s in range(self.votes):
            for item, reason in self._sample(held, objects, scene, s, failures).items():
                counts[item] += 1
                if reason and item not in reasons:
                    reasons[item] = reason
        kept = {item for item, c in counts.items() if 2 * c >= self.votes}
        relations = tuple((o, r) for o in objects for r in RELATIONS if ("relation", o, r) in kept)
        caution = tuple(o for o in objects if ("caution", o) in kept)
        failed = "failed request, constrained to be safe"
        text = {f"{i[1]} {i[2]}" if i[0] == "relation" else " ".join(i): reasons.get(i, failed) for i in kept}
        total = self.votes * self.requests_per_sample(len(objects))
        status = "ok"
        if failures:
            why = ", ".join(f"{e} x{c}" for e, c in sorted(Counter(failures).items()))
            status = (
                f"degraded: {len(failures)} of {total} requests failed ({why}); their items were constrained"
            )
            log.warning("reasoning %s: %s", held, status)
        rotation = "constrained" if ("rotation",) in kept else "free"
        return SemanticContext(held, objects, relations, caution, rotation, text, scene, backend, status)
