"""Build ``semsafe/reasoning/data/noun_taxonomy.tsv.gz`` from WordNet 3.0 (development time only).

Needs Debian's ``wordnet-base`` (``/usr/share/wordnet``) and NLTK (``pip install -e .[taxonomy]``);
the shipped table then needs neither. Run ``python tools/build_noun_taxonomy.py`` to rewrite the
table, ``--check`` to verify that the shipped one is what this script makes (a test does).

For every WordNet noun lemma, lower-cased (single-word proper names, "Ottoman", are left out;
compounds with a name in them, "German shepherd", are kept):

1. The household reading: its senses in the ``HOUSEHOLD_FILES`` (things, foods, substances,
   plants, living beings; no abstractions). If WordNet's tagged corpus has seen any of them
   (count > 0), the file of the most frequent one and its senses there seen at least half as
   often ("paper": the material, not the newspaper; "blinds": the hide and the window blind;
   "counter": the worktop, not the tabulator seen a third as often); else the first sense in
   the first file in ``HOUSEHOLD_FILES`` order (things before living beings: a robot's scene
   is mostly things, and the hand lexicon names the people and pets, so an "ottoman" is the
   seat, not the Turk).
2. Its kind (the senses' lexicographer file: artifact, substance, ...) and its hazard
   properties: those of every ``ROOTS`` synset on the hypernym paths of those senses (the
   sense itself included), with the root that gave each property.
3. The materials an artifact sense's definition names (``DEFINITION_MATERIALS``: "kettle: a
   metal pot", "ottoman: thick cushion used as a seat", "broom: ... bundle of straws"), for
   the properties no root gave. Only the words before a purpose or a relative clause count
   (``definition_materials``): "paper cutter: a cutting implement for cutting sheets of paper"
   names no material of its own.

A lemma whose senses are all abstract (in no household file) is not in the table: it stays
unknown, and the hazard rules treat an unknown object conservatively.
"""

from __future__ import annotations

import argparse
import gzip
import shutil
import sys
import tempfile
import warnings
from pathlib import Path

WORDNET_DIR = Path("/usr/share/wordnet")
TABLE = Path(__file__).resolve().parents[1] / "src/semsafe/reasoning/data/noun_taxonomy.tsv.gz"

HOUSEHOLD_FILES = (
    "noun.artifact",
    "noun.food",
    "noun.substance",
    "noun.object",
    "noun.plant",
    "noun.communication",
    "noun.body",
    "noun.animal",
    "noun.person",
    "noun.Tops",
)
"""Lexicographer files in order of preference for an object in a home, lab or office."""

