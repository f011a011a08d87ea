r"""How-to text -> a task template in SkillKG's form -> one all-or-nothing write.

The template has SkillKG's shape (as ``SkillKG-meta`` encodes its 317 tasks and
:mod:`kg.makedrink.builder` writes ours): the task ``Brew_Tea.t`` ``contain`` s one action per
extracted action, ``start`` s at the first and ``end`` s at the last; each action
``place_WGYHfl.a`` (a random 6-character suffix from a seeded generator, never a name the
knowledge base already has) is ``instanceof`` its concept ``place.a`` and has its ``subject``,
``object`` and complement (``in cup.o``); consecutive actions are linked by ``next``.

:func:`extract_template` reads, grounds and builds the candidates (nothing written);
:func:`update_from_howto` validates and writes them. Every candidate carries its provenance:
``howto:<file>``, the extractor, ``step N`` and the step's text.

Example:
    >>> from kg.makedrink import build_make_drink_kb
    >>> from kg.update.howto import parse_markdown
    >>> kb = build_make_drink_kb()
    >>> text = "# How to Pour Cola\n1. Pick up the can of cola.\n2. Tip it into the cup.\n"
    >>> howto = parse_markdown(text + "3. Put the can back.", "cola.md")
    >>> result = extract_template(kb, howto)
    >>> result.task, [f.describe() for f in result.frames][1]
    ('Pour_Cola.t', 'pour(ur5.i, soda_a.o, into cup.o)')
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import random
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from kg.errors import UnknownEntityError
from kg.schema import KnowledgeType, Layer, template_action_name
from kg.store.base import ActionStep, Entity, KnowledgeBase, Triple
from kg.update.candidates import (
    Candidate,
    EntityCandidate,
    Provenance,
    Rejection,
    UpdateError,
    UpdateRejectedError,
)
from kg.update.extract import Extractor, StepReading, make_extractor
from kg.update.ground import Frame, Grounder, Problem
from kg.update.howto import HowTo, read_howto
from kg.update.validate import validate
from kg.update.write import UpdateResult, write

_ALPHABET = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
#: Layers an update from text may create by default: the template itself, and new concepts.
TEMPLATE_LAYERS: frozenset[Layer] = frozenset({Layer.TASK, Layer.ACTION})


@dataclass(frozen=True)
class TemplateExtraction:
    """A how-to read and grounded into a template (nothing written yet).

    Attributes:
        task: The task entity (``Brew_Tea.t``).
        frames: The grounded actions, in order.
        names: Their template action names (``place_WGYHfl.a``), in the same order.
        candidates: The triples of the template, with provenance.
        entities: The task and action entities, with provenance.
        rejections: Steps (or their parts) that could not be read or grounded, with reasons.
        notes: Clauses left out on purpose (negated ones), with reasons.
        readings: What the extractor read, per step.
    """

    task: str
    frames: tuple[Frame, ...]
    names: tuple[str, ...]
    candidates: tuple[Candidate, ...]
    entities: tuple[EntityCandidate, ...]
    rejections: tuple[Rejection, ...]
    notes: tuple[str, ...]
    readings: tuple[StepReading, ...]

    def steps(self) -> list[ActionStep]:
        """The template as action steps (compare with :func:`kg.store.base.signatures`)."""
        return [
            ActionStep(name, f.concept, f.subject, f.object, tuple(sorted(f.complements)))
            for name, f in zip(self.names, self.frames, strict=True)
        ]


def action_identifiers(task: str, count: int, seed: int, taken: Iterable[str] = ()) -> list[str]:
    """``count`` random 6-character suffixes, seeded by ``seed`` and the task name.

    Two tasks with the same seed draw different suffixes; ``taken`` (the knowledge base's
    action names' suffixes) are never drawn.
    """
    digest = hashlib.sha256(f"{seed}|{task}".encode()).digest()
    rng = random.Random(int.from_bytes(digest[:8], "big"))
    used = set(taken)
    out = []
    while len(out) < count:
        ident = "".join(rng.choice(_ALPHABET) for _ in range(6))
        if ident not in used:
            used.add(ident)
            out.append(ident)
    return out


def _focus(kb: KnowledgeBase, grounder: Grounder, howto: HowTo) -> list[str]:
    """The entities the article is about: the task's objects, else those its title names."""
    if kb.has_entity(howto.task):
        linked = kb.neighbours(howto.task, "object")
        if linked:
            return linked
    from kg.update.text import parse, tokenize

    title = howto.title
    for prefix in ("how to ", "How to ", "How To "):
        title = title.removeprefix(prefix)
    focus = []
    for clause in parse(tokenize(title), grounder.lex):
        for phrase in [*clause.objects, *(p for _, p in clause.complements)]:
            found = grounder.index.resolve(phrase.text)
            if found and found.entity not in focus:
                focus.append(found.entity)
    return focus


def _repeats(mention, frames: Sequence[Frame], grounder: Grounder) -> bool:
    """``tip the bottle over the cup and pour``: a bare verb repeating the action before."""
    if mention.object or mention.complements or not frames:
        return False
    return f"{grounder.concept(mention.verb)}.a" == frames[-1].concept


def _check_task(kb: KnowledgeBase, task: str) -> None:
    try:
        entity = kb.get_entity(task)
    except UnknownEntityError:
        return
    if entity.layer is not Layer.TASK or entity.ktype is not KnowledgeType.TEMPLATE:
        raise UpdateError(
            f"{task!r} is a {entity.layer.value}/{entity.ktype.value} entity in the knowledge "
            "base, not a task template; name the task in the article's front matter (task: ...)"
        )
    if kb.neighbours(task, "start"):
        raise UpdateError(
            f"{task!r} already has an action sequence in the knowledge base; name another "
            "task in the article's front matter (task: ...) or remove the old template first"
        )


def extract_template(
    kb: KnowledgeBase,
    howto: HowTo,
    extractor: Extractor | str = "rules",
    seed: int = 0,
    subject: str | None = None,
    new_actions: bool = False,
    grounder: Grounder | None = None,
) -> TemplateExtraction:
    """Read a how-to, ground it in ``kb`` and build the template's candidates.

    Args:
        kb: The knowledge base the template is for (read, not written).
        howto: The article.
        extractor: An :class:`~kg.update.extract.Extractor` or its name.
        seed: Seed of the action suffixes.
        subject: Performer of the actions (default: the knowledge base's usual one).
        new_actions: Let verbs that name no action concept become new concepts.
        grounder: A grounder built on ``kb`` already (saves re-reading the store).

    Raises:
        UpdateError: If the task exists as something else or already has a sequence, or no
            step yields an action (the message lists every step's reason).
    """
    _check_task(kb, howto.task)
    reader = make_extractor(extractor) if isinstance(extractor, str) else extractor
    grounder = grounder or Grounder(kb, subject=subject, new_actions=new_actions)
    readings = reader.read(howto)
    source = f"howto:{howto.source}"
    focus = _focus(kb, grounder, howto)
    state = grounder.initial_state()
    frames: list[Frame] = []
    rejections: list[Rejection] = []
    notes: list[str] = []
    for reading in readings:
        where = Provenance(source, reader.name, f"step {reading.step}", reading.text)
        notes += [f"step {reading.step}: {note}" for note in reading.notes]
        if reading.problem is not None:
            rejections.append(Rejection(reading.problem.code, reading.problem.reason, where))
            continue
        grounded_here: list[Frame] = []
        problems: list[Problem] = []
        for mention in reading.mentions:
            if _repeats(mention, grounded_here, grounder):
                notes.append(f"step {reading.step}: {mention.text!r} repeats the action before")
                continue
            grounded = grounder.ground(mention, state, focus)
            if isinstance(grounded, Problem):
                problems.append(grounded)
            else:
                grounded_here += grounded
        if grounded_here:  # the step was understood; what else it says is noted
            notes += [f"step {reading.step}: skipped: {p.reason}" for p in problems]
        else:
            rejections += [Rejection(p.code, p.reason, where) for p in problems]
        frames += grounded_here
    if not frames:
        reasons = "; ".join(r.describe() for r in rejections) or "the article has no steps"
        raise UpdateError(f"{howto.source}: no step could be read as an action: {reasons}")
    taken = [e.name.rsplit("_", 1)[-1][:6] for e in kb.entities(layer=Layer.ACTION)]
    idents = action_identifiers(howto.task, len(frames), seed, taken)
    names = tuple(template_action_name(f.concept, i) for f, i in zip(frames, idents, strict=True))
    candidates, entities = _candidates(howto, reader.name, frames, names)
    return TemplateExtraction(
        howto.task,
        tuple(frames),
        names,
        tuple(candidates),
        tuple(entities),
        tuple(rejections),
        tuple(notes),
        tuple(readings),
    )


def _candidates(
    howto: HowTo, extractor: str, frames: Sequence[Frame], names: Sequence[str]
) -> tuple[list[Candidate], list[EntityCandidate]]:
    source = f"howto:{howto.source}"
    title = Provenance(source, extractor, "title", howto.title)
    entities = [
        EntityCandidate(Entity(howto.task, Layer.TASK, KnowledgeType.TEMPLATE, howto.title), title)
    ]
    candidates: list[Candidate] = []
    for index, (frame, name) in enumerate(zip(frames, names, strict=True)):
        where = Provenance(source, extractor, f"step {frame.step}", frame.text)
        entities.append(
            EntityCandidate(Entity(name, Layer.ACTION, KnowledgeType.TEMPLATE, frame.text), where)
        )
        triples = [Triple(howto.task, "contain", name), Triple(name, "instanceof", frame.concept)]
        if index == 0:
            triples.append(Triple(howto.task, "start", name))
        if index == len(frames) - 1:
            triples.append(Triple(howto.task, "end", name))
        if frame.subject:
            triples.append(Triple(name, "subject", frame.subject))
        if frame.object:
            triples.append(Triple(name, "object", frame.object))
        triples += [Triple(name, relation, target) for relation, target in frame.complements]
        candidates += [Candidate(t, where) for t in triples]
    for (a, _), (b, frame) in itertools.pairwise(zip(names, frames, strict=True)):
        where = Provenance(source, extractor, f"step {frame.step}", frame.text)
        candidates.append(Candidate(Triple(a, "next", b), where))
    return candidates, entities


def update_from_howto(
    kb: KnowledgeBase,
    howto: HowTo | str,
    extractor: Extractor | str = "rules",
    seed: int = 0,
    create: Iterable[Layer] | None = TEMPLATE_LAYERS,
    partial: bool = False,
    subject: str | None = None,
    new_actions: bool = False,
    timestamp: str | None = None,
) -> tuple[TemplateExtraction, UpdateResult]:
    """Read a how-to (an article or a file path) and write its template in one write.

    Args:
        kb: The knowledge base to update.
        howto: The article, or the path of a Markdown or JSON file.
        extractor: ``rules`` (default), ``llm`` or an extractor object.
        seed: Seed of the action suffixes.
        create: Layers the update may create entities of; by default only the template
            (task and actions): objects and places must be names the knowledge base has.
            ``None`` allows every layer.
        partial: Write the template of the steps that could be read even if others were
            rejected; by default any rejection refuses the whole update.
        subject: Performer of the actions (default: the knowledge base's usual one).
        new_actions: Let verbs that name no action concept become new concepts.
        timestamp: Time recorded in the provenance (default: now).

    Raises:
        UpdateRejectedError: If a step or a triple was rejected and ``partial`` is false;
            nothing is written.
        UpdateError: If nothing could be read, the task already has a sequence, or the store
            refuses the write (nothing is written then either).
    """
    article = read_howto(howto) if isinstance(howto, str) else howto
    extraction = extract_template(
        kb, article, extractor, seed=seed, subject=subject, new_actions=new_actions
    )
    validation = validate(kb, extraction.candidates, extraction.entities, create=create)
    rejected = [*extraction.rejections, *validation.rejected]
    if rejected and not partial:
        raise UpdateRejectedError(
            rejected, "nothing was written; fix the text, or write the readable steps (partial)"
        )
    result = write(kb, validation, partial=True, timestamp=timestamp)
    return extraction, dataclasses.replace(result, rejected=tuple(rejected))
