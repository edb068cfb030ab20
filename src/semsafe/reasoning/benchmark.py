"""The semantic-constraint benchmark: dataset loading and micro-averaged scoring.

Dataset format (``shared/benchmarks/semantic_constraints_dev.yaml``): ``version: 1`` and
``cases``, each with ``id``, ``scene``, ``held``, ``objects`` and ``expected`` (``relations``
as [object, relation] pairs, ``caution`` objects, ``rotation`` constrained or free). A case's
items are ("relation", object, relation), ("caution", object) and ("rotation",) when
constrained; precision = |predicted & expected| / |predicted| and recall = |predicted &
expected| / |expected|, summed over all cases (micro average), overall and per kind.

Each predicted item is also counted by the source its reason names (``reason_source``): the
conservative rule for unknown objects, a compound's modifier, the WordNet taxonomy or the
hand lexicon (the ``rules`` backend's reasons; any other reason counts as "other").
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from semsafe.exceptions import DatasetError, SceneError
from semsafe.reasoning.hazard_rules import UNKNOWN_REASON
from semsafe.schema import FieldChecker
from semsafe.world.scene import parse_semantic
from semsafe.world.semantic_context import SemanticContext
from semsafe.yaml_text import YamlFileError, read_yaml

KINDS = ("relation", "caution", "rotation")
SOURCES = ("unknown", "compound", "taxonomy", "lexicon", "other")


def reason_source(reason: str) -> str:
    """Which source decided an item, from its reason (module doc)."""
    if reason.startswith(UNKNOWN_REASON):
        return "unknown"
    if " suggests " in reason:
        return "compound"
    if "(WordNet " in reason:
        return "taxonomy"
    if "(lexicon)" in reason:
        return "lexicon"
    return "other"


@dataclass(frozen=True)
class Case:
    """One benchmark case and its expected context."""

    id: str
    scene: str
    held: str
    objects: tuple[str, ...]
    expected: set[tuple[str, ...]]


def load_dataset(path: str | Path) -> list[Case]:
    """Read and validate a dataset; a malformed one raises ``DatasetError`` (case, field)."""
    path = str(path)
    try:
        doc = read_yaml(path)
    except YamlFileError as exc:
        raise DatasetError(path, "-", "", exc.reason) from exc
    if not isinstance(doc, dict) or not isinstance(doc.get("cases"), list):
        raise DatasetError(path, "-", "cases", "the file must be a mapping with a list of cases")
    if not doc["cases"]:
        raise DatasetError(path, "-", "cases", "the dataset has no cases: nothing to score")
    cases, seen = [], set()
    for i, raw in enumerate(doc["cases"]):
        case_id = str(raw.get("id", f"#{i}")) if isinstance(raw, dict) else f"#{i}"
        cases.append(_case(raw, case_id, path))
        if case_id in seen:
            raise DatasetError(path, case_id, "id", "duplicate case id")
        seen.add(case_id)
    return cases


def _case(raw: Any, case_id: str, path: str) -> Case:
    check = FieldChecker(lambda where, message: DatasetError(path, case_id, where, message))
    if not isinstance(raw, dict):
        raise check.fail("", "must be a mapping")
    for key in ("id", "held", "objects", "expected"):
        if key not in raw:
            raise check.fail(key, "required field missing")
    held = check.string(raw["held"], "held")
    objects = check.names(raw["objects"], "objects")
    try:
        spec = parse_semantic(raw["expected"], set(objects), path)
    except SceneError as exc:
        raise check.fail(exc.field.replace("semantic", "expected", 1), str(exc).split(": ", 2)[-1]) from exc
    expected = SemanticContext(held, tuple(objects), spec.relations, spec.caution, spec.rotation).items()
    return Case(case_id, str(raw.get("scene") or ""), held, tuple(objects), expected)


@dataclass(frozen=True)
class Score:
    """Benchmark result: micro-averaged precision and recall, per kind, and every error."""

    precision: float
    recall: float
    cases: int
    items: int
    per_kind: dict[str, dict[str, float]]
    errors: list[dict[str, Any]]
    ms_per_case: float
    statuses: dict[str, int]
    sources: dict[str, int]
    """Predicted items per deciding source (``SOURCES``)."""

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def _ratio(num: int, den: int) -> float:
    return num / den if den else 1.0


def score(cases: list[Case], reason: Callable[[Case], SemanticContext]) -> Score:
    """Run ``reason`` on every case and score it against the expected items."""
    counts = {k: [0, 0, 0] for k in KINDS}  # true positives, predicted, expected
    errors: list[dict[str, Any]] = []
    statuses: dict[str, int] = {}
    sources = dict.fromkeys(SOURCES, 0)
    elapsed = 0.0
    for case in cases:
        t0 = time.perf_counter()
        context = reason(case)
        elapsed += time.perf_counter() - t0
        statuses[context.status] = statuses.get(context.status, 0) + 1
        predicted = context.items()
        for item in predicted:
            sources[reason_source(context.reason_for(item))] += 1
        for kind in KINDS:
            p = {i for i in predicted if i[0] == kind}
            e = {i for i in case.expected if i[0] == kind}
            counts[kind][0] += len(p & e)
            counts[kind][1] += len(p)
            counts[kind][2] += len(e)
        for item in sorted(predicted - case.expected):
            errors.append({"case": case.id, "error": "false_positive", "item": list(item)})
        for item in sorted(case.expected - predicted):
            errors.append({"case": case.id, "error": "false_negative", "item": list(item)})
    tp, pred, exp = (sum(c[i] for c in counts.values()) for i in range(3))
    per_kind = {
        k: {"precision": _ratio(c[0], c[1]), "recall": _ratio(c[0], c[2]), "items": c[2]}
        for k, c in counts.items()
    }
    return Score(
        _ratio(tp, pred),
        _ratio(tp, exp),
        len(cases),
        exp,
        per_kind,
        errors,
        1e3 * elapsed / max(len(cases), 1),
        statuses,
        sources,
    )
