"""Object-centred skill transfer: reuse a prior template's action sequence on new objects.

A knowledge-base operation (paper, section 6.2) shared by agents (to predict a sequence) and
environments (to execute one): take the prior template's action sequence, substitute the prior
task's objects by the new task's objects role by role, keep every other entity (cup, spoon,
kettle, areas, agent) and give the actions fresh, deterministic hashed names.

Example:
    >>> from kg.makedrink import build_make_drink_kb
    >>> kb = build_make_drink_kb()
    >>> steps = transfer(kb, "Pour_Soda_a.t", "Pour_Coffee_e.t")
    >>> [step.describe() for step in steps][1]
    'pour(ur5.i, coffee_e.o, into cup.o)'
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Mapping, Sequence

from kg.errors import StoreError, UnknownEntityError
from kg.schema import Layer, layer_of, parse_name, template_action_name
from kg.store.base import ActionStep, KnowledgeBase, signatures

_ALPHABET = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"


def hashed_identifier(*parts: object) -> str:
    """A deterministic 6-character identifier (letters and digits) from ``parts``.

    Example:
        >>> hashed_identifier("Pour_Soda_a.t", 0) == hashed_identifier("Pour_Soda_a.t", 0)
        True
    """
    digest = hashlib.sha256("|".join(map(str, parts)).encode()).hexdigest()
    number = int(digest, 16)
    chars = []
    for _ in range(6):
        number, index = divmod(number, len(_ALPHABET))
        chars.append(_ALPHABET[index])
    return "".join(chars)


def task_objects(kb: KnowledgeBase, task: str) -> list[str]:
    """Return the objects a task is about.

    These are the task's ``object`` edges, sorted. A task without them (a SkillKG task, or a
    new task not in the knowledge base) is resolved by its name, tasks being named
    ``Action_Object``: the words after the verb, lower-cased, with ``.o`` (``Pour_Bottled_Cola.t``
    -> ``bottled_cola.o``), trying ever fewer leading words (``Pour_Water_Coffee_a.t`` ->
    ``water_coffee_a.o``, then ``coffee_a.o``) until an entity of that name exists.

    Args:
        kb: The knowledge base.
        task: A task name (``.t``); it need not be in the knowledge base.

    Returns:
        The object entity names; empty when none can be found.

    Raises:
        StoreError: If ``task`` is not a task name.
    """
    if layer_of(task) is not Layer.TASK:
        raise StoreError(f"{task!r} is not a task (expected a name ending in '.t')")
    if kb.has_entity(task):
        linked = kb.neighbours(task, "object")
        if linked:
            return linked
    words = parse_name(task).stem.split("_")
    for start in range(1, len(words)):
        candidate = "_".join(words[start:]).lower() + ".o"
        if kb.has_entity(candidate):
            return [candidate]
    return []


def substitute_steps(
    steps: Sequence[ActionStep],
    mapping: Mapping[str, str],
    name_of: Callable[[int, ActionStep], str],
) -> list[ActionStep]:
    """Return ``steps`` with entities replaced by ``mapping`` and actions renamed.

    Args:
        steps: An action sequence.
        mapping: Old entity to new entity (others stay as they are).
        name_of: ``(position, step) -> new action name``.

    Returns:
        The substituted sequence; complements are kept sorted.
    """
    out = []
    for index, step in enumerate(steps):
        complements = tuple(sorted((rel, mapping.get(ent, ent)) for rel, ent in step.complements))
        out.append(
            ActionStep(
                name=name_of(index, step),
                concept=step.concept,
                subject=mapping.get(step.subject, step.subject) if step.subject else None,
                object=mapping.get(step.object, step.object) if step.object else None,
                complements=complements,
            )
        )
    return out


def object_mapping(
    prior_objects: Sequence[str],
    new_objects: Sequence[str],
    prior: str = "the prior task",
    new: str = "the new task",
) -> dict[str, str]:
    """Pair prior and new objects role by role (position by position).

    Args:
        prior_objects: The prior task's objects, in role order.
        new_objects: The new task's objects, in the same order.
        prior: The prior's name, for errors.
        new: The new task's name, for errors.

    Raises:
        StoreError: If either task has no objects or the counts differ.
    """
    for task, objects in ((prior, prior_objects), (new, new_objects)):
        if not objects:
            raise StoreError(
                f"{task} has no objects: give it 'object' edges or name it Action_Object after "
                "an existing object entity (Pour_Bottled_Cola.t -> bottled_cola.o)"
            )
    if len(prior_objects) != len(new_objects):
        raise StoreError(
            f"{prior} has {len(prior_objects)} objects ({', '.join(prior_objects)}) but {new} "
            f"has {len(new_objects)} ({', '.join(new_objects)}); transfer needs the same number"
        )
    return dict(zip(prior_objects, new_objects, strict=True))


def transfer_names(prior: str, new_task: str) -> Callable[[int, ActionStep], str]:
    """The naming of transferred actions: hashed from prior, new task and position."""

    def name_of(index: int, step: ActionStep) -> str:
        return template_action_name(
            step.concept, hashed_identifier("transfer", prior, new_task, index)
        )

    return name_of


def transfer(kb: KnowledgeBase, prior_template: str, new_task: str) -> list[ActionStep]:
    """Transfer a prior template's action sequence to a new task's objects.

    Args:
        kb: The knowledge base holding the prior template.
        prior_template: A template with an action sequence, e.g. ``Pour_Soda_a.t``.
        new_task: The task to plan, e.g. ``Pour_Coffee_e.t`` (in the knowledge base or
            resolvable by name, see :func:`task_objects`).

    Returns:
        The new action sequence. Action names are fresh (never those of the prior) and
        deterministic: the same prior and task always give the same names.

    Raises:
        StoreError: If the prior is unknown or has no actions, or the object counts differ.
    """
    if not kb.has_entity(prior_template):
        raise StoreError(f"unknown prior template {prior_template!r}: the knowledge base lacks it")
    if not kb.neighbours(prior_template, "start"):
        raise StoreError(
            f"prior {prior_template!r} has no action sequence (no 'start' action); choose a "
            "template stored with its actions"
        )
    try:
        steps = kb.action_sequence(prior_template)
    except UnknownEntityError as error:  # pragma: no cover - guarded above
        raise StoreError(str(error)) from None
    mapping = object_mapping(
        task_objects(kb, prior_template),
        task_objects(kb, new_task),
        prior=f"prior {prior_template!r}",
        new=f"new task {new_task!r}",
    )
    return substitute_steps(steps, mapping, transfer_names(prior_template, new_task))


def sequence_matches(a: Sequence[ActionStep], b: Sequence[ActionStep]) -> bool:
    """Whether two sequences have the same steps, ignoring action names (hashes)."""
    return signatures(a) == signatures(b)
