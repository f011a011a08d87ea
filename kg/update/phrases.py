"""Noun phrases of an instruction: where a phrase starts, where its entity starts, its end.

:class:`PhraseReader` holds a sentence's lower-case words and the lexicon, and reads noun
phrases by token position for the clause parser (:mod:`kg.update.text`): determiners,
numbers, measures (``a spoonful of coffee``: ``coffee``) and state words (``the hot water``:
``water``) come before the entity; a preposition, conjunction, adverb, particle, verb or
relative clause ends the phrase.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from kg.update.lexicon import Lexicon


@dataclass(frozen=True)
class Phrase:
    """A noun phrase.

    Attributes:
        first: Index of its first token (determiners included).
        start: Index of the entity's first token (after determiners, numbers, measures and
            state words: ``tea`` in ``1 tea bag``, ``coffee`` in ``a spoonful of coffee``).
        end: Index after its last token.
        words: The lower-case words from ``start`` to ``end``.
    """

    first: int
    start: int
    end: int
    words: tuple[str, ...]

    @property
    def text(self) -> str:
        """The entity words joined by spaces."""
        return " ".join(self.words)


class PhraseReader:
    """A sentence's words and the noun-phrase reading of :mod:`kg.update.text`'s parser."""

    def __init__(self, tokens: Sequence[str], lexicon: Lexicon) -> None:
        self.words = [t.lower() for t in tokens]
        self.lex = lexicon
        self.n = len(self.words)

    def word(self, i: int) -> str:
        """The word at ``i`` (empty outside the sentence)."""
        return self.words[i] if 0 <= i < self.n else ""

    def _after_parenthesis(self, j: int) -> int:
        depth = 0
        for k in range(j, self.n):
            depth += {"(": 1, ")": -1}.get(self.word(k), 0)
            if depth == 0:
                return k + 1
        return self.n

    def _starts_np(self, j: int) -> bool:
        w, lex = self.word(j), self.lex
        if not w or lex.is_punct(w):
            return w in ("(",) and False
        if w in lex.conjunctions or w in lex.subordinators or w in lex.auxiliaries:
            return w == "can"
        if w in lex.prepositions or w == "to" or w in lex.preverbs:
            return False
        return not lex.is_adverb(w)

    def _np(self, j: int, stop_at_article: bool = False) -> Phrase:
        lex = self.lex
        first = j
        if self.word(j) in lex.pronouns and self._alone(j):
            return Phrase(j, j, j + 1, (self.word(j),))
        k = j
        content = None  # index of the entity's first token
        nouns = 0
        while k < self.n:
            w = self.word(k)
            if w == "(":
                k = self._after_parenthesis(k)
                continue
            if w == "," and content is not None and self._adjectives(content, k):
                content, k = None, k + 1  # "a small, plain, paper bag"
                continue
            if lex.is_punct(w) and w not in ("-", "’s", "'s"):
                break
            if content is None and self.word(k + 1) == "-":
                k += 3  # "high - quality": a compound modifier
                continue
            if w in ("’s", "'s", "-"):
                k += 1
                continue
            if w == "of" and content is None:
                k += 1  # "one of the lines", "1/4 of the pot"
                continue
            if w == "of":
                if content is not None and all(
                    lex.is_measure(x) or lex.is_number(x) or x in lex.pronouns or lex.is_punct(x)
                    for x in self.words[content:k]
                ):
                    content, nouns = None, 0  # "a spoonful of coffee": coffee is the entity
                    k += 1
                    continue
                break
            if k > j and (w in lex.determiners and content is not None):
                break
            if stop_at_article and k > j and w in ("a", "an", "another"):
                break
            if w in lex.prepositions or w == "to" or w in lex.conjunctions:
                break
            if w in lex.subordinators or w in lex.negations or lex.is_adverb(w):
                break
            if w in lex.auxiliaries and not (
                w == "can" and self._noun_can(k, nouns or (content is None and k > first))
            ):
                break
            if content is not None and (w in lex.preverbs or w in lex.particles):
                break  # "the spoon again", "the tea bag out of the cup", "the spoon up"
            if content is not None and nouns and self._ends_np_as_verb(k):
                break
            if content is None:
                skip = (
                    w in lex.determiners
                    or lex.is_number(w)
                    or (w in lex.preverbs and self._more_np(k + 1))
                    or (w in lex.states and self._more_np(k + 1))
                    or (lex.is_adjective_only(w) and self._more_np(k + 1))
                )
                if not skip:
                    content = k
            if content is not None and lex.can_noun(w):
                nouns += 1
            k += 1
        if content is None:
            content = max(first, k - 1)
        end = max(k, content + 1)
        return Phrase(first, content, end, tuple(self.words[content:end]))

    def _noun_can(self, k: int, nouns: int) -> bool:
        """``the catch can``, ``the can of cola``: a noun, not the modal."""
        after_noun = nouns or self.word(k - 1) in self.lex.determiners
        return bool(after_noun) and not self._modal(k)

    def _modal(self, k: int) -> bool:
        """``can`` followed by a verb is a modal (``you can add``), else a noun."""
        after = self.word(k + 1)
        return self.lex.can_verb(after) and not self.lex.can_noun(after)

    def _adjectives(self, start: int, stop: int) -> bool:
        return all(self.lex.is_adjective_only(x) for x in self.words[start:stop])

    def _alone(self, j: int) -> bool:
        """A pronoun standing for a phrase (``it``, ``one`` at the end), not ``one black bag``."""
        if self.word(j) not in ("one", "ones"):
            return True
        after = self.word(j + 1)
        if after == "of":
            return False  # "one of the lines": the lines
        return not after or self.lex.is_punct(after) or after in self.lex.prepositions

    def _more_np(self, k: int) -> bool:
        w = self.word(k)
        return bool(w) and not self.lex.is_punct(w) and w not in self.lex.prepositions

    def _ends_np_as_verb(self, k: int) -> bool:
        """A verb-only word, or a gerund/participle after a noun, ends the phrase."""
        w, lex = self.word(k), self.lex
        if lex.can_verb(w) and not lex.can_noun(w):
            return True
        return w.endswith("ing") and lex.can_verb(w) and lex.verb_lemma(w) != w
