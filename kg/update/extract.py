"""Extractors: a how-to article -> per step, the actions read from it (:class:`Mention` s).

Two extractors stand behind one interface (:class:`Extractor`: a ``name`` and
``read(howto) -> list[StepReading]``):

* ``rules`` (:class:`RulesExtractor`, the default): offline, deterministic, nothing downloaded;
  the clause parser of :mod:`kg.update.text` over each step's headline (the paper takes the
  action sequence from the headlines; ``use_body=True`` reads the bodies too);
* ``llm`` (:class:`kg.update.llm.LLMExtractor`): any OpenAI-compatible chat server.

:func:`make_extractor` builds one by name. Grounding the mentions in a knowledge base is the
same for both (:mod:`kg.update.ground`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

from kg.update.candidates import UpdateError
from kg.update.ground import Mention, Problem
from kg.update.howto import HowTo
from kg.update.lexicon import Lexicon, default_lexicon
from kg.update.text import Clause, parse, sentences


@dataclass(frozen=True)
class StepReading:
    """What an extractor read in one step.

    Attributes:
        step: The 1-based step number.
        text: The step's headline.
        mentions: The actions read, in order.
        notes: Clauses left out, each with why (``do not stir``: negated).
        problem: Why nothing could be read, when the extractor failed on this step.
    """

    step: int
    text: str
    mentions: tuple[Mention, ...] = ()
    notes: tuple[str, ...] = ()
    problem: Problem | None = None


class Extractor(Protocol):
    """Reads the actions of a how-to's steps."""

    name: str

    def read(self, howto: HowTo) -> list[StepReading]:
        """One reading per step, in order."""
        ...


def clause_mention(clause: Clause, words: list[str], step: int) -> Mention:
    """A parsed clause as a mention (``can of cola``: the ``of`` phrase joins the object)."""
    complements = [(prep, phrase.text) for prep, phrase in clause.complements]
    obj = clause.objects[0].text if clause.objects else None
    if obj and complements and complements[0][0] == "of":
        obj = f"{obj} {complements.pop(0)[1]}"
    last = max([clause.end, clause.verb + 1])
    return Mention(
        step=step,
        verb=clause.lemma,
        object=obj,
        complements=tuple(complements),
        text=" ".join(words[clause.verb : last]),
        back=clause.back,
    )


class RulesExtractor:
    """The offline, deterministic extractor (a verb and preposition lexicon, WordNet).

    Args:
        lexicon: Word lists; the packaged one when omitted.
        use_body: Also read each step's body (off: the headline is the instruction).
    """

    name = "rules"

    def __init__(self, lexicon: Lexicon | None = None, use_body: bool = False) -> None:
        self.lexicon = lexicon or default_lexicon()
        self.use_body = use_body

    def read(self, howto: HowTo) -> list[StepReading]:
        """Parse every step (see the class docstring)."""
        readings = []
        for number, step in enumerate(howto.steps, 1):
            text = f"{step.headline} {step.body}" if self.use_body else step.headline
            mentions, notes = [], []
            for tokens in sentences(text):
                for clause in parse(tokens, self.lexicon):
                    mention = clause_mention(clause, tokens, number)
                    if clause.negated:
                        notes.append(f"{mention.text!r}: negated, not an action to take")
                    else:
                        mentions.append(mention)
            problem = None
            if not mentions:
                problem = Problem(
                    "not_understood",
                    f"no action found in {step.headline!r}: start the step with the verb of "
                    "what to do ('Pour the water into the cup')",
                )
            readings.append(
                StepReading(number, step.headline, tuple(mentions), tuple(notes), problem)
            )
        return readings


EXTRACTORS: tuple[str, ...] = ("rules", "llm")


def make_extractor(name: str, **options: Any) -> Extractor:
    """An extractor by name: ``rules`` or ``llm`` (options: see each class).

    Raises:
        UpdateError: For an unknown name or options the extractor does not take.
    """
    factories: dict[str, Callable[..., Extractor]] = {"rules": RulesExtractor}
    if name == "llm":
        from kg.update.llm import LLMExtractor

        factories["llm"] = LLMExtractor
    if name not in factories:
        raise UpdateError(f"unknown extractor {name!r}; use one of {', '.join(EXTRACTORS)}")
    try:
        return factories[name](**options)
    except TypeError as error:
        raise UpdateError(f"extractor {name!r}: {error}") from None