ROOTS: dict[str, str] = {
    # Electronic devices.
    "electronic_equipment.n.01": "electronic",
    "electronic_device.n.01": "electronic",
    "computer.n.01": "electronic",
    "peripheral.n.01": "electronic",
    "telephone.n.01": "electronic",
    "display.n.06": "electronic fragile",
    "loudspeaker.n.01": "electronic",
    "earphone.n.01": "electronic",
    "radio_receiver.n.01": "electronic",
    "camera.n.01": "electronic fragile",
    "printer.n.03": "electronic",
    "duplicator.n.01": "electronic",
    "projector.n.02": "electronic",
    "electronic_instrument.n.01": "electronic",
    "calculator.n.02": "electronic",
    "alarm.n.02": "electronic",
    # Electrical appliances and wiring.
    "electrical_device.n.01": "electrical",
    "home_appliance.n.01": "electrical",
    "appliance.n.02": "electrical",
    "power_tool.n.01": "electrical",
    "electric_lamp.n.01": "electrical fragile",
    "lamp.n.02": "electrical fragile",
    "light.n.02": "fragile",
    "electric_fan.n.01": "electrical",
    "wall_socket.n.01": "electrical",
    "battery.n.02": "electrical",
    "vacuum.n.04": "electrical",
    "range_hood.n.01": "electrical",
    "water_cooler.n.01": "electrical",
    # Paper, fabric and other things that burn.
    "paper.n.01": "flammable",
    "tissue.n.02": "flammable",
    "cardboard.n.01": "flammable",
    "book.n.02": "flammable paper_valuable",
    "publication.n.01": "flammable paper_valuable",
    "newspaper.n.03": "flammable paper_valuable",
    "photograph.n.01": "flammable paper_valuable",
    "painting.n.01": "flammable",
    "picture.n.01": "fragile",  # framed behind glass
    "fabric.n.01": "flammable",
    "piece_of_cloth.n.01": "flammable",
    "clothing.n.01": "flammable",
    "footwear.n.02": "heat_sensitive",
    "bedclothes.n.01": "flammable",
    "mattress.n.01": "flammable",
    "bed.n.01": "flammable",
    "cushion.n.03": "flammable",
    "upholstery.n.01": "flammable",
    "sofa.n.01": "flammable",
    "armchair.n.01": "flammable",
    "curtain.n.01": "flammable",
    "blind.n.03": "flammable",
    "floor_cover.n.01": "flammable",
    "towel.n.01": "flammable",
    "basket.n.01": "flammable",
    "wicker.n.02": "flammable",
    "bag.n.01": "flammable",
    # Melts or deforms near heat; bursts.
    "plastic.n.01": "heat_sensitive",
    "wax.n.01": "heat_sensitive",
    "candle.n.01": "heat_sensitive needs_lit flame",
    "doll.n.01": "heat_sensitive",
    "balloon.n.01": "inflatable pressurised heat_sensitive",
    "aerosol.n.02": "pressurised flammable metal",
    # Glass and ceramics.
    "glass.n.01": "fragile",
    "glass.n.02": "fragile container",
    "glassware.n.01": "fragile",
    "ceramic.n.01": "fragile",
    "crockery.n.01": "fragile",
    "mirror.n.01": "fragile",
    "window.n.01": "fragile",
    "windowpane.n.01": "fragile",
    "vase.n.01": "fragile",
    "pottery.n.01": "fragile",
    "light_bulb.n.01": "fragile electrical",
    "lens.n.01": "fragile",
    "egg.n.02": "fragile",
    "timepiece.n.01": "fragile",  # a glass face
    "decoration.n.01": "fragile flammable",  # of no stated material: glass, china, paper or cloth
    # Metal, sharp, heavy.
    "metallic_element.n.01": "metal",
    "alloy.n.01": "metal",
    "cutlery.n.02": "metal",
    "can.n.01": "metal closed_container",
    "foil.n.01": "metal",
    "pan.n.01": "metal container",
    "pot.n.01": "metal container",
    "hand_tool.n.01": "metal",
    "coin.n.01": "metal",
    "key.n.01": "metal",
    "jewelry.n.01": "metal",
    "edge_tool.n.01": "sharp metal",
    "cutting_implement.n.01": "sharp",
    "saw.n.02": "sharp metal",
    "hammer.n.02": "heavy metal",
    "weight.n.02": "heavy metal",
    "rock.n.01": "heavy",
    "brick.n.01": "heavy",
    # Heat sources.
    "stove.n.01": "stove",
    "oven.n.01": "stove electrical",
    "hot_plate.n.01": "stove",
    "heater.n.01": "heater",
    "fireplace.n.01": "heater",
    "microwave.n.02": "microwave electrical",
    "toaster.n.02": "microwave electrical",
    "match.n.01": "flame",
    # Living beings.
    "person.n.01": "person",
    "external_body_part.n.01": "person",
    "human_body.n.01": "person",
    "animal.n.01": "animal",
    # Food and drink.
    "edible_fruit.n.01": "ready_food",
    "baked_goods.n.01": "ready_food",
    "dish.n.02": "ready_food",
    "sandwich.n.01": "ready_food",
    "dessert.n.01": "ready_food",
    "snack_food.n.01": "ready_food",
    "cheese.n.01": "ready_food",
    "meat.n.01": "meat",
    "seafood.n.01": "meat",
    "beverage.n.01": "liquid",
    "liquid.n.01": "liquid",
    "alcohol.n.01": "liquid flammable",
    "oil.n.01": "liquid flammable",
    "soup.n.01": "liquid hot",
    "coffee.n.01": "liquid hot",
    "tea.n.01": "liquid hot",
    # Open water and containers.
    "body_of_water.n.01": "open_water",
    "bathtub.n.01": "open_water",
    "swimming_pool.n.01": "open_water",
    "aquarium.n.01": "open_water fragile",
    "container.n.01": "container",
    "vessel.n.03": "container",
    "bottle.n.01": "closed_container",
    "jar.n.01": "closed_container",
    "box.n.01": "closed_container",
}
"""WordNet synsets whose hyponyms share hazard properties (``semsafe.reasoning.lexicon`` names)."""

