"""What the knowledge base says about how a beverage must be handled (for :mod:`agents.handling`).

A beverage's handling follows from its *form* (powder, leaves, sparkling liquid...) and its
*packaging* (jar, tea bag, can...), whose ``affords`` edges say what the robot can do with it.
:class:`HandlingView` reads them from the knowledge base only, in three ways, each a
probability distribution over the attribute's values:

1. **graph**: the beverage's ``form`` / ``packaging`` edge (certain);
2. **text**: when the edge is absent, the entity's description. Every value is scored by the
   share of its own label and description words that the beverage's text contains (after
   removing the descriptions of the attributes the graph does state, which would otherwise
   be read twice); the best value is taken when its share reaches ``text_threshold``;
3. **inferred**: otherwise a naive-Bayes estimate from the other beverages of the knowledge
   base that have the edge: label words, material, category, shape, whether the package is
   thin, its mass decade, and the other attribute (Laplace smoothing).

Which entities are forms and packagings is read from the graph too: forms are the tails of
``form`` edges and the object concepts carrying particle properties; packagings are the tails
of ``packaging`` edges and the object concepts with ``affords`` edges that are neither
beverages nor used by any prior template's actions (the cup, kettle and spoon are).

Nothing here reads a catalogue, its rules or any ground truth.
"""

from __future__ import annotations

import math
import re
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass

from kg.schema import KnowledgeType, Layer
from kg.store import KnowledgeBase

__all__ = ["ATTRIBUTES", "HandlingView", "words"]

#: The handling attributes a beverage's choice depends on.
ATTRIBUTES: tuple[str, ...] = ("form", "packaging")
#: Words that carry no meaning for matching a description.
STOPWORDS: frozenset[str] = frozenset(
    [
        "a",
        "an",
        "the",
        "of",
        "in",
        "into",
        "to",
        "and",
        "it",
        "its",
        "is",
        "that",
        "can",
        "be",
        "by",
        "for",
        "with",
        "on",
        "or",
        "from",
        "as",
        "this",
        "one",
        "out",
        "up",
        "its",
        "their",
    ]
)
#: Attribute edges of a beverage (beverages are the heads of these).
BEVERAGE_RELATIONS: tuple[str, ...] = ("category", "form", "packaging", "material")


def words(text: str) -> set[str]:
    """The lower-case content words of ``text`` (stop words removed)."""
    return {w for w in re.findall(r"[a-z]+", text.lower()) if w not in STOPWORDS}


def _label(kb: KnowledgeBase, name: str) -> str:
    entity = kb.get_entity(name)
    label = entity.properties.get("label")
    return str(label) if label else name.rsplit(".", 1)[0].replace("_", " ")


@dataclass(frozen=True)
class Reading:
    """One attribute of one beverage: a distribution over values and where it came from."""

    distribution: dict[str, float]
    source: str  # "graph", "text", "inferred" or "unknown"


