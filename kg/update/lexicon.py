"""The word lists of the rules extractor and the lemmatiser and WordNet behind them.

:class:`Lexicon` reads ``data/lexicon.toml`` (closed-class words, prepositions and the
relations they may express, the verb table) and answers the word-level questions the parser
(:mod:`kg.update.text`) and the grounding (:mod:`kg.update.ground`) ask: can this word be a
verb, a noun, a measure; what is its lemma. Lemmas come from ``lemminflect`` (its dictionary
ships in the wheel), parts of speech from lemminflect and WordNet (Debian's ``wordnet-base``,
:mod:`kg.update.wordnet`); without WordNet the lexicon still works, with fewer synonyms.
"""

from __future__ import annotations

import functools
import re
import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path

from kg.errors import DataFormatError
from kg.update.wordnet import WordNet, default_wordnet

_NUMBER = re.compile(r"^(\d+([.,/]\d+)?|\d+/\d+|½|¼|¾)$")
NUMBER_WORDS = frozenset(
    "one two three four five six seven eight nine ten eleven twelve half dozen".split()  # noqa: SIM905
)
#: WordNet hypernyms that make a noun a measure of amount ("a spoonful of").
MEASURE_HYPERNYMS = frozenset(
    {"measure", "quantity", "containerful", "amount", "unit of measurement", "indefinite quantity"}
)


_ADJECTIVE_SUFFIXES = ("able", "ible", "ous", "less", "ful", "ive", "ish")


def _lemmas(word: str) -> Mapping[str, tuple[str, ...]]:
    from lemminflect import getAllLemmas

    return getAllLemmas(word)