DEFINITION_MATERIALS: dict[str, str] = {
    **dict.fromkeys("glass porcelain ceramic china earthenware crystal pottery".split(), "fragile"),
    **dict.fromkeys(
        "paper cardboard cloth fabric textile wool woolen cotton linen silk felt leather wicker straw "
        "straws cushion padded upholstered stuffing feathers".split(),
        "flammable",
    ),
    **dict.fromkeys("plastic rubber vinyl nylon polyethylene polystyrene wax".split(), "heat_sensitive"),
    **dict.fromkeys("metal metallic steel iron aluminum aluminium copper brass tin".split(), "metal"),
    "electric": "electrical",
    "electrical": "electrical",
    "electronic": "electronic",
}
"""Words of a definition that state an artifact's material or power, and the property each gives."""

CLAUSE_ENDS = frozenset(
    "for used to that which where who whose when with from into in on by as while like".split()
)
"""Words that end the part of a definition that says what a thing is made of: after them come its
purpose ("for cutting paper"), what it holds or where it goes."""

GENERIC = frozenset(
    "object thing item stuff entity artifact artefact article unit structure device gadget gizmo "
    "gismo widget doodad doohickey thingamajig thingumajig whatsit contraption".split()
)
"""Lemmas left out of the table: they name no kind of thing, so an object called so stays
unknown (and is constrained conservatively) instead of known and harmless."""

LEXNAMES = [
    "adj.all", "adj.pert", "adv.all", "noun.Tops", "noun.act", "noun.animal", "noun.artifact",
    "noun.attribute", "noun.body", "noun.cognition", "noun.communication", "noun.event",
    "noun.feeling", "noun.food", "noun.group", "noun.location", "noun.motive", "noun.object",
    "noun.person", "noun.phenomenon", "noun.plant", "noun.possession", "noun.process",
    "noun.quantity", "noun.relation", "noun.shape", "noun.state", "noun.substance", "noun.time",
    "verb.body", "verb.change", "verb.cognition", "verb.communication", "verb.competition",
    "verb.consumption", "verb.contact", "verb.creation", "verb.emotion", "verb.motion",
    "verb.perception", "verb.possession", "verb.social", "verb.stative", "verb.weather", "adj.ppl",
]  # fmt: skip
"""WordNet 3.0's lexicographer files in file-number order (its ``lexnames``, which Debian's
package does not ship)."""

HEADER = (
    "# semsafe noun taxonomy, derived from WordNet 3.0 by tools/build_noun_taxonomy.py.\n"
    "# WordNet 3.0 Copyright 2006 by Princeton University. All rights reserved.\n"
    "# Licence: WORDNET_LICENSE in this directory.\n"
    "# lemma<TAB>lexicographer file<TAB>senses<TAB>property=root,...\n"
)


def open_wordnet(wordnet_dir: Path = WORDNET_DIR):
    """NLTK's WordNet reader on a copy of Debian's database (NLTK reads only inside its data
    path, and wants the ``lexnames`` file Debian leaves out)."""
    import nltk
    from nltk.corpus.reader.wordnet import WordNetCorpusReader

    if not (wordnet_dir / "data.noun").is_file():
        sys.exit(f"no WordNet database in {wordnet_dir}: apt-get install wordnet-base")
    root = Path(tempfile.mkdtemp(prefix="wordnet-"))
    for path in wordnet_dir.iterdir():
        if path.is_file():
            shutil.copy(path, root / path.name)
    kinds = {"adj": 3, "adv": 4, "noun": 1, "verb": 2}
    lines = [f"{i:02d}\t{name}\t{kinds[name.split('.')[0]]}\n" for i, name in enumerate(LEXNAMES)]
    (root / "lexnames").write_text("".join(lines))
    nltk.data.path.append(str(root))

    class Reader(WordNetCorpusReader):
        def map_wn(self, version="wordnet"):  # no other WordNet version to map to
            return None

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "multilingual functions are not available"
        return Reader(str(root), None)


