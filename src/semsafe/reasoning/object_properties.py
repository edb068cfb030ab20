"""Hazard properties of an object from its name, open-vocabulary (``lexicon`` for the words).

A name is read as ``[modifiers] [noun modifiers] head [content word content]``:

- Normalise: lower case, possessives, hyphens and underscores split ("person's hand" ->
  "person hand"), articles, size words and numbers dropped ("books_2" -> "books").
- Split off the content at the first content word ("cup | of | water", "sink | filled with |
  water"); the content is read the same way.
- Match noun phrases greedily, longest first (three words down to one), each word also
  tried in its singular form: in the hand lexicon first, then in the WordNet taxonomy
  (``noun_taxonomy``), also written as one word ("shower head" -> "showerhead"). A word
  neither knows is read as two nouns written together only where both parts are known nouns
  of at least three letters ("coffeemug" -> coffee + mug); never by a bare suffix (no "man"
  in "ottoman", no "cat" in "category").
- The head is the last matched phrase of the main part. A measure word ("sheet of paper",
  "roll of foil") or an unknown head passes the role to what it counts or to the preceding
  noun; a measure word alone is read in the taxonomy (a "basket" is wicker). A preceding noun
  in a compound neither source knows lends the head its hazard categories, conservatively
  ("keyboard piano": keyboard suggests an electronic device), and its material only when it
  is a substance or what the head holds ("paraffin block", "hairspray can"; not "shower
  curtain rod"). Modifiers and materials then add and remove properties.
- A closed container (box, bag, bottle) of no stated material is taken to be plastic or
  cardboard: ``heat_sensitive`` (a "glass bottle" or a "tin" is not); an open one (a pitcher,
  a bucket) glass, ceramic or plastic: ``fragile`` and ``heat_sensitive``.
- A compound the taxonomy knows with no material of its own takes the material of its head
  in the lexicon ("soap dish": a dish, so fragile), never the head's other properties.
- Derived properties: ``open_liquid`` (a liquid not in a closed or sealed container, unless
  opened), ``hot_liquid``, ``hot_solid``, ``flame`` (candles and lighters only when lit),
  ``raw_meat`` (meat marked raw, or minced), ``open_water`` (a basin filled with water).

Every property records the words it came from and their source (lexicon, WordNet, a
compound's modifier), for the reasons in ``SemanticContext``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from semsafe.reasoning.lexicon import CONTENT_WORDS, MATERIALS, MODIFIERS, NOUNS, STOPWORDS
from semsafe.reasoning.noun_taxonomy import TaxonomyEntry, taxonomy_entry

MATERIAL_LIKE = frozenset({"flammable", "fragile", "metal", "heat_sensitive"})
"""What a preceding noun lends its head when it is a substance ("paraffin block") or what the head
holds ("hairspray can", "laundry basket"), and not otherwise ("shower curtain rod")."""

SUGGESTED = {
    "electronic": "an electronic device",
    "electrical": "an electrical appliance",
    "paper_valuable": "a paper valuable",
    "inflatable": "an inflatable",
    "pressurised": "a pressurised container",
    "sharp": "a blade",
    "heavy": "a heavy object",
    "flame": "an open flame",
    "needs_lit": "a flame when lit",
    "stove": "a stove",
    "heater": "a heater",
}
HAZARD_CATEGORIES = frozenset(SUGGESTED)
"""What any preceding noun lends its head, conservatively, in a compound neither the lexicon
nor the taxonomy knows ("keyboard piano" is electronic, "knife block" sharp). Not lent: whom a
thing is for ("hand towel", "dog bed"), what it is used in or on ("toilet brush", "microwave
cart"), liquids and foods (what it may hold, which "of" states)."""

BASINS = frozenset({"sink", "basin", "tub", "bucket", "pail", "bowl", "pot", "tank", "bath", "washbasin"})
"""Containers that hold open water when filled ("sink filled with water")."""

_MAX_PHRASE = 3


@dataclass(frozen=True)
class ObjectProperties:
    """Properties of one named object and, per property, the words that implied it."""

    name: str
    properties: frozenset[str]
    evidence: dict[str, str] = field(default_factory=dict, compare=False)
    known: bool = True
    """Whether any word of the name is in the lexicon (a noun, a material or a modifier); an
    unknown object (``object_3``, a word semsafe has never seen) is constrained conservatively
    by the hazard rules."""

    def has(self, *props: str) -> bool:
        """True when the object has any of ``props``."""
        return any(p in self.properties for p in props)

    def why(self, prop: str) -> str:
        """The words behind ``prop`` (for a reason string)."""
        return self.evidence.get(prop, self.name)


def _tokens(text: str) -> list[str]:
    text = text.lower().replace("\u2019", "'")
    text = re.sub(r"'s\b", " ", text)
    text = re.sub(r"[^a-z0-9\- ]+", " ", text)
    words = []
    for word in text.split():
        if word in MODIFIERS or word in MATERIALS or word in NOUNS:
            words.append(word)
        else:
            words.extend(w for w in word.split("-") if w)
    # Numbers carry no hazard: "books_2" (a numbered duplicate) is read as "books".
    return [w for w in words if w not in STOPWORDS and not w.isdigit()]


def _singulars(word: str) -> list[str]:
    """The word and its plausible singular forms (English plural rules, most specific first)."""
    forms = [word]
    if word.endswith("ves"):
        forms += [word[:-3] + "f", word[:-3] + "fe"]
    if word.endswith("ies") and len(word) > 4:
        forms.append(word[:-3] + "y")
    if word.endswith("es") and len(word) > 3:
        forms.append(word[:-2])
    if word.endswith("s") and not word.endswith("ss") and len(word) > 3:
        forms.append(word[:-1])
    return forms


@dataclass(frozen=True)
class _Noun:
    """A matched noun phrase, its properties and its source (the lexicon, or a taxonomy entry;
    ``head``: the lexicon's head noun that lent a taxonomy compound its material)."""

    key: str
    props: frozenset[str]
    entry: TaxonomyEntry | None = None
    head: _Noun | None = None

    def why(self, prop: str) -> str:
        if self.head is not None and prop not in self.entry.properties:
            return f"{self.key} is a {self.head.key}: {self.head.why(prop)}"
        return self.entry.why(prop) if self.entry else f"{self.key} (lexicon)"

    @property
    def is_material(self) -> bool:
        """A substance ("paper", "wax"), which lends its material to the noun it modifies."""
        entry = self.entry or taxonomy_entry(self.key)
        return self.key in MATERIALS or (entry is not None and entry.kind == "substance")


def _lookup(phrase: list[str]) -> _Noun | None:
    """A phrase's noun: the lexicon's entry first, then the taxonomy's (also written as one
    word: "shower head" -> "showerhead"), each trying singular forms of the last word."""
    for last in _singulars(phrase[-1]):
        key = " ".join([*phrase[:-1], last])
        if key in NOUNS:
            return _Noun(key, NOUNS[key])
    for last in _singulars(phrase[-1]):
        for key in dict.fromkeys((" ".join([*phrase[:-1], last]), "".join([*phrase[:-1], last]))):
            entry = taxonomy_entry(key)
            if entry is not None:
                return _with_head_material(_Noun(key, entry.properties, entry), phrase)
    return None


def _with_head_material(noun: _Noun, phrase: list[str]) -> _Noun:
    """A compound the taxonomy knows but gives no material takes its head's from the lexicon:
    a "soap dish" is a dish, so fragile (WordNet files it under fixtures). The head lends only
    its material, not what it is: a "shower head" is no body part."""
    if len(phrase) < 2 or noun.props & MATERIAL_LIKE or any(w in MATERIALS for w in phrase[:-1]):
        return noun  # a material of its own, or one its words state ("wooden spoon")
    head = _lookup(phrase[-1:])
    if head is None or head.entry is not None or not head.props & MATERIAL_LIKE:
        return noun
    return _Noun(noun.key, noun.props | (head.props & MATERIAL_LIKE), noun.entry, head)


def _closed_compound(word: str) -> list[_Noun]:
    """An unknown word read as two known nouns written together ("teacup" -> tea + cup), split
    only where both parts are nouns of at least three letters: no "man" in "ottoman" (a word
    the taxonomy knows), no "cat" in "category" ("egory" is no word)."""
    for start in range(3, len(word) - 2):
        head = _lookup([word[start:]])
        modifier = _lookup([word[:start]]) if head is not None else None
        if modifier is not None:
            return [modifier, head]
    return []


@dataclass
class _Phrase:
    nouns: list[_Noun]
    modifiers: list[str]
    head_known: bool
    """Whether the last word belongs to a known noun (else the head is unknown: "zorblax holder")."""


def _parse(words: list[str]) -> _Phrase:
    nouns: list[_Noun] = []
    modifiers: list[str] = []
    noun_end, last_word = -1, -1  # end of the last known noun, index of the last other word
    i = 0
    while i < len(words):
        for n in range(min(_MAX_PHRASE, len(words) - i), 0, -1):
            found = _lookup(words[i : i + n])
            # A single word that is a material or a modifier before another word modifies it.
            if found and n == 1 and i + 1 < len(words) and words[i] in (MATERIALS.keys() | MODIFIERS.keys()):
                found = None
            if found:
                nouns.append(found)
                i += n
                noun_end = last_word = i - 1
                break
        else:
            word = words[i]
            if word in MATERIALS or word in MODIFIERS:
                modifiers.append(word)
            else:
                parts = _closed_compound(word)
                if parts:
                    nouns.extend(parts)
                    noun_end = i
                last_word = i
            i += 1
    return _Phrase(nouns, modifiers, bool(nouns) and noun_end == last_word)


def _split_content(words: list[str]) -> tuple[list[str], list[str]]:
    text = " " + " ".join(words) + " "
    best = None
    for marker in CONTENT_WORDS:
        at = text.find(" " + marker + " ")
        if at >= 0 and (best is None or at < best[0]):
            best = (at, marker)
    if best is None:
        return words, []
    at, marker = best
    return text[:at].split(), text[at + len(marker) + 2 :].split()


class _Builder:
    """Properties being collected, each with the first words that implied it."""

    def __init__(self) -> None:
        self.props: set[str] = set()
        self.evidence: dict[str, str] = {}

    def add(self, props: frozenset[str] | set[str], because: str) -> None:
        for p in props:
            self.props.add(p)
            self.evidence.setdefault(p, because)

    def add_noun(self, props: frozenset[str] | set[str], noun: _Noun, suggests: bool = False) -> None:
        """Add ``props`` with ``noun``'s source; ``suggests``: lent by a modifier noun."""
        for p in props:
            self.add({p}, f"{noun.key} suggests {SUGGESTED[p]}: {noun.why(p)}" if suggests else noun.why(p))

    def why(self, prop: str, default: str) -> str:
        return self.evidence.get(prop, default)


def _read(phrase: _Phrase, out: _Builder) -> None:
    """Add the properties of one parsed phrase (no content part) to ``out``."""
    if phrase.nouns:
        head = phrase.nouns[-1] if phrase.head_known else None
        before = phrase.nouns[:-1] if phrase.head_known else phrase.nouns
        if head is not None and "measure" in head.props and before:
            head, before = before[-1], before[:-1]
        elif head is not None and "measure" in head.props and (entry := taxonomy_entry(head.key)):
            # A measure word alone is the thing itself: a "basket" is wicker.
            head = _Noun(head.key, entry.properties, entry)
        if head is not None:
            out.add_noun(head.props - {"measure"}, head)
        holds = head is not None and bool(head.props & {"container", "closed_container"})
        for noun in before:
            out.add_noun(noun.props & HAZARD_CATEGORIES, noun, suggests=True)
            if noun.is_material or holds:
                out.add_noun(noun.props & MATERIAL_LIKE, noun)
    for word in phrase.modifiers:
        added, removed = MATERIALS.get(word) or MODIFIERS[word]
        out.props -= removed
        out.add(added, f"{word} (lexicon)")


def object_properties(name: str) -> ObjectProperties:
    """Hazard properties of the object called ``name`` (see the module doc)."""
    words = _tokens(name)
    whole = " ".join(words)
    main_words, content_words = ([whole], []) if whole in NOUNS else _split_content(words)
    if not main_words:  # only a content part survived ("of water")
        main_words, content_words = content_words, []
    main_phrase = _parse(main_words)
    out = _Builder()
    _read(main_phrase, out)
    head = main_phrase.nouns[-1].props if main_phrase.nouns and main_phrase.head_known else frozenset()
    content = _Builder()
    if content_words:
        _read(_parse(content_words), content)
        # The content lends its hazards (a bowl of fruit is food, a box of matches burns),
        # not its container roles.
        for prop in content.props - {"container", "closed_container", "measure"}:
            out.add({prop}, content.why(prop, " ".join(content_words)))
    is_container = bool(head & {"container", "closed_container"})
    if is_container and not out.props & MATERIAL_LIKE:
        # A box, a bag or a bottle of no stated material may be cardboard or plastic; an open
        # vessel (a pitcher, a bucket) glass, ceramic or plastic.
        role = "closed_container" if "closed_container" in head else "container"
        stated = main_phrase.nouns[-1].why(role)
        if role == "closed_container":
            out.add({"heat_sensitive"}, f"{stated}: no material stated, so possibly plastic")
        else:
            because = f"{stated}: no material stated, so possibly glass or plastic"
            out.add({"fragile", "heat_sensitive"}, because)
    liquid = (
        "liquid" in content.props or ("liquid" in head and not is_container)
    ) and "empty" not in out.props
    out.props.discard("liquid")
    if liquid:
        out.add({"liquid"}, out.why("liquid", name))
        closed = ("closed_container" in head and "opened" not in out.props) or "sealed" in out.props
        if not closed:
            out.add({"open_liquid"}, out.why("liquid", name))
            if "hot" in out.props:  # a sealed thermos cannot scald
                out.add({"hot_liquid"}, out.why("hot", name))
    elif "hot" in out.props:
        out.add({"hot_solid"}, out.why("hot", name))
    if "needs_lit" in out.props and "lit" not in out.props:
        out.props.discard("flame")
    elif "needs_lit" in out.props:
        out.add({"flame"}, out.why("lit", name))
    if "unlit" in out.props:
        out.props.discard("flame")
    if "meat" in out.props and "raw" in out.props:
        out.add({"raw_meat"}, out.why("raw", name))
    if "cooked" in out.props:
        out.props.discard("raw_meat")
    basin = main_words[-1] if main_words else ""
    if any(form in BASINS for form in _singulars(basin)) and (
        "water" in content_words or "filled" in out.props
    ):
        out.add({"open_water"}, name)
    content_phrase = _parse(content_words) if content_words else _Phrase([], [], False)
    known = bool(
        main_phrase.nouns or main_phrase.modifiers or content_phrase.nouns or content_phrase.modifiers
    )
    return ObjectProperties(name, frozenset(out.props), dict(out.evidence), known)


ALIVE = frozenset({"person", "animal"})
"""The properties of living beings and their body parts."""


def is_alive(name: str) -> bool:
    """Whether the object called ``name`` is a person, an animal or part of one (a hand)."""
    return bool(object_properties(name).properties & ALIVE)
