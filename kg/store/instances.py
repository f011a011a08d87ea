"""The instance layer: logging one execution of a template, and reading the logged ones back.

An instance is an entity (knowledge type ``instance``, the template's layer) linked to its
template by ``instanceof`` and holding the parameters and outcome as properties (``param.*``,
``outcome.*``), with one instance action per template action, each linked to its template
action by ``executes`` and carrying the template action's subject, object, complements and
order. :class:`~kg.store.base.KnowledgeBase` delegates its instance methods here, so every
backend logs and reads the same way.

Logging costs the same whatever the store holds: the names of the new entities are derived
from the template, the timestamp and an attempt number (no count of the instances so far), and
the write requires them to be new (``add(..., new=...)``). Two writers that pick the same name
(the same template in the same microsecond, or a 6-character hash collision) therefore never
merge into one instance: the second is refused, nothing of it is written, and it tries the next
attempt number.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from kg.errors import EntityExistsError, StoreError
from kg.schema import KnowledgeType, Layer, parse_name
from kg.store.records import (
    OUTCOME_PREFIX,
    PARAM_PREFIX,
    ActionStep,
    Entity,
    InstanceRecord,
    PropertyValue,
    Triple,
    instance_identifier,
    utc_now,
)

if TYPE_CHECKING:
    from kg.store.base import KnowledgeBase

#: Names tried for one instance before giving up (each collision is a 2^-36 event or a
#: concurrent writer logging the same template in the same microsecond).
NAME_ATTEMPTS = 16


@dataclass(frozen=True)
class InstanceBatch:
    """The entities and triples of one logged execution, before they are written."""

    name: str
    entities: tuple[Entity, ...]
    triples: tuple[Triple, ...]

    @property
    def names(self) -> tuple[str, ...]:
        """The new entities' names (all of them must be new)."""
        return tuple(entity.name for entity in self.entities)


def instance_batch(
    template: Entity,
    steps: Sequence[ActionStep],
    parameters: Mapping[str, PropertyValue],
    outcome: Mapping[str, PropertyValue],
    timestamp: str,
    attempt: int = 0,
) -> InstanceBatch:
    """Build the entities and triples that log one execution of ``template``.

    Raises:
        StoreError: If a parameter or outcome value cannot be stored.
    """
    ident = instance_identifier(template.name, timestamp, attempt)
    parsed = parse_name(template.name)
    name = f"{parsed.stem}_{ident}.{parsed.suffix}"
    properties: dict[str, PropertyValue] = {"timestamp": timestamp}
    properties |= {PARAM_PREFIX + k: v for k, v in parameters.items()}
    properties |= {OUTCOME_PREFIX + k: v for k, v in outcome.items()}
    entities = [Entity(name, template.layer, KnowledgeType.INSTANCE, "", properties)]
    triples = [Triple(name, "instanceof", template.name)]
    action_names = []
    for index, step in enumerate(steps):
        stem = parse_name(step.concept).stem
        action = f"{stem}_{instance_identifier(name, step.name, index)}.a"
        action_names.append(action)
        entities.append(Entity(action, Layer.ACTION, KnowledgeType.INSTANCE, "", {}))
        triples += [Triple(name, "contain", action), Triple(action, "executes", step.name)]
        triples.append(Triple(action, "instanceof", step.concept))
        if step.subject:
            triples.append(Triple(action, "subject", step.subject))
        if step.object:
            triples.append(Triple(action, "object", step.object))
        triples += [Triple(action, rel, target) for rel, target in step.complements]
    if action_names:
        triples += [Triple(name, "start", action_names[0]), Triple(name, "end", action_names[-1])]
        triples += [Triple(a, "next", b) for a, b in itertools.pairwise(action_names)]
    return InstanceBatch(name, tuple(entities), tuple(dict.fromkeys(triples)))


def log_instance(
    kb: KnowledgeBase,
    template: str,
    parameters: Mapping[str, PropertyValue],
    outcome: Mapping[str, PropertyValue],
    timestamp: str | None = None,
) -> InstanceRecord:
    """Log one execution of a template (see :meth:`KnowledgeBase.add_instance`)."""
    entity = kb.get_entity(template)
    if entity.ktype is not KnowledgeType.TEMPLATE:
        raise StoreError(f"{template!r} is a {entity.ktype.value}, not a template")
    steps = kb.action_sequence(template)
    timestamp = timestamp or utc_now()
    for attempt in range(NAME_ATTEMPTS):
        batch = instance_batch(entity, steps, parameters, outcome, timestamp, attempt)
        try:
            kb.add(batch.entities, batch.triples, new=batch.names)
        except EntityExistsError:
            continue
        return instance_record(kb, batch.name)
    raise StoreError(
        f"no free instance name for {template!r} at {timestamp} after {NAME_ATTEMPTS} attempts"
    )


def instance_records(kb: KnowledgeBase, template: str) -> list[InstanceRecord]:
    """The logged executions of a template, oldest first (ties by name)."""
    kb.get_entity(template)
    names = [
        name
        for name in kb.neighbours(template, "instanceof", direction="in")
        if kb.get_entity(name).ktype is KnowledgeType.INSTANCE
    ]
    records = [instance_record(kb, name) for name in names]
    return sorted(records, key=lambda record: (record.timestamp, record.name))


def instance_record(kb: KnowledgeBase, name: str) -> InstanceRecord:
    """The record of one logged instance."""
    props = kb.get_entity(name).properties
    templates = kb.neighbours(name, "instanceof")
    starts = kb.neighbours(name, "start")
    actions = tuple(step.name for step in kb.action_sequence(name)) if starts else ()
    return InstanceRecord(
        name=name,
        template=templates[0] if templates else "",
        timestamp=str(props.get("timestamp", "")),
        parameters={
            k[len(PARAM_PREFIX) :]: v for k, v in props.items() if k.startswith(PARAM_PREFIX)
        },
        outcome={
            k[len(OUTCOME_PREFIX) :]: v for k, v in props.items() if k.startswith(OUTCOME_PREFIX)
        },
        actions=actions,
    )
