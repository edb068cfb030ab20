"""The offline rules reasoner, its open-vocabulary properties, the context YAML, the benchmark."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from semsafe.cli.main import main
from semsafe.exceptions import DatasetError, SceneError
from semsafe.reasoning.benchmark import load_dataset, score
from semsafe.reasoning.hazard_rules import rules_context
from semsafe.reasoning.object_properties import object_properties
from semsafe.world.semantic_context import HAND_EDIT, SemanticContext, load_context

DEV = Path(__file__).resolve().parents[1] / "benchmarks" / "data" / "semantic_constraints_dev.yaml"


@pytest.mark.parametrize(
    ("name", "present", "absent"),
    [
        # Phrasings the lexicon never lists whole: heads, modifiers, content, suffixes.
        ("a bowl of miso soup", {"open_liquid", "hot_liquid"}, {"open_water"}),
        ("steaming mug of chamomile", {"hot"}, set()),
        ("glass of iced tea", {"open_liquid"}, {"hot_liquid"}),
        ("sealed bottle of juice", {"liquid"}, {"open_liquid"}),
        ("open bottle of vinegar", {"open_liquid"}, set()),
        ("empty coffee mug", set(), {"liquid", "open_liquid"}),
        ("unlit candle", set(), {"flame"}),
        ("candle", set(), {"flame"}),
        ("burning incense stick", {"flame"}, set()),
        ("birthday candles, lit", {"flame"}, set()),
        ("an e-reader", {"electronic"}, set()),
        ("coffeemug", {"fragile", "container"}, set()),  # coffee + mug, neither source knows it whole
        ("a crystal decanter", {"fragile"}, {"open_liquid"}),
        ("toy knife", set(), {"sharp", "metal"}),
        ("plastic fork", set(), {"metal"}),
        ("box cutter", {"sharp"}, set()),
        ("raw salmon fillet", {"raw_meat"}, set()),
        ("smoked salmon", set(), {"raw_meat"}),
        ("bathtub", {"open_water"}, set()),
        ("sink", set(), {"open_water", "liquid"}),
        ("bucket filled with water", {"open_water"}, set()),
        ("glass coffee table", {"fragile"}, {"liquid", "hot"}),
        ("laptop bag", set(), {"electronic"}),
        ("person's forearm", {"person"}, set()),
        ("wooden cutting board", set(), {"flammable", "fragile", "metal"}),
        ("cast iron skillet", {"heavy", "metal"}, set()),
    ],
)
def test_properties_follow_heads_modifiers_and_contents(name, present, absent):
    props = object_properties(name).properties
    assert present <= props, (name, sorted(props))
    assert not absent & props, (name, sorted(props))


def test_unseen_phrasings_of_known_hazards_give_the_conventional_constraints():
    soup = rules_context("a bowl of miso soup", ["toddler", "tablet", "wooden spoon"])
    assert soup.items() == {
        ("relation", "toddler", "above"),
        ("relation", "toddler", "around"),
        ("relation", "tablet", "above"),
        ("caution", "toddler"),
        ("caution", "tablet"),
        ("rotation",),
    }
    spray = rules_context("can of hairspray", ["radiator", "gas hob", "lit tealight", "fruit basket"])
    assert {("relation", "radiator", "in_front_of"), ("relation", "gas hob", "on")} <= spray.items()
    assert ("relation", "lit tealight", "above") in spray.items()
    assert not {i for i in spray.items() if "fruit basket" in i}
    assert spray.rotation == "free"
    assert rules_context("dumbbell", ["glass table", "rug"]).relations == (("glass table", "above"),)
    assert rules_context("electric razor", ["bathtub", "towel"]).relations == (("bathtub", "above"),)
    assert rules_context("spoon", ["microwave oven", "fridge"]).relations == (("microwave oven", "inside"),)


def test_harmless_objects_and_empty_hands_give_nothing():
    for held in ("dry sponge", "nothing", "", "wooden spoon", "pencil", "empty plastic cup"):
        context = rules_context(held, ["laptop", "cat", "lit candle", "microwave"])
        assert context.items() == set(), held


def test_every_item_has_a_reason_naming_both_objects():
    context = rules_context("kettle of boiling water", ["person's hand", "toaster"])
    assert context.rotation == "constrained"
    for obj, rel in context.relations:
        assert obj in context.reasons[f"{obj} {rel}"] and "kettle" in context.reasons[f"{obj} {rel}"]
    assert set(context.reasons) >= {f"caution {o}" for o in context.caution} | {"rotation"}


def test_context_yaml_round_trip_and_hand_edits(tmp_path):
    context = rules_context("stove top spray can", ["stove", "microwave"], scene="kitchen")
    path = tmp_path / "ctx.yaml"
    context.save(path)
    loaded = load_context(path)
    assert loaded == context
    assert loaded.reasons == context.reasons
    text = path.read_text().replace("caution: [stove]", "caution: [stove, microwave]")
    path.write_text(text)
    edited = load_context(path)
    assert edited.caution == ("stove", "microwave") and edited.reasons["caution microwave"] == HAND_EDIT
    # the semantic block is a scene file's block: it reaches the filter as a SemanticSpec
    assert edited.semantic_spec().relations == context.relations


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        ("caution: [stove]", "semantic.caution[0]"),
        ("rotation: free", "semantic.rotation"),
        ("backend: rules", "colour"),
    ],
)
def test_bad_context_files_name_the_field(tmp_path, edit, field):
    path = tmp_path / "ctx.yaml"
    SemanticContext("spray can", ("stove",), (("stove", "on"),), ("stove",)).save(path)
    bad = {
        "caution: [stove]": "caution: [oven]",
        "rotation: free": "rotation: maybe",
        "backend: rules": "colour: red",
    }
    path.write_text(path.read_text().replace(edit, bad[edit]))
    with pytest.raises(SceneError) as err:
        load_context(path)
    assert err.value.field == field


def test_dev_split_scores_and_lists_errors():
    cases = load_dataset(DEV)
    result = score(cases, lambda c: rules_context(c.held, c.objects, c.scene))
    assert result.cases == 30 and result.items == sum(len(c.expected) for c in cases)
    assert result.precision >= 0.95 and result.recall >= 0.95
    # the scorer counts what it is given: a reasoner that constrains nothing has recall 0
    empty = score(cases, lambda c: SemanticContext(c.held, c.objects))
    assert empty.recall == 0.0 and len(empty.errors) == result.items
    assert all(e["error"] == "false_negative" for e in empty.errors)


@pytest.mark.parametrize(
    ("case", "message"),
    [
        ("- {id: x1, held: knife, objects: [cat]}", "x1: expected: required field missing"),
        (
            "- {id: x2, held: knife, objects: [cat], expected: {relations: [[dog, around]]}}",
            "x2: expected.relations[0]",
        ),
        (
            "- {id: x3, held: knife, objects: [cat], expected: {relations: [[cat, over]]}}",
            "x3: expected.relations[0]: unknown relation",
        ),
        ("- {id: x4, held: 3, objects: [cat], expected: {}}", "x4: held"),
    ],
)
def test_malformed_datasets_name_the_case_and_field(tmp_path, capsys, case, message):
    path = tmp_path / "bad.yaml"
    path.write_text(f"version: 1\ncases:\n  {case}\n")
    with pytest.raises(DatasetError) as err:
        load_dataset(path)
    assert message in str(err.value)
    assert main(["bench-reasoner", str(path)]) == 2
    assert message in capsys.readouterr().err


def test_relation_on_survives_yaml_booleans(tmp_path):
    path = tmp_path / "d.yaml"
    path.write_text(
        "cases:\n  - {id: a, held: spray can, objects: [stove], expected: {relations: [[stove, on]]}}\n"
    )
    assert ("relation", "stove", "on") in load_dataset(path)[0].expected


def test_bench_reasoner_json_and_reason_cli(tmp_path, capsys):
    assert main(["bench-reasoner", str(DEV), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc) >= {"precision", "recall", "cases", "items", "per_kind", "errors"}
    assert set(doc["per_kind"]) == {"relation", "caution", "rotation"} and doc["cases"] == 30
    out = tmp_path / "c.yaml"
    argv = ["reason", "--held", "cup of water", "--objects", "laptop", "books", "--scene", "desk"]
    assert main([*argv, "-o", str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["semantic"]["relations"] == [["laptop", "above"], ["books", "above"]]
    assert load_context(out).caution == ("laptop",)
    assert main(["reason", "--held", "knife", "--objects", "cat"]) == 0
    assert "never around" in capsys.readouterr().out