def household_senses(wn, lemma: str) -> list:
    """The senses of ``lemma`` that a household object called so has (module doc, step 1)."""
    senses = [
        s
        for s in wn.synsets(lemma, "n")
        if s.lexname() in HOUSEHOLD_FILES
        and not s.instance_hypernyms()  # an instance is one named thing, not a kind
        and any(n.name() == lemma for n in s.lemmas())
    ]
    if not senses:
        return []

    def count(sense) -> int:
        return max(n.count() for n in sense.lemmas() if n.name() == lemma)

    top = max(senses, key=count)
    if count(top) > 0:
        return [s for s in senses if s.lexname() == top.lexname() and 2 * count(s) >= count(top)]
    lexname = next(f for f in HOUSEHOLD_FILES if any(s.lexname() == f for s in senses))
    return [next(s for s in senses if s.lexname() == lexname)]


def definition_materials(definition: str) -> list[str]:
    """The ``DEFINITION_MATERIALS`` words of a definition, in order, from each of its clauses
    (split at ";" and "(") up to the first of ``CLAUSE_ENDS``."""
    found = []
    for clause in definition.replace("(", ";").split(";"):
        for word in clause.replace(",", " ").split():
            if word in CLAUSE_ENDS:
                break
            if word in DEFINITION_MATERIALS:
                found.append(word)
    return found


def properties(senses: list) -> dict[str, str]:
    """Property -> the root synset that implies it, over the hypernym paths of ``senses``: the
    nearest root (fewest hypernym steps), ties broken by name, so the table is reproducible.
    Then, for properties no root gave, ``synset:word`` for a material an artifact sense's
    definition names (module doc, step 3)."""
    found: dict[str, tuple[int, str]] = {}
    for sense in senses:
        for path in sense.hypernym_paths():
            for steps, synset in enumerate(reversed(path)):
                for prop in ROOTS.get(synset.name(), "").split():
                    found[prop] = min(found.get(prop, (steps, synset.name())), (steps, synset.name()))
    roots = {prop: root for prop, (_, root) in found.items()}
    for sense in senses:
        if sense.lexname() == "noun.artifact":
            for word in definition_materials(sense.definition()):
                roots.setdefault(DEFINITION_MATERIALS[word], f"{sense.name()}:{word}")
    return roots


def build_table(wn) -> str:
    """The table's text (``HEADER`` then one sorted line per lemma)."""
    unused = set(ROOTS) - {s.name() for s in wn.all_synsets("n")}
    if unused:
        sys.exit(f"ROOTS names synsets WordNet does not have: {sorted(unused)}")
    rows: dict[str, str] = {}
    # Lower-case lemmas first, so that one wins over a compound with a name in it.
    lemmas = {n for s in wn.all_synsets("n") for n in s.lemma_names()}
    for lemma in sorted(lemmas, key=lambda n: (n != n.lower(), n)):
        key = lemma.lower().replace("_", " ")
        # A name: "Ottoman", "Abraham_Lincoln"; a compound with a name in it is a common noun
        # ("German_shepherd", "Bunsen_burner").
        proper_name = all(w[:1].isupper() for w in lemma.split("_"))
        if proper_name or not lemma[0].isalpha() or key in GENERIC or key in rows:
            continue
        senses = household_senses(wn, lemma)
        if not senses:
            continue
        described = ",".join(f"{p}={r}" for p, r in sorted(properties(senses).items()))
        kind = senses[0].lexname().split(".")[1]
        rows[key] = f"{key}\t{kind}\t{','.join(s.name() for s in senses)}\t{described}\n"
    return HEADER + "".join(rows[key] for key in sorted(rows))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare with the shipped table")
    parser.add_argument("--wordnet", type=Path, default=WORDNET_DIR, help="WordNet database directory")
    parser.add_argument("-o", "--output", type=Path, default=TABLE)
    args = parser.parse_args(argv)
    text = build_table(open_wordnet(args.wordnet))
    if args.check:
        shipped = gzip.decompress(args.output.read_bytes()).decode()
        if shipped != text:
            print(f"{args.output} differs from what this script builds: rerun it", file=sys.stderr)
            return 1
        print(f"{args.output}: up to date ({text.count(chr(10)) - HEADER.count(chr(10))} lemmas)")
        return 0
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_bytes(gzip.compress(text.encode(), compresslevel=9, mtime=0))
    print(f"wrote {args.output}: {text.count(chr(10)) - HEADER.count(chr(10))} lemmas")
    return 0


if __name__ == "__main__":
    sys.exit(main())
