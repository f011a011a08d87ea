"""Lexical-semantic features of name pairs, from WordNet and English compound structure.

A knowledge-base name is an English noun phrase (``bottled_soy_sauce.o``). :class:`NameReader`
reads it the way a linguist would (:class:`Reading`):

* **Morphology.** Each word becomes its WordNet noun base form (``teas`` -> ``tea``,
  ``cubes`` -> ``cube``; :meth:`kg.wordnet.WordNet.morphy`).
* **Packaging participles.** A leading modifier that is the past participle of a verb whose
  noun is a container (``bottled``, ``canned``, ``boxed``, ``bagged``: WordNet's verb base,
  whose noun has ``container`` among its hypernyms) says how the content is packed, not what
  it is: ``bottled_soy_sauce`` reads as ``soy sauce``.
* **The head.** English compounds are right-headed: ``watermelon_juice`` is a juice,
  ``napkin_box`` a box. The *head phrases* are the name's suffixes (``soy sauce``, ``sauce``);
  the other contiguous parts are *modifiers*.
* **Meaning.** The WordNet synsets of the whole compound if WordNet lists it (``ice_cream``,
  ``icebox``), else of its head word; and their hypernyms up to :data:`DEPTH` levels.

:func:`lexical_features` turns the readings of queries and candidates into ``[Q, C]``
matrices in ``[0, 1]`` (:data:`LEXICAL_FEATURES`), which the knowledge aligner
(:mod:`kg.update.alignment.knowledge`) weighs.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from kg.update.alignment.scorers import normalise_name
from kg.wordnet import WordNet

#: Hypernym levels followed from a name's synsets.
DEPTH = 6
#: Senses of a word or compound used (WordNet orders them by frequency).
SENSES = 2
#: The features, in column order. ``same``: same phrase after morphology and packaging;
#: ``head``: the candidate is a head phrase of the query (its share of the query's words);
#: ``modifier``: the candidate is only a modifier of the query (the wrong half of a
#: compound); ``synonym``: they share a WordNet synset; ``hypernym``: the candidate is a
#: WordNet hypernym of the query (``1 / levels``); ``hyponym``: the other way round.
LEXICAL_FEATURES: tuple[str, ...] = ("same", "head", "modifier", "synonym", "hypernym", "hyponym")


@dataclass(frozen=True)
class Reading:
    """How :class:`NameReader` reads one name.

    Attributes:
        words: The normalised words (``bottled soy sauce`` -> three).
        core: Base forms, packaging participles dropped (``("soy", "sauce")``).
        packaged: Whether a packaging participle was dropped.
        synsets: Noun synset offsets of the whole compound, else of its head word.
        compound: Whether :attr:`synsets` are the whole compound's (WordNet lists it).
        ancestors: Hypernym offset -> fewest levels from :attr:`synsets` (1 ... DEPTH).
    """

    words: tuple[str, ...]
    core: tuple[str, ...]
    packaged: bool
    synsets: frozenset[int]
    compound: bool
    ancestors: dict[int, int]


class NameReader:
    """Reads names with WordNet (cached per name).

    Args:
        wordnet: The reader (:func:`kg.wordnet.load_wordnet`).
        senses: Senses of a compound or word used.
        depth: Hypernym levels followed.
    """

    def __init__(self, wordnet: WordNet, senses: int = SENSES, depth: int = DEPTH) -> None:
        self.wn, self.senses, self.depth = wordnet, senses, depth

    @functools.lru_cache(maxsize=65536)  # noqa: B019 - one reader per task family, bounded
    def base(self, word: str) -> str:
        """The noun base form WordNet gives first (the word itself when it knows none)."""
        found = self.wn.morphy(word, "n")
        return found[0] if found else word

    @functools.lru_cache(maxsize=65536)  # noqa: B019
    def is_packaging(self, word: str) -> bool:
        """Whether ``word`` is the participle of a verb "put into a container" (``bottled``)."""
        if not word.endswith("ed") or self.wn.has(word, "n"):
            return False
        for verb in self.wn.morphy(word, "v"):
            if self.wn.has(verb, "n") and "container" in self.wn.hypernym_lemmas(
                verb, "n", self.senses, 10
            ):
                return True
        return False

    def _offsets(self, lemma: str) -> list[int]:
        return [s.offset for s in self.wn.synsets(lemma, "n")[: self.senses]]

    @functools.lru_cache(maxsize=65536)  # noqa: B019
    def read(self, name: str) -> Reading:
        """The :class:`Reading` of a name (layer suffix and separators ignored)."""
        words = tuple(normalise_name(name).split()) or (name.lower(),)
        packaged = len(words) > 1 and self.is_packaging(words[0])
        kept = words[1:] if packaged else words
        core = tuple(self.base(w) for w in kept)
        whole = self.wn.morphy("_".join(kept), "n") if len(kept) > 1 else ()
        compound = bool(whole)
        offsets = self._offsets(whole[0]) if whole else self._offsets(core[-1])
        ancestors: dict[int, int] = {}
        frontier, level = list(offsets), 0
        while frontier and level < self.depth:
            level += 1
            following = []
            for offset in frontier:
                for parent in self.wn.synset(offset, "n").hypernyms:
                    if parent not in ancestors and parent not in offsets:
                        ancestors[parent] = level
                        following.append(parent)
            frontier = following
        return Reading(words, core, packaged, frozenset(offsets), compound, ancestors)


def _phrase_index(readings: Sequence[Reading]) -> dict[tuple[str, ...], list[int]]:
    index: dict[tuple[str, ...], list[int]] = {}
    for col, r in enumerate(readings):
        index.setdefault(r.core, []).append(col)
    return index


def lexical_features(
    reader: NameReader, queries: Sequence[str], candidates: Sequence[str]
) -> dict[str, np.ndarray]:
    """The :data:`LEXICAL_FEATURES` of every (query, candidate) pair, ``[Q, C]`` float64.

    Args:
        reader: Reads the names.
        queries: Query labels (the text of each name).
        candidates: Candidate labels.
    """
    q_read = [reader.read(q) for q in queries]
    c_read = [reader.read(c) for c in candidates]
    shape = (len(queries), len(candidates))
    out = {name: np.zeros(shape) for name in LEXICAL_FEATURES}
    phrases = _phrase_index(c_read)
    by_synset: dict[int, list[int]] = {}
    for col, r in enumerate(c_read):
        if r.compound or len(r.core) == 1:  # a candidate means what it says as a whole
            for offset in r.synsets:
                by_synset.setdefault(offset, []).append(col)
    below: dict[int, list[tuple[int, int]]] = {}  # synset -> (candidate, levels under it)
    for col, r in enumerate(c_read):
        for offset, level in r.ancestors.items():
            below.setdefault(offset, []).append((col, level))
    for row, r in enumerate(q_read):
        n = len(r.core)
        for col in phrases.get(r.core, ()):
            out["same"][row, col] = 1.0
        for start in range(1, n):  # proper suffixes: the head phrases
            for col in phrases.get(r.core[start:], ()):
                out["head"][row, col] = max(out["head"][row, col], (n - start) / n)
        for start in range(n - 1):  # contiguous parts that stop before the head
            for end in range(start + 1, n):
                for col in phrases.get(r.core[start:end], ()):
                    out["modifier"][row, col] = 1.0
        if r.compound or n == 1:
            for offset in r.synsets:
                for col in by_synset.get(offset, ()):
                    out["synonym"][row, col] = 1.0
                for col, level in below.get(offset, ()):
                    out["hyponym"][row, col] = max(out["hyponym"][row, col], 1.0 / level)
        for offset, level in r.ancestors.items():
            for col in by_synset.get(offset, ()):
                out["hypernym"][row, col] = max(out["hypernym"][row, col], 1.0 / level)
    return out
