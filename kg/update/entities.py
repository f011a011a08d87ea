"""Names in a text -> the knowledge base's entities (objects ``.o``, places ``.l``, agents ``.i``).

:class:`EntityIndex` reads the static entities of a knowledge base once and resolves a mention
(``the instant coffee granules``, ``a teaspoon``, ``the jar``) to an entity:

1. the mention's content words are lemmatised (``granules`` -> ``granule``) and compared with
   each entity's names: its name (``hot_water`` -> ``hot water``) and its ``label`` property;
   a full match scores highest, then a match of the head noun (the last word) with most shared
   words;
2. a mention of an entity's attribute (its ``packaging``, ``form``, ``category``, ``material``,
   ``typeof`` or ``hypernym`` neighbour: ``the jar`` of a coffee packed in a jar) resolves to
   the entity when that entity is in focus (the task's objects);
3. WordNet: a head noun none of the names has is replaced by its synonyms, then its
   hypernyms (``teaspoon`` -> ``spoon``).

Ties go to entities in focus, then to entities some stored template uses (an object of an
action), then to the shorter name. Nothing found gives ``None``; the caller names the new
entity (:func:`new_name`).
"""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from kg.schema import COMPLEMENT_RELATIONS, KnowledgeType, Layer, parse_name
from kg.store.base import KnowledgeBase
from kg.update.lexicon import Lexicon

#: Relations whose tail names an attribute an entity may be called by (``the jar``).
ATTRIBUTE_RELATIONS: tuple[str, ...] = (
    "packaging",
    "form",
    "category",
    "material",
    "typeof",
    "hypernym",
)
_STATIC = (Layer.OBJECT, Layer.SCENE, Layer.AGENT)


@dataclass(frozen=True)
class Match:
    """A resolved mention: the entity, its score and how it matched."""

    entity: str
    score: float
    how: str


