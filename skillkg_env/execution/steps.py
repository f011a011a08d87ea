"""Action steps written as text, the way :meth:`~kg.store.base.ActionStep.describe` prints them.

``pick(ur5.i, spoon.o, from stirring_area.l)`` is the action ``pick`` with subject ``ur5.i``,
object ``spoon.o`` and one complement ``from stirring_area.l``. :func:`parse_steps` reads a
sequence (steps separated by ``;`` or new lines; blank lines and ``#`` comments are skipped)
and :func:`check_steps` checks it against a task of the catalogue (known actions, their
complement relations, the task's entities), so that a user can run any sequence, a wrong one
included, and a typo is a clear error before anything is executed.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence

from kg.makedrink.model import Catalogue, Template
from kg.makedrink.rules import initial_state
from kg.store.base import ActionStep

_STEP = re.compile(r"^\s*(?P<verb>[A-Za-z][A-Za-z0-9_]*)\s*\((?P<args>[^()]*)\)\s*$")
_COMPLEMENT = re.compile(r"^(?P<relation>[a-z]+)\s+(?P<entity>\S+)$")
_ENTITY = re.compile(r"^[A-Za-z0-9_]+\.[a-z]$")


class StepSyntaxError(ValueError):
    """A step that does not parse, or does not fit the task (the message says how)."""


def parse_step(text: str, index: int = 0) -> ActionStep:
    """One step from its text, e.g. ``pour(ur5.i, coffee_a.o, into cup.o)``.

    The arguments are the subject (an agent, ``.i``) if first, the object, then the
    complements ``<relation> <entity>``.

    Raises:
        StepSyntaxError: Naming the step and what is wrong.
    """
    match = _STEP.match(text)
    where = f"step {index + 1} {text.strip()!r}"
    if not match:
        raise StepSyntaxError(
            f"{where} does not parse; write it as describe() prints it, e.g. "
            "'pour(ur5.i, coffee_a.o, into cup.o)'"
        )
    args = [a.strip() for a in match["args"].split(",")] if match["args"].strip() else []
    subject = obj = None
    complements = []
    for arg in args:
        complement = _COMPLEMENT.match(arg)
        if complement:
            entity = complement["entity"]
            if not _ENTITY.match(entity):
                raise StepSyntaxError(f"{where}: {entity!r} is no entity name (e.g. cup.o)")
            complements.append((complement["relation"], entity))
            continue
        if not _ENTITY.match(arg):
            raise StepSyntaxError(
                f"{where}: {arg!r} is neither an entity name (e.g. cup.o) nor a complement "
                "'<relation> <entity>'"
            )
        if complements:
            raise StepSyntaxError(f"{where}: {arg!r} comes after the complements")
        if arg.endswith(".i") and subject is None and obj is None:
            subject = arg
        elif obj is None:
            obj = arg
        else:
            raise StepSyntaxError(f"{where}: more than one object ({obj}, {arg})")
    verb = match["verb"]
    return ActionStep(f"{verb}_step{index + 1}.a", f"{verb}.a", subject, obj, tuple(complements))


def split_steps(text: str) -> list[str]:
    """The step texts of a sequence: ``;`` or new lines between steps, ``#`` comments."""
    lines = [line.split("#", 1)[0] for line in text.splitlines()]
    parts = [part.strip() for line in lines for part in line.split(";")]
    return [part for part in parts if part]


def parse_steps(text: str) -> list[ActionStep]:
    """A sequence of steps from text (see :func:`split_steps`).

    Raises:
        StepSyntaxError: On the first step that does not parse, or for no step at all.
    """
    steps = [parse_step(part, i) for i, part in enumerate(split_steps(text))]
    if not steps:
        raise StepSyntaxError("no step given; write steps as describe() prints them")
    return steps


def task_entities(catalogue: Catalogue, template: Template) -> set[str]:
    """The entities a step of ``template`` may name: the agent, its objects, the areas."""
    state = initial_state(catalogue, template)
    names = set(catalogue.placeholders.values())
    names |= {arg for fact in state.facts for arg in fact[1:] if isinstance(arg, str)}
    names |= {f"{b}.o" for b in template.beverages}
    return {n for n in names if "." in n and n.split(".")[-1] in ("i", "o", "l")}


def check_steps(catalogue: Catalogue, template: Template, steps: Iterable[ActionStep]) -> None:
    """Check that every step names a known action, its relations and the task's entities.

    Raises:
        StepSyntaxError: Naming the step and the fix (the known actions, relations, entities).
    """
    known = task_entities(catalogue, template)
    for i, step in enumerate(steps):
        stem = step.concept.removesuffix(".a")
        where = f"step {i + 1} {step.describe()!r}"
        action = catalogue.actions.get(stem)
        if action is None:
            raise StepSyntaxError(
                f"{where}: unknown action {stem!r}; known: {', '.join(catalogue.actions)}"
            )
        if step.object is None:
            raise StepSyntaxError(f"{where}: {stem} needs an object ({action.object_role})")
        for relation, _ in step.complements:
            if relation not in action.complements:
                raise StepSyntaxError(
                    f"{where}: {stem} takes the complement(s) {', '.join(action.complements)}, "
                    f"not {relation!r}"
                )
        for entity in _named(step):
            if entity not in known:
                raise StepSyntaxError(
                    f"{where}: {entity!r} is not an entity of {template.key}; known: "
                    f"{', '.join(sorted(known))}"
                )


def _named(step: ActionStep) -> Sequence[str]:
    return [e for e in (step.subject, step.object) if e] + [e for _, e in step.complements]
