"""The WordNet noun taxonomy: its build, and the open-vocabulary classes of issue 21."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from semsafe.reasoning.benchmark import load_dataset, reason_source, score
from semsafe.reasoning.hazard_rules import UNKNOWN_REASON, rules_context
from semsafe.reasoning.lexicon import NOUNS
from semsafe.reasoning.noun_taxonomy import taxonomy_entry
from semsafe.reasoning.object_properties import object_properties

ROOT = Path(__file__).resolve().parents[1]


def _build_script():
    script = ROOT / "tools/build_noun_taxonomy.py"
    spec = importlib.util.spec_from_file_location("build_noun_taxonomy", script)
    build = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(build)
    return build


def _not_in_lexicon(*words: str) -> None:
    """The classes below are about words the hand lexicon does not list."""
    assert not set(words) & set(NOUNS), set(words) & set(NOUNS)


def test_build_script_reproduces_the_shipped_table():
    assert _build_script().main(["--check"]) == 0


def test_a_definition_gives_the_material_it_names_before_any_purpose():
    read = _build_script().definition_materials
    assert read("thick cushion used as a seat") == ["cushion"]
    assert read("a cleaning implement for sweeping; bundle of straws or twigs attached") == ["straws"]
    assert read("a cutting implement for cutting sheets of paper to the desired size") == []
    assert read("a case with a handle; for carrying papers or files or books") == []
    _not_in_lexicon("ottoman", "broom", "hassock")
    candle = rules_context("lit candle", ["ottoman", "broom", "hassock"])
    for name in ("ottoman", "broom", "hassock"):
        assert (name, "below") in candle.relations, name
        assert "whose definition names" in candle.reasons[f"{name} below"], candle.reasons[f"{name} below"]


def test_an_open_container_of_no_stated_material_may_be_glass_or_plastic():
    _not_in_lexicon("water pitcher", "metal bucket", "glass pitcher")
    assert object_properties("water pitcher").has("fragile", "heat_sensitive")
    assert "no material stated" in object_properties("water pitcher").why("fragile")
    hammer = rules_context("hammer", ["water pitcher", "metal bucket"])
    assert ("water pitcher", "above") in hammer.relations
    assert ("metal bucket", "above") not in hammer.relations  # a stated material decides
    glass = object_properties("glass pitcher")
    assert glass.has("fragile") and not glass.has("heat_sensitive")


def test_a_compound_the_taxonomy_knows_takes_only_the_material_of_its_lexicon_head():
    _not_in_lexicon("soap dish", "shower head")
    dish = object_properties("soap dish")  # WordNet files it under fixtures
    assert dish.has("fragile") and dish.why("fragile") == "soap dish is a dish: dish (lexicon)"
    assert not object_properties("shower head").has("person")  # "head" lends no body part


def test_a_measure_word_alone_is_the_thing_itself():
    assert "basket" in NOUNS and "measure" in NOUNS["basket"]  # "a basket of apples"
    assert object_properties("basket").has("flammable")  # a basket alone: wicker


@pytest.mark.parametrize("word", ["ottoman", "mandolin", "shower head", "category", "catalogue"])
def test_no_person_or_animal_inside_a_word(word):
    _not_in_lexicon(word)
    ctx = rules_context("knife", [word])
    reason = ctx.reasons.get(f"{word} around", "")
    # Either the word is known and harmless, or unknown and constrained for that reason only:
    # never a person ("man") or an animal ("cat") found inside it.
    assert (word, "around") not in ctx.relations or reason.startswith(UNKNOWN_REASON), reason
    assert not object_properties(word).has("person", "animal")


def test_known_words_are_not_split_and_unknown_ones_only_at_confirmed_boundaries():
    _not_in_lexicon("ottoman", "category", "coffeemug")
    assert taxonomy_entry("ottoman") is not None  # known whole: the seat, not the Turk
    assert not object_properties("category").known  # no noun ends it after "cat"
    coffeemug = object_properties("coffeemug")
    assert coffeemug.known and coffeemug.has("fragile") and "mug" in coffeemug.why("fragile")


def test_a_compound_of_a_hazardous_modifier_takes_the_union_and_says_so():
    _not_in_lexicon("keyboard piano", "computer case", "printer cart")
    for name, hazard, modifier in [
        ("keyboard piano", "electronic", "keyboard"),
        ("computer case", "electronic", "computer"),
        ("printer cart", "electronic", "printer"),
    ]:
        props = object_properties(name)
        assert props.has(hazard), name
        assert props.why(hazard).startswith(f"{modifier} suggests an electronic device"), props.why(hazard)
    ctx = rules_context("cup of water", ["keyboard piano"])
    assert ("keyboard piano", "above") in ctx.relations
    assert reason_source(ctx.reasons["keyboard piano above"]) == "compound"


def test_a_compound_known_whole_is_what_it_is():
    _not_in_lexicon("file cabinet", "paper cutter", "fire alarm")
    assert not object_properties("file cabinet").has("flammable", "paper_valuable")  # WordNet: furniture
    cutter = object_properties("paper cutter")
    assert cutter.has("sharp") and not cutter.has("flammable")
    assert "WordNet paper_cutter.n.01" in cutter.why("sharp")
    assert not object_properties("fire alarm").has("flame")
    laptop_bag = object_properties("laptop bag")  # the lexicon: a bag
    assert not laptop_bag.has("electronic") and "(lexicon)" in laptop_bag.why("closed_container")


def test_a_modifier_lends_its_material_only_as_a_substance_or_as_the_content():
    _not_in_lexicon(
        "curtain rod", "shower curtain rod", "laundry detergent", "hairspray can", "paraffin block"
    )
    for holder in ("curtain rod", "shower curtain rod"):  # holds a curtain, does not burn like one
        assert not object_properties(holder).has("flammable"), holder
    assert not object_properties("laundry detergent").has("flammable")
    assert object_properties("hairspray can").has("flammable", "pressurised")  # its content
    assert object_properties("paraffin block").has("heat_sensitive")  # paraffin is a substance


def test_gaps_the_lexicon_left_are_filled_from_wordnet():
    _not_in_lexicon("bed", "futon", "grandma", "poodle", "eiderdown")
    candle = rules_context("lit candle", ["bed", "futon", "eiderdown"])
    for name in ("bed", "futon", "eiderdown"):
        assert (name, "around") in candle.relations and (name, "below") in candle.relations, name
        assert "(WordNet " in candle.reasons[f"{name} around"]
    knife = rules_context("knife", ["grandma", "poodle"])
    assert set(knife.caution) == {"grandma", "poodle"} and not knife.unknown
    assert reason_source(knife.reasons["poodle around"]) == "taxonomy"


def test_generic_words_stay_unknown():
    for word in ("object", "thing", "item", "gizmo", "device"):
        assert not object_properties(word).known, word
    assert rules_context("cup of water", ["device"]).unknown == ("device",)


def test_every_reason_names_its_source():
    ctx = rules_context("cup of water", ["laptop", "keyboard piano", "projector", "zorblax"])
    sources = {name: reason_source(ctx.reasons[f"{name} above"]) for name in ctx.objects}
    expected = {"laptop": "lexicon", "keyboard piano": "compound", "projector": "lexicon"}
    expected["zorblax"] = "unknown"
    assert sources == expected
    assert "(lexicon)" in ctx.reasons["rotation"]
    assert reason_source(rules_context("lit candle", ["futon"]).reasons["futon around"]) == "taxonomy"


def test_splits_score_and_count_their_sources():
    data = ROOT / "benchmarks/data"
    for split in ("dev", "extra"):
        result = score(load_dataset(data / f"semantic_constraints_{split}.yaml"), _rules)
        assert result.precision >= 0.98 and result.recall >= 0.98, (split, result.precision, result.recall)
        assert sum(result.sources.values()) == sum(len(c) for c in _predicted(split))
    sweep_cases = load_dataset(data / "semantic_constraints_sweep.yaml")
    sweep = score(sweep_cases, _rules)
    assert sum(len(c.objects) for c in sweep_cases) >= 300
    assert sweep.precision >= 0.95 and sweep.recall >= 0.98, (sweep.precision, sweep.recall)
    assert sweep.sources["taxonomy"] > 0 and sweep.sources["compound"] > 0


def _rules(case):
    return rules_context(case.held, case.objects, case.scene)


def _predicted(split: str) -> list[set]:
    cases = load_dataset(ROOT / f"benchmarks/data/semantic_constraints_{split}.yaml")
    return [_rules(c).items() for c in cases]
