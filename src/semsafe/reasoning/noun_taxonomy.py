"""The noun taxonomy: hazard properties of about 52,000 WordNet nouns, for heads the lexicon lacks.

``data/noun_taxonomy.tsv.gz`` is built from WordNet 3.0 by ``tools/build_noun_taxonomy.py``
(its doc says how a noun's household senses and properties are chosen); WordNet's licence is
``data/WORDNET_LICENSE``. Nothing is read from WordNet at run time. The table loads on first
use (about 0.1 s) and stays in memory.
"""

from __future__ import annotations

import gzip
from dataclasses import dataclass
from functools import cache
from importlib.resources import files


@dataclass(frozen=True)
class TaxonomyEntry:
    """One noun of the table: its WordNet senses and, per property, the root synset behind it."""

    lemma: str
    kind: str
    """WordNet's lexicographer file of the senses: "artifact", "substance", "food", ..."""
    senses: tuple[str, ...]
    roots: dict[str, str]

    @property
    def properties(self) -> frozenset[str]:
        return frozenset(self.roots)

    def why(self, prop: str) -> str:
        """The source of ``prop`` for a reason: "bed (WordNet bed.n.01)", "hat (WordNet
        hat.n.01, under clothing.n.01)", "broom (WordNet broom.n.01, whose definition names straws)"."""
        root = self.roots.get(prop)
        sense = self.senses[0]
        if root is not None and ":" in root:  # a material its definition names
            synset, word = root.split(":")
            return f"{self.lemma} (WordNet {synset}, whose definition names {word})"
        if root is None or root in self.senses:
            return f"{self.lemma} (WordNet {sense})"
        return f"{self.lemma} (WordNet {sense}, under {root})"


@cache
def _table() -> dict[str, TaxonomyEntry]:
    raw = files("semsafe.reasoning").joinpath("data/noun_taxonomy.tsv.gz").read_bytes()
    table: dict[str, TaxonomyEntry] = {}
    for line in gzip.decompress(raw).decode().splitlines():
        if line.startswith("#"):
            continue
        lemma, kind, senses, described = line.split("\t")
        roots = dict(item.split("=") for item in described.split(",")) if described else {}
        table[lemma] = TaxonomyEntry(lemma, kind, tuple(senses.split(",")), roots)
    return table


def taxonomy_entry(phrase: str) -> TaxonomyEntry | None:
    """The entry of a lower-case noun phrase ("file cabinet", "showerhead"), or None."""
    return _table().get(phrase)