class EntityIndex:
    """The static entities of a knowledge base, indexed by their names' words.

    Args:
        kb: The knowledge base (read once, here).
        lexicon: Word lists, lemmas and WordNet.
    """

    def __init__(self, kb: KnowledgeBase, lexicon: Lexicon) -> None:
        self.lex = lexicon
        self.names: dict[str, list[tuple[str, ...]]] = {}
        self.layers: dict[str, Layer] = {}
        for entity in kb.entities():
            if entity.layer not in _STATIC or entity.ktype is KnowledgeType.INSTANCE:
                continue
            stem = parse_name(entity.name).stem  # coffee_a: "a" is an identifier, not an article
            forms = {tuple(self.lex.noun_lemma(w) for w in stem.lower().split("_") if w)}
            label = entity.properties.get("label")
            if isinstance(label, str) and label:
                forms.add(self.words(label))
            self.names[entity.name] = [f for f in forms if f]
            self.layers[entity.name] = entity.layer
        self.attributes: dict[str, set[str]] = {}
        self.used: Counter[str] = Counter()
        for triple in kb.triples():
            if triple.relation in ATTRIBUTE_RELATIONS and triple.head in self.names:
                self.attributes.setdefault(triple.head, set()).add(triple.tail)
            elif triple.relation in ("object", *COMPLEMENT_RELATIONS) and triple.tail in self.names:
                self.used[triple.tail] += 1
        self.by_head: dict[str, set[str]] = {}
        for name, forms in self.names.items():
            for form in forms:
                self.by_head.setdefault(form[-1], set()).add(name)

    def words(self, text: str) -> tuple[str, ...]:
        """Lemmatised content words of a name or mention (articles and numbers dropped)."""
        lex = self.lex
        out = []
        for word in re.findall(r"[a-z0-9]+", text.lower()):
            if word in lex.determiners or word in ("of", "a", "an"):
                continue  # digits stay: "material area 1" is not "material area 2"
            out.append(lex.noun_lemma(word))
        return tuple(out)

    def resolve(
        self, mention: str, focus: Sequence[str] = (), layers: Iterable[Layer] | None = None
    ) -> Match | None:
        """The entity a mention names, or ``None``.

        Args:
            mention: The words of a noun phrase (``instant coffee granules``).
            focus: Entities the text is about (the task's objects): preferred on ties and the
                only ones reachable through an attribute (``the jar``).
            layers: Only entities of these layers (all static layers when ``None``).
        """
        words = self.words(mention)
        words = tuple(w for w in words if w not in self.lex.states) or words
        if not words:
            return None
        allowed = set(layers) if layers is not None else set(_STATIC)
        in_focus = [n for n in focus if n in self.names and self.layers[n] in allowed]
        if in_focus:  # the text's topic first: "the ground coffee" of a coffee-bag how-to
            found = self._by_names(words, allowed, in_focus, only=in_focus)
            found = found or self._by_words(words, allowed, in_focus, only=in_focus)
            if found is not None:
                return found
        found = self._by_names(words, allowed, focus)
        if found is None:
            found = self._by_words(words, allowed, focus)
        if found is None and self.lex.wordnet is not None:
            found = self._by_wordnet(words, allowed, focus)
        if found is None:
            found = self._by_compound(words, allowed, focus)
        if found is not None and found.entity not in focus and not self.used[found.entity]:
            # "the jar", "the drink": a concept no template uses, said of the entity in focus
            for name in focus:
                if found.entity in self.kinds(name):
                    return Match(name, found.score, f"{found.how}, {found.entity} of {name}")
        return found

    def _score(self, words: tuple[str, ...], form: tuple[str, ...]) -> float:
        if words == form:
            return 3.0
        if words[-1] != form[-1]:
            return 0.0
        shared = len(set(words) & set(form))
        return 1.0 + shared / max(len(set(words) | set(form)), 1)

    def _best(self, scored: list[tuple[float, str]], focus: Sequence[str], how: str):
        if not scored:
            return None
        top = max(score for score, _ in scored)
        tied = [name for score, name in scored if score == top]
        tied.sort(key=lambda n: (n not in focus, -self.used[n], len(n), n))
        return Match(tied[0], top, how)

    def _by_names(self, words, allowed, focus, only=None) -> Match | None:
        scored = []
        for name in only if only is not None else self.by_head.get(words[-1], ()):
            if self.layers[name] not in allowed:
                continue
            best = max(self._score(words, form) for form in self.names[name])
            if best > 0:
                scored.append((best, name))
        return self._best(scored, focus, "name")

    def _by_words(self, words, allowed, focus, only=None) -> Match | None:
        """Entities one of whose names holds every word of the mention (``matcha``)."""
        wanted = set(words)
        scored = []
        for name in only if only is not None else self.names:
            forms = self.names[name]
            if self.layers[name] in allowed and any(wanted <= set(f) for f in forms):
                best = max(len(wanted) / len(set(f)) for f in forms if wanted <= set(f))
                scored.append((0.5 + best / 2, name))
        return self._best(scored, focus, "words")

    def _by_wordnet(self, words, allowed, focus) -> Match | None:
        wordnet = self.lex.wordnet
        head = words[-1]
        for how, alternatives in (
            ("synonym", wordnet.synonyms(head, "n", senses=3)),
            ("hypernym", sorted(wordnet.hypernym_lemmas(head, "n", 2, 3))),
        ):
            for alternative in alternatives:
                replaced = (*words[:-1], *self.words(alternative))
                if not replaced or replaced[-1] == head:
                    continue
                found = self._by_names(replaced, allowed, focus)
                if found is not None:
                    return Match(found.entity, found.score / 2, f"{how} {alternative}")
        return None

    def _by_compound(self, words, allowed, focus) -> Match | None:
        """A closed compound read as two nouns (``teabag`` -> ``tea bag``, ``teacup``)."""
        head = words[-1]
        for cut in range(len(head) - 3, 2, -1):
            left, right = head[:cut], head[cut:]
            if self.lex.can_noun(left) and right in self.by_head:
                found = self._by_names((*words[:-1], left, right), allowed, focus)
                if found is not None:
                    return Match(found.entity, found.score / 2, f"compound {left} {right}")
        return None

    def kinds(self, name: str, depth: int = 2) -> set[str]:
        """The entity's attributes and theirs, ``depth`` levels (``soda_a`` -> soda, beverage)."""
        out: set[str] = set()
        frontier = {name}
        for _ in range(depth):
            frontier = {a for n in frontier for a in self.attributes.get(n, ())} - out
            out |= frontier
        return out


def new_name(index: EntityIndex, mention: str, layer: Layer = Layer.OBJECT) -> str:
    """A name for an entity the knowledge base lacks (``paper towels`` -> ``paper_towel.o``)."""
    words = index.words(mention) or tuple(re.findall(r"[a-z0-9]+", mention.lower()))
    suffix = {Layer.OBJECT: "o", Layer.SCENE: "l", Layer.AGENT: "i"}[layer]
    return f"{'_'.join(words) or 'thing'}.{suffix}"
