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


@dataclass(frozen=True)
class InstancePattern:
    """What every logged execution of one template shares, worked out once per template.

    Attributes:
        template: The template entity.
        stem: The template name's stem (an instance is ``<stem>_<id>.<suffix>``).
        suffix: Its layer suffix.
        steps: Per template action: its name, its concept's stem, and the ``(relation,
            target)`` edges its instance action gets (``executes``, ``instanceof``, subject,
            object, complements).
    """

    template: Entity
    stem: str
    suffix: str
    steps: tuple[tuple[str, str, tuple[tuple[str, str], ...]], ...]

    @classmethod
    def of(cls, template: Entity, steps: Sequence[ActionStep]) -> InstancePattern:
        """The pattern of a template with this action sequence."""
        parsed = parse_name(template.name)
        rows = []
        for step in steps:
            edges = [("executes", step.name), ("instanceof", step.concept)]
            if step.subject:
                edges.append(("subject", step.subject))
            if step.object:
                edges.append(("object", step.object))
            edges += step.complements
            rows.append((step.name, parse_name(step.concept).stem, tuple(edges)))
        return cls(template, parsed.stem, parsed.suffix, tuple(rows))

    def batch(
        self,
        parameters: Mapping[str, PropertyValue],
        outcome: Mapping[str, PropertyValue],
        timestamp: str,
        attempt: int = 0,
    ) -> InstanceBatch:
        """The entities and triples that log one execution.

        Raises:
            StoreError: If a parameter or outcome value cannot be stored.
        """
        template = self.template
        name = f"{self.stem}_{instance_identifier(template.name, timestamp, attempt)}.{self.suffix}"
        properties: dict[str, PropertyValue] = {"timestamp": timestamp}
        properties |= {PARAM_PREFIX + k: v for k, v in parameters.items()}
        properties |= {OUTCOME_PREFIX + k: v for k, v in outcome.items()}
        entities = [Entity(name, template.layer, KnowledgeType.INSTANCE, "", properties)]
        triples = [Triple(name, "instanceof", template.name)]
        actions = [
            f"{stem}_{instance_identifier(name, step, index)}.a"
            for index, (step, stem, _) in enumerate(self.steps)
        ]
        for action, (_, _, edges) in zip(actions, self.steps, strict=True):
            entities.append(Entity(action, Layer.ACTION, KnowledgeType.INSTANCE, "", {}))
            triples.append(Triple(name, "contain", action))
            triples += [Triple(action, relation, target) for relation, target in edges]
        if actions:
            triples += [Triple(name, "start", actions[0]), Triple(name, "end", actions[-1])]
            triples += [Triple(a, "next", b) for a, b in itertools.pairwise(actions)]
        return InstanceBatch(name, tuple(entities), tuple(dict.fromkeys(triples)))


def log_instance(
    kb: KnowledgeBase,
    template: str,
    parameters: Mapping[str, PropertyValue],
    outcome: Mapping[str, PropertyValue],
    timestamp: str | None = None,
) -> InstanceRecord:
    """Log one execution of a template (see :meth:`KnowledgeBase.add_instance`)."""
    pattern = kb.instance_pattern(template)
    timestamp = timestamp or utc_now()
    for attempt in range(NAME_ATTEMPTS):
        batch = pattern.batch(parameters, outcome, timestamp, attempt)
        try:
            kb.add(batch.entities, batch.triples, new=batch.names)
        except EntityExistsError:
            continue
        return _written_record(batch, template)
    raise StoreError(
        f"no free instance name for {template!r} at {timestamp} after {NAME_ATTEMPTS} attempts"
    )


def _written_record(batch: InstanceBatch, template: str) -> InstanceRecord:
    """The record of an instance just written (what :func:`instance_record` reads back)."""
    props = batch.entities[0].properties
    return InstanceRecord(
        name=batch.name,
        template=template,
        timestamp=str(props["timestamp"]),
        parameters={
            k[len(PARAM_PREFIX) :]: v for k, v in props.items() if k.startswith(PARAM_PREFIX)
        },
        outcome={
            k[len(OUTCOME_PREFIX) :]: v for k, v in props.items() if k.startswith(OUTCOME_PREFIX)
        },
        actions=tuple(entity.name for entity in batch.entities[1:]),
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
