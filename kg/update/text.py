"""Clauses of an instruction: its actions, what each acts on and where it puts it.

A small deterministic parser for imperative how-to sentences (no tagger, no model): an action
starts a clause (the sentence's first verb, or a verb after ``and`` / ``then`` / a comma / a
subordinator / an infinitive ``to``), its object is the noun phrase after it (several when
coordinated with ``and``), and each following prepositional phrase is a complement. Word
classes come from :class:`~kg.update.lexicon.Lexicon`. Every position is a token index of the
sentence, so a clause can be scored against annotations by token position.

Example:
    >>> clauses = parse(tokenize("Place 1 tea bag in your teacup."))  # doctest: +SKIP
    >>> [(c.lemma, c.objects[0].text, c.complements[0][0]) for c in clauses]  # doctest: +SKIP
    [('place', 'tea bag', 'in')]
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

from kg.update.lexicon import Lexicon, default_lexicon
from kg.update.phrases import Phrase, PhraseReader

_TOKEN = re.compile(r"\d+(?:[.,/]\d+)*|\w+(?:[-'’]\w+)*(?:n't)?|'s|’s|[^\w\s]")
_SENTENCE_END = frozenset(".!?;")


def tokenize(text: str) -> list[str]:
    """Split text into words and punctuation (``don't`` stays one token)."""
    return _TOKEN.findall(text)


def sentences(text: str) -> list[list[str]]:
    """Split text into sentences of tokens (at ``.``, ``!``, ``?`` and ``;``)."""
    out: list[list[str]] = [[]]
    for token in tokenize(text):
        out[-1].append(token)
        if token in _SENTENCE_END:
            out.append([])
    return [s for s in out if any(not Lexicon.is_punct(t) for t in s)]


@dataclass(frozen=True)
class Clause:
    """One action of a sentence.

    Attributes:
        verb: Index of the action's token.
        lemma: The action's lemma, with its particle if the lexicon knows the phrasal verb
            (``pick up``); for a light verb the action noun's (``give it a swirl``: ``swirl``).
        objects: The noun phrases it acts on.
        complements: ``(preposition, phrase)`` pairs, in order.
        end: Index after the clause's last token.
        back: Whether the text says the object goes back (``put it back``).
        negated: Whether the clause is negated (``do not stir``).
    """

    verb: int
    lemma: str
    objects: tuple[Phrase, ...]
    complements: tuple[tuple[str, Phrase], ...]
    end: int
    back: bool = False
    negated: bool = False


class _Parser(PhraseReader):
    # ------------------------------------------------------------- clauses
    def clauses(self) -> list[Clause]:
        out: list[Clause] = []
        i, start, negated, subordinate, infinitive = 0, True, False, False, False
        described = False  # "where you found it": a subordinate clause with its own subject
        while i < self.n:
            w = self.word(i)
            if start:
                if self._skippable_before_verb(w):
                    negated = negated or w in self.lex.negations
                    subordinate = subordinate or w in self.lex.subordinators
                    described = described or (subordinate and w in self.lex.subject_pronouns)
                    i += 1
                    continue
                first = not out and i == self._first_word()
                if (
                    self._is_verb_here(i, sentence_start=first or infinitive)
                    and self._base_or_gerund(i)
                    and (not subordinate or self._verb_with_object(i))
                    and not described
                ):
                    clause, i = self._clause(i, negated)
                    out.append(clause)
                    start, negated, subordinate, infinitive = False, False, False, False
                    described = False
                    continue
                start = False
            if self._opens_clause(i):
                start, negated, described = True, False, False
                subordinate, infinitive = w in self.lex.subordinators, w == "to"
            i += 1
        return out

    def _base_or_gerund(self, i: int) -> bool:
        """Imperatives are base forms; ``if needed`` / ``as desired`` hold no action."""
        w = self.word(i)
        return not (w.endswith("ed") and self.lex.verb_lemma(w) != w)

    def _first_word(self) -> int:
        i = 0
        while i < self.n and self._skippable_before_verb(self.word(i)):
            i += 1
        return i

    def _skippable_before_verb(self, w: str) -> bool:
        lex = self.lex
        return (
            w in lex.preverbs
            or w in lex.subject_pronouns
            or w in lex.auxiliaries
            or w in lex.negations
            or w in lex.subordinators
            or w in lex.conjunctions
            or w == "to"
            or lex.is_punct(w)
            or lex.is_adverb(w)
        )

    def _opens_clause(self, i: int) -> bool:
        w = self.word(i)
        lex = self.lex
        if w in lex.conjunctions or w in (",", ";", ":", "(", "-", "–") or w in lex.subordinators:
            return True
        return w == "to" and self._verb_with_object(i + 1)

    def _verb_with_object(self, i: int) -> bool:
        """A verb at ``i`` followed by something it acts on (``to spread the litter``)."""
        w, after = self.word(i), self.word(i + 1)
        if not self.lex.can_verb(w) or w in self.lex.determiners:
            return False
        return self._starts_np(i + 1) or after in self.lex.particles

    def _is_verb_here(self, i: int, sentence_start: bool) -> bool:
        w, lex = self.word(i), self.lex
        if not lex.can_verb(w):
            return False
        after = self.word(i + 1)
        gerund = w.endswith("ing") and lex.verb_lemma(w) != w
        if not sentence_start and (lex.can_adjective(w) or gerund) and self._noun_then_end(i + 1):
            return False  # "or clean towel", "or cleaning brush": a modifier of a noun
        if sentence_start or not lex.can_noun(w):
            return True
        if after in lex.determiners or after in lex.pronouns or lex.is_number(after):
            return True
        if after in lex.particles and after not in lex.prepositions:
            return True
        return lex.prefers_verb(w)

    def _clause(self, i: int, negated: bool) -> tuple[Clause, int]:
        lex = self.lex
        lemma = lex.verb_lemma(self.word(i))
        j = i + 1
        back = False
        particle = self._particle(lemma, j)
        if particle:
            back = particle == "back"
            lemma = f"{lemma} {particle}" if f"{lemma} {particle}" in lex.verbs else lemma
            j += 1
        objects: list[Phrase] = []
        if lemma in lex.light_verbs:
            light = self._light(j)
            if light is not None:
                lemma, objects, j = light
                return self._complements(i, lemma, objects, j, back, negated)
        if self._starts_np(j):
            phrase = self._np(j)
            objects.append(phrase)
            j = phrase.end
            while self.word(j) in ("and", "or", ","):
                k = j + 2 if self.word(j) == "," and self.word(j + 1) in ("and", "or") else j + 1
                if not self._starts_np(k) or self._is_verb_here(k, sentence_start=False):
                    break
                phrase = self._np(k)
                objects.append(phrase)
                j = phrase.end
        return self._complements(i, lemma, objects, j, back, negated)

    def _noun_then_end(self, k: int) -> bool:
        w, after, lex = self.word(k), self.word(k + 1), self.lex
        if not w or w in lex.determiners or w in lex.pronouns or not lex.can_noun(w):
            return False
        return not after or lex.is_punct(after) or after in lex.prepositions

    def _particle(self, lemma: str, j: int) -> str | None:
        w, lex = self.word(j), self.lex
        if w not in lex.particles:
            return None
        if f"{lemma} {w}" in lex.verbs and self._phrasal(lemma, j):
            return w
        if w in ("in", "on", "over"):  # prepositions unless the lexicon knows the phrasal verb
            return None
        return w

    def _phrasal(self, lemma: str, j: int) -> bool:
        """``mix in the oils`` is phrasal, ``mix in another pot`` is not."""
        w, after = self.word(j), self.word(j + 1)
        if w not in ("in", "on", "over"):
            return True
        return after not in self.lex.determiners and after not in self.lex.pronouns

    def _light(self, j: int) -> tuple[str, list[Phrase], int] | None:
        """``give it a swirl``, ``give the cup a good stir``, ``take a scoop of the powder``."""
        if not self._starts_np(j):
            return None
        if self.word(j) in ("a", "an", "another"):  # "take a scoop of X": X is the object
            k = j + 1
            while self.word(k) in self.lex.states:
                k += 1
            noun = self.word(k)
            if self.lex.can_verb(noun) and self.word(k + 1) == "of" and self._starts_np(k + 2):
                obj = self._np(k + 2)
                return self.lex.verb_lemma(noun), [obj], obj.end
        obj = self._np(j, stop_at_article=True)
        k = obj.end
        if self.word(k) not in ("a", "an", "another"):
            return None
        k += 1
        while self.word(k) in self.lex.states or self.word(k) in ("few", "couple", "of"):
            k += 1
        noun = self.word(k)
        if not self.lex.can_verb(noun):
            return None
        return self.lex.verb_lemma(noun), [obj], k + 1

    def _complements(
        self, i: int, lemma: str, objects: list[Phrase], j: int, back: bool, negated: bool
    ) -> tuple[Clause, int]:
        lex = self.lex
        complements: list[tuple[str, Phrase]] = []
        while j < self.n:
            w = self.word(j)
            if w == "to" and self._infinitive(j + 1):
                break  # "to spread the litter" starts a clause; "to sit" ends this one
            if w == "(":
                j = self._after_parenthesis(j)
                continue
            prep, width = self._preposition(j)
            if w == "back":
                back = True
            if prep == "of" and not objects and not complements and self._starts_np(j + 1):
                phrase = self._np(j + 1)  # "dispose of it": a prepositional verb's object
                objects.append(phrase)
                j = phrase.end
                continue
            if prep is not None:
                if self._starts_np(j + width):
                    phrase = self._np(j + width)
                    whole = " ".join(self.words[phrase.first : phrase.end])
                    if not lex.time_units & set(phrase.words) and whole not in lex.reciprocals:
                        complements.append((prep, phrase))
                    j = self._coordinated(phrase.end, prep, complements)
                    continue
                j += width
                continue
            if w in lex.particles or w in lex.preverbs or lex.is_adverb(w) or w in ("well",):
                j += 1
                continue
            if lex.is_number(w) and self.word(j + 1) in ("times", "time", "seconds", "minutes"):
                j += 2
                continue
            if w in ("times", "time", "gently", "again"):
                j += 1
                continue
            break
        clause = Clause(i, lemma, tuple(objects), tuple(complements), j, back, negated)
        return clause, j

    def _preposition(self, j: int) -> tuple[str | None, int]:
        for words in self.lex.multiword_prepositions:
            if tuple(self.words[j : j + len(words)]) == words:
                return " ".join(words), len(words)
        w = self.word(j)
        if w in self.lex.prepositions:
            return w, 1
        return None, 1

    def _infinitive(self, i: int) -> bool:
        """A verb (not a noun phrase) after ``to``: ``to spread``, ``to sit``."""
        w = self.word(i)
        if not self.lex.can_verb(w) or w in self.lex.determiners:
            return False
        return not self.lex.can_noun(w) or self._verb_with_object(i) or self.lex.prefers_verb(w)

    def _coordinated(self, j: int, prep: str, complements: list) -> int:
        """``in a pot or bowl``: further phrases of the same preposition."""
        while self.word(j) in ("and", "or") and self._starts_np(j + 1):
            if self._is_verb_here(j + 1, sentence_start=False):
                break
            phrase = self._np(j + 1)
            complements.append((prep, phrase))
            j = phrase.end
        return j


def parse(tokens: Sequence[str], lexicon: Lexicon | None = None) -> list[Clause]:
    """The clauses of one sentence (tokens as :func:`tokenize` gives them).

    Args:
        tokens: The sentence's tokens.
        lexicon: The word lists; the packaged :func:`~kg.update.lexicon.default_lexicon`.

    Returns:
        Its clauses, in order; empty when no action is found.
    """
    return _Parser(tokens, lexicon or default_lexicon()).clauses()


__all__ = ["Clause", "Phrase", "parse", "sentences", "tokenize"]