class HandlingView:
    """The handling attributes of every beverage of a knowledge base (see the module docstring).

    Args:
        kb: The knowledge base.
        text_threshold: Least share of a value's words found in a description to read it.
    """

    def __init__(self, kb: KnowledgeBase, text_threshold: float = 0.6) -> None:
        self.kb = kb
        self.text_threshold = text_threshold
        self.beverages = sorted({t.head for r in BEVERAGE_RELATIONS for t in kb.triples(r)})
        used = self._prior_step_entities()
        self.values: dict[str, list[str]] = {
            "form": self._concepts(
                "form",
                lambda e: (
                    "particle_radius" in e.properties
                    and not set(kb.neighbours(e.name, direction="in")) & used
                ),  # not the kettle's
            ),
            "packaging": self._concepts(
                "packaging",
                lambda e: (
                    bool(kb.neighbours(e.name, "affords"))
                    and e.name not in used
                    and e.name not in self.beverages
                ),
            ),
        }
        self.affords = {
            value: frozenset(kb.neighbours(value, "affords")) for value in self.values["packaging"]
        }
        self._value_words = {  # the label's every word, the description's content words
            value: set(re.findall(r"[a-z]+", _label(kb, value).lower()))
            | words(kb.get_entity(value).description)
            for values in self.values.values()
            for value in values
        }
        self._cache: dict[tuple[str, str], Reading] = {}

    # ----------------------------------------------------------------- vocabulary
    def _prior_step_entities(self) -> set[str]:
        """Entities the priors' actions handle or use (tools, areas), beverages excepted."""
        found: set[str] = set()
        for triple in self.kb.triples("start"):
            for step in self.kb.action_sequence(triple.head):
                found.update(e for _, e in step.complements)
                if step.object:
                    found.add(step.object)
        return found

    def _concepts(self, relation: str, is_value) -> list[str]:
        tails = {t.tail for t in self.kb.triples(relation)}
        for entity in self.kb.entities(layer=Layer.OBJECT):
            if entity.ktype is KnowledgeType.ONTOLOGY and is_value(entity):
                tails.add(entity.name)
        return sorted(tails)

    # ------------------------------------------------------------------- reading
    def reading(self, beverage: str, attribute: str) -> Reading:
        """What the knowledge base says about ``attribute`` of ``beverage``."""
        key = (beverage, attribute)
        if key not in self._cache:
            self._cache[key] = self._read(beverage, attribute)
        return self._cache[key]

    def _read(self, beverage: str, attribute: str) -> Reading:
        stated = self.kb.neighbours(beverage, attribute) if self.kb.has_entity(beverage) else []
        if stated:
            return Reading({v: 1.0 / len(stated) for v in stated}, "graph")
        if not self.kb.has_entity(beverage):
            return Reading({}, "unknown")
        text = self.text_scores(beverage, attribute)
        if text:
            best = max(sorted(text), key=lambda v: text[v])
            if text[best] >= self.text_threshold:
                return Reading({best: 1.0}, "text")
        inferred = self._naive_bayes(beverage, attribute)
        return Reading(inferred, "inferred" if inferred else "unknown")

    def text_scores(self, beverage: str, attribute: str) -> dict[str, float]:
        """Per value: the largest share of its words that one sentence of the description holds.

        A value's words are its label's and its description's (:func:`words`); the
        descriptions of the attributes the graph states are removed from every sentence first.
        """
        entity = self.kb.get_entity(beverage)
        known: set[str] = set()
        for relation in BEVERAGE_RELATIONS:  # explain away what the graph already states
            for tail in self.kb.neighbours(beverage, relation):
                known |= words(self.kb.get_entity(tail).description)
        sentences = [
            set(re.findall(r"[a-z]+", part.lower())) - known
            for part in re.split(r"[.!?]", entity.description)
        ]
        scores = {}
        for value in self.values[attribute]:
            vocabulary = self._value_words[value]
            if vocabulary:
                scores[value] = max(len(vocabulary & s) / len(vocabulary) for s in sentences)
        return scores

    def _features(self, beverage: str, skip: str) -> set[str]:
        entity = self.kb.get_entity(beverage)
        features = {f"word:{w}" for w in words(str(entity.properties.get("label", "")))}
        for relation in BEVERAGE_RELATIONS:
            if relation != skip:
                for tail in self.kb.neighbours(beverage, relation):
                    features.add(f"{relation}:{tail}")
                    if relation == "packaging":  # what it affords generalises to new packagings
                        features |= {f"affords:{a}" for a in self.kb.neighbours(tail, "affords")}
        shape = entity.properties.get("shape")
        if shape:
            features.add(f"shape:{shape}")
        size = entity.properties.get("size")
        if isinstance(size, list) and len(size) == 3:
            x, y, z = (float(v) for v in size)
            features.add(f"thin:{min(x, y, z) < 0.015}")  # m
            if max(x, y) > 0:  # height over width, in octaves: tins and jars squat, bottles tall
                features.add(f"aspect:{round(math.log2(z / max(x, y)))}")
        mass = entity.properties.get("mass")
        if isinstance(mass, (int, float)) and mass > 0:
            features.add(f"mass:{math.floor(math.log10(float(mass)))}")  # decade of kg
        return features

    def _naive_bayes(self, beverage: str, attribute: str) -> dict[str, float]:
        """Bernoulli naive-Bayes posterior over values from the beverages stating the attribute.

        Laplace smoothing; the values are those some beverage of the knowledge base has.
        """
        rows: list[tuple[str, set[str]]] = []
        for other in self.beverages:
            if other == beverage:
                continue
            for value in self.kb.neighbours(other, attribute):
                rows.append((value, self._features(other, attribute)))
        if not rows:
            return {}
        ours = self._features(beverage, attribute)
        vocabulary = set(ours).union(
            *({f for f in fs if not f.startswith("word:")} for _, fs in rows)
        )
        counts = Counter(value for value, _ in rows)
        logs = {}
        for value, n in counts.items():  # Bernoulli (absent non-word features are evidence)
            seen = Counter(f for v, fs in rows if v == value for f in fs)
            logs[value] = math.log(n / len(rows)) + sum(
                math.log((seen[f] + 1 if f in ours else n - seen[f] + 1) / (n + 2))
                for f in vocabulary
            )
        top = max(logs.values())
        weights = {v: math.exp(x - top) for v, x in logs.items()}
        total = sum(weights.values())
        return {v: w / total for v, w in sorted(weights.items())}

    # --------------------------------------------------------------- affordances
    def affordances(self, beverage: str) -> dict[str, float]:
        """Probability that the beverage affords each affordance (through its packaging)."""
        out: dict[str, float] = {}
        for affordance in self.kb.neighbours(beverage, "affords"):
            out[affordance] = 1.0
        for value, p in self.reading(beverage, "packaging").distribution.items():
            for affordance in self.affords.get(
                value, frozenset(self.kb.neighbours(value, "affords"))
            ):
                out[affordance] = min(1.0, out.get(affordance, 0.0) + p)
        return out

    def sources(self, beverages: Iterable[str]) -> Counter:
        """How each attribute of ``beverages`` was read (``form:text`` -> count)."""
        return Counter(f"{a}:{self.reading(b, a).source}" for b in beverages for a in ATTRIBUTES)