class Lexicon:
    """Word classes, prepositions, the verb table and lemmas.

    Args:
        path: A lexicon TOML in the layout of the packaged one (``None``: packaged).
        wordnet: A WordNet reader; the default installation when omitted, none if it is
            missing (``False`` turns WordNet off).

    Raises:
        DataFormatError: If the file is not valid TOML or lacks a section.
    """

    def __init__(self, path: str | Path | None = None, wordnet: WordNet | bool | None = None):
        if path is None:
            text = resources.files("kg.update").joinpath("data/lexicon.toml").read_text()
            where = "kg/update/data/lexicon.toml"
        else:
            where = str(path)
            text = Path(path).read_text(encoding="utf-8")
        try:
            data = tomllib.loads(text)
            words = data["words"]
            self.determiners = frozenset(words["determiners"])
            self.pronouns = frozenset(words["pronouns"])
            self.subject_pronouns = frozenset(words["subject_pronouns"])
            self.conjunctions = frozenset(words["conjunctions"])
            self.subordinators = frozenset(words["subordinators"])
            self.preverbs = frozenset(words["preverbs"])
            self.auxiliaries = frozenset(words["auxiliaries"])
            self.negations = frozenset(words["negations"])
            self.particles = frozenset(words["particles"])
            self.measures = frozenset(words["measures"])
            self.states = frozenset(words["states"])
            self.time_units = frozenset(words["time_units"])
            self.reciprocals = frozenset(words["reciprocals"])
            self.prepositions: dict[str, tuple[str, ...]] = {
                k: tuple(v) for k, v in data["prepositions"].items()
            }
            self.destinations = frozenset(data["destinations"]["prepositions"])
            self.verbs: dict[str, tuple[str, ...]] = {k: tuple(v) for k, v in data["verbs"].items()}
            self.light_verbs = frozenset(data["light_verbs"]["verbs"])
        except (tomllib.TOMLDecodeError, KeyError, TypeError) as error:
            raise DataFormatError(where, f"not a lexicon: {error}") from None
        self.wordnet = default_wordnet() if wordnet is None or wordnet is True else wordnet or None
        self.multiword_prepositions = sorted(
            (tuple(p.split()) for p in self.prepositions if " " in p), key=len, reverse=True
        )
        self.closed = (
            self.determiners
            | self.pronouns
            | self.subject_pronouns
            | self.conjunctions
            | self.subordinators
            | self.auxiliaries
            | {p for p in self.prepositions if " " not in p}
            | {"to", "not", "n't", "of"}
        )

    # ------------------------------------------------------------ word classes
    @staticmethod
    def is_punct(word: str) -> bool:
        """Whether the token is punctuation."""
        return not any(ch.isalnum() for ch in word)

    @staticmethod
    def is_number(word: str) -> bool:
        """Whether the token is a number (``2``, ``1/4``, ``two``)."""
        return bool(_NUMBER.match(word)) or word in NUMBER_WORDS

    @functools.lru_cache(maxsize=65536)  # noqa: B019 - lexicons are few and long-lived
    def can_verb(self, word: str) -> bool:
        """Whether the word may be a verb (an open-class one)."""
        if word in self.closed or self.is_punct(word) or self.is_number(word):
            return False
        if "VERB" in _lemmas(word):
            return True
        return bool(self.wordnet and self.wordnet.has(word, "v"))

    @functools.lru_cache(maxsize=65536)  # noqa: B019
    def can_noun(self, word: str) -> bool:
        """Whether the word may be a noun."""
        if word in self.closed or self.is_punct(word):
            return False
        lemmas = _lemmas(word)
        if "NOUN" in lemmas or "PROPN" in lemmas:
            return True
        if self.wordnet and self.wordnet.has(self.noun_lemma(word), "n"):
            return True
        # an unknown word (a brand, a rare noun) is taken as a noun, unless it looks adjectival
        return not lemmas and not word.endswith(_ADJECTIVE_SUFFIXES)

    @functools.lru_cache(maxsize=65536)  # noqa: B019
    def prefers_verb(self, word: str) -> bool:
        """Whether a word that may be a noun or a verb is more often a verb (WordNet counts)."""
        if not self.can_verb(word):
            return False
        if not self.can_noun(word):
            return True
        if self.wordnet is None:
            return False
        verb = self.wordnet.tagged_count(self.verb_lemma(word), "v")
        noun = self.wordnet.tagged_count(self.noun_lemma(word), "n")
        return verb > noun

    @functools.lru_cache(maxsize=65536)  # noqa: B019
    def is_adjective_only(self, word: str) -> bool:
        """Whether the word is an adjective or adverb and not a noun (``large``, ``gently``)."""
        if word in self.states:
            return True
        lemmas = _lemmas(word)
        if not lemmas and word.endswith(_ADJECTIVE_SUFFIXES):
            return True  # an unknown "resealable", "dishwasher-safe"
        if "NOUN" in lemmas:
            if self.wordnet is None:
                return False
            adjective = self.wordnet.tagged_count(word, "a")
            return adjective > 2 * self.wordnet.tagged_count(self.noun_lemma(word), "n")
        return "ADJ" in lemmas or "ADV" in lemmas

    @staticmethod
    def can_adjective(word: str) -> bool:
        """Whether the word may be an adjective (``clean``, ``dry``)."""
        return "ADJ" in _lemmas(word)

    @staticmethod
    def is_adverb(word: str) -> bool:
        """Whether the word looks like a manner adverb (``gently``, ``thoroughly``)."""
        return len(word) > 4 and word.endswith("ly") and "ADV" in _lemmas(word)

    @functools.lru_cache(maxsize=65536)  # noqa: B019
    def is_measure(self, word: str) -> bool:
        """Whether the noun measures an amount (``spoonful``, ``pinch``, ``cup`` of ...)."""
        if word in self.measures:
            return True
        if self.wordnet is None:
            return False
        lemma = self.noun_lemma(word)
        return bool(self.wordnet.hypernym_lemmas(lemma, "n", 1, 8) & MEASURE_HYPERNYMS)

    @functools.lru_cache(maxsize=65536)  # noqa: B019
    def is_physical(self, word: str) -> bool:
        """Whether a noun names a physical thing (WordNet; unknown words: yes).

        One of its first two senses must be under ``physical entity``; two senses scored
        higher than one on the development articles (``teacup`` is first a measure).
        """
        if self.wordnet is None:
            return True
        lemma = self.noun_lemma(word)
        synsets = self.wordnet.synsets(lemma, "n")
        if not synsets:
            return True
        return "physical entity" in self.wordnet.hypernym_lemmas(lemma, "n", 2, 20)

    # ------------------------------------------------------------------ lemmas
    @functools.lru_cache(maxsize=65536)  # noqa: B019
    def verb_lemma(self, word: str) -> str:
        """The verb lemma (``poured`` -> ``pour``); the word itself when it has none."""
        found = _lemmas(word).get("VERB")
        if not found:
            return word
        return word if word in found else found[0]  # "lay" is lay (not lie) in an instruction

    @functools.lru_cache(maxsize=65536)  # noqa: B019
    def noun_lemma(self, word: str) -> str:
        """The noun lemma (``leaves`` -> ``leaf``, ``granules`` -> ``granule``)."""
        found = _lemmas(word).get("NOUN")
        if not found:
            return word
        if len(found) > 1 and self.wordnet is not None:  # leaves: leave / leaf
            counted = [(self.wordnet.tagged_count(f, "n"), -i, f) for i, f in enumerate(found)]
            return max(counted)[2]
        return found[0]


@functools.cache
def default_lexicon() -> Lexicon:
    """The packaged lexicon with the default WordNet (one per process)."""
    return Lexicon()
