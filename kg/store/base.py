"""The knowledge-base interface that every backend implements.

A backend stores typed entities (:class:`Entity`) and directed, labelled triples
(:class:`Triple`) and answers the queries the rest of the project needs: neighbours, k-hop
subgraphs, shortest paths, the templates of a task or skill, the ordered action sequence of a
template, and the instance layer (logged executions).

Writes are all-or-nothing: :meth:`KnowledgeBase.add` validates the whole batch before it changes
anything, so a failed write leaves the store as it was. Every query returns its answer in a
deterministic order, so two backends holding the same knowledge give identical answers.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from abc import ABC, abstractmethod
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from typing import Literal, Union

from kg.errors import StoreError
from kg.schema import (
    COMPLEMENT_RELATIONS,
    KnowledgeType,
    Layer,
    check_relation,
    default_knowledge_type,
    layer_of,
    parse_name,
)

#: A property value a backend can hold (Neo4j's property types, less temporal and spatial).
Scalar = Union[str, int, float, bool]
PropertyValue = Union[Scalar, list[str], list[int], list[float], list[bool]]
Direction = Literal["out", "in", "both"]
DIRECTIONS: tuple[str, ...] = ("out", "in", "both")


def check_properties(properties: Mapping[str, object], owner: str) -> dict[str, PropertyValue]:
    """Validate property values so that every backend can store them unchanged.

    Args:
        properties: Property names to values.
        owner: The entity the properties belong to (named in errors).

    Returns:
        A plain dict copy of the properties.

    Raises:
        StoreError: If a key is not a non-empty string, or a value is not a scalar or a
            homogeneous list of scalars, or a float is not finite.
    """
    checked: dict[str, PropertyValue] = {}
    for key, value in properties.items():
        if not isinstance(key, str) or not key:
            raise StoreError(f"{owner}: property names must be non-empty strings, got {key!r}")
        if key == "name":
            raise StoreError(f"{owner}: 'name' is reserved and cannot be a property")
        items = value if isinstance(value, list) else [value]
        if not all(isinstance(item, (str, int, float, bool)) for item in items):
            raise StoreError(
                f"{owner}: property {key!r} must be a string, number, boolean or a list of "
                f"them, got {type(value).__name__}"
            )
        if len({type(item) for item in items}) > 1:
            raise StoreError(f"{owner}: list property {key!r} mixes types")
        if any(isinstance(item, float) and not math.isfinite(item) for item in items):
            raise StoreError(f"{owner}: property {key!r} is not finite")
        checked[key] = list(value) if isinstance(value, list) else value
    return checked


@dataclass(frozen=True)
class Entity:
    """One node of the knowledge graph.

    Attributes:
        name: Unique name with layer suffix, e.g. ``cup.o``.
        layer: The layer of the entity (must agree with the suffix).
        ktype: The knowledge type (ontology, template or instance).
        description: Free text (SkillKG's long entity description).
        properties: Scalar or list properties (physical properties, parameters, ...).
    """

    name: str
    layer: Layer
    ktype: KnowledgeType
    description: str = ""
    properties: Mapping[str, PropertyValue] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if layer_of(self.name) is not self.layer:
            raise StoreError(
                f"entity {self.name!r}: its suffix names layer {layer_of(self.name).value!r}, "
                f"not {self.layer.value!r}"
            )
        object.__setattr__(self, "properties", check_properties(self.properties, self.name))

    @classmethod
    def from_name(
        cls,
        name: str,
        ktype: KnowledgeType | None = None,
        description: str = "",
        properties: Mapping[str, PropertyValue] | None = None,
    ) -> Entity:
        """Create an entity whose layer (and, unless given, knowledge type) follow its name.

        Args:
            name: Entity name with suffix.
            ktype: Knowledge type; inferred with :func:`kg.schema.default_knowledge_type`
                when omitted.
            description: Free text.
            properties: Properties.

        Returns:
            The entity.
        """
        return cls(
            name=name,
            layer=layer_of(name),
            ktype=ktype if ktype is not None else default_knowledge_type(name),
            description=description,
            properties=dict(properties or {}),
        )


@dataclass(frozen=True, order=True)
class Triple:
    """A directed, labelled edge ``head --relation--> tail``."""

    head: str
    relation: str
    tail: str


@dataclass(frozen=True)
class ActionStep:
    """One action of a template's ordered action sequence.

    Attributes:
        name: The template action, e.g. ``pour_X1Y2Z3.a``.
        concept: Its ontology concept, e.g. ``pour.a``.
        subject: The performer (``subject`` relation), if any.
        object: What the action handles (``object`` relation), if any.
        complements: ``(relation, entity)`` pairs naming targets, locations and tools
            (``into cup.o``), sorted.
    """

    name: str
    concept: str
    subject: str | None
    object: str | None
    complements: tuple[tuple[str, str], ...] = ()

    @property
    def signature(self) -> tuple[str, str | None, str | None, tuple[tuple[str, str], ...]]:
        """The step without its hash identifier: what two equal sequences share."""
        return (self.concept, self.subject, self.object, self.complements)

    def describe(self) -> str:
        """A short human-readable form, e.g. ``pour(ur5.i, coffee_a.o, into cup.o)``."""
        parts = [p for p in (self.subject, self.object) if p]
        parts += [f"{relation} {entity}" for relation, entity in self.complements]
        return f"{parse_name(self.concept).stem}({', '.join(parts)})"


def signatures(steps: Sequence[ActionStep]) -> tuple[tuple, ...]:
    """Return the hash-free signatures of an action sequence (for comparing sequences)."""
    return tuple(step.signature for step in steps)


@dataclass(frozen=True)
class Subgraph:
    """The k-hop neighbourhood of an entity.

    Attributes:
        center: The entity the neighbourhood is around.
        hops: Each reached entity's hop distance from the center (center at 0).
        triples: Every stored triple whose two ends are both in the neighbourhood, sorted.
    """

    center: str
    hops: Mapping[str, int]
    triples: tuple[Triple, ...]

    @property
    def nodes(self) -> tuple[str, ...]:
        """The reached entities, ordered by hop distance, then name."""
        return tuple(sorted(self.hops, key=lambda name: (self.hops[name], name)))


@dataclass(frozen=True)
class InstanceRecord:
    """One logged execution of a template (the instance layer).

    Attributes:
        name: The instance entity, e.g. ``Pour_Coffee_a_i3K9xQ.t``.
        template: The template it executes.
        timestamp: ISO-8601 time of the execution (UTC).
        parameters: Execution parameters (poses, seeds, ...).
        outcome: The result (``success`` and, on failure, ``failure_reason``, ...).
        actions: The instance actions, in execution order, each mapped to a template action.
    """

    name: str
    template: str
    timestamp: str
    parameters: Mapping[str, PropertyValue]
    outcome: Mapping[str, PropertyValue]
    actions: tuple[str, ...]


@dataclass(frozen=True)
class KBStats:
    """Counts of a knowledge base."""

    entities: int
    triples: int
    by_layer: Mapping[str, int]
    by_ktype: Mapping[str, int]
    by_relation: Mapping[str, int]

    def as_dict(self) -> dict[str, object]:
        """A JSON-serialisable form."""
        return {
            "entities": self.entities,
            "triples": self.triples,
            "by_layer": dict(self.by_layer),
            "by_knowledge_type": dict(self.by_ktype),
            "by_relation": dict(self.by_relation),
        }


#: Prefix of instance property keys that hold execution parameters and outcome fields.
PARAM_PREFIX = "param."
OUTCOME_PREFIX = "outcome."


def instance_identifier(template: str, timestamp: str, ordinal: int) -> str:
    """A deterministic 6-character identifier for the ``ordinal``-th instance of a template."""
    digest = hashlib.sha256(f"{template}|{timestamp}|{ordinal}".encode()).hexdigest()
    alphabet = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
    number = int(digest, 16)
    chars = []
    for _ in range(6):
        number, index = divmod(number, len(alphabet))
        chars.append(alphabet[index])
    return "".join(chars)


def utc_now() -> str:
    """The current UTC time as an ISO-8601 string with microseconds."""
    return datetime.now(UTC).isoformat(timespec="microseconds")


class KnowledgeBase(ABC):
    """The knowledge-base interface: one set of methods, several backends.

    Subclasses implement the storage primitives (:meth:`add`, :meth:`get_entity`, the
    queries); the instance layer and the action sequence are built on them here so that every
    backend logs and orders the same way. Backends may override any query with a faster
    native form, provided the answer is the same.
    """

    # ----------------------------------------------------------------- writes
    @abstractmethod
    def add(self, entities: Iterable[Entity] = (), triples: Iterable[Triple] = ()) -> None:
        """Add entities and triples in one all-or-nothing write.

        An entity already present must have the same layer and knowledge type; its
        properties are updated and a non-empty description replaces the old one. A triple
        already present is ignored (the store holds a set of triples). Every triple's ends
        must exist after the write and its relation must be known to the schema.

        Args:
            entities: Entities to add or update.
            triples: Triples to add.

        Raises:
            StoreError: If any entity or triple is invalid; nothing is written then.
        """

    def add_entities(self, entities: Iterable[Entity]) -> None:
        """Add or update entities (see :meth:`add`)."""
        self.add(entities=entities)

    def add_triples(self, triples: Iterable[Triple]) -> None:
        """Add triples between existing entities (see :meth:`add`)."""
        self.add(triples=triples)

    def close(self) -> None:  # noqa: B027 - optional hook, most backends need nothing
        """Release the backend's resources (connections, files)."""

    def __enter__(self) -> KnowledgeBase:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --------------------------------------------------------------- entities
    @abstractmethod
    def has_entity(self, name: str) -> bool:
        """Whether the store holds an entity of that name."""

    @abstractmethod
    def get_entity(self, name: str) -> Entity:
        """Return an entity.

        Raises:
            UnknownEntityError: If there is none of that name.
        """

    @abstractmethod
    def entities(
        self, layer: Layer | None = None, ktype: KnowledgeType | None = None
    ) -> list[Entity]:
        """Return the entities, optionally of one layer and/or knowledge type, sorted by name."""

    @abstractmethod
    def triples(self, relation: str | None = None) -> list[Triple]:
        """Return the triples, optionally of one relation, sorted."""

    @abstractmethod
    def stats(self) -> KBStats:
        """Return counts per layer, knowledge type and relation."""

    # ---------------------------------------------------------------- queries
    @abstractmethod
    def neighbours(
        self, name: str, relation: str | None = None, direction: Direction = "out"
    ) -> list[str]:
        """Return the distinct neighbours of an entity, sorted.

        Args:
            name: The entity.
            relation: Only edges of this relation, or all relations.
            direction: ``out`` (name is the head), ``in`` (name is the tail) or ``both``.

        Raises:
            UnknownEntityError: If the entity is unknown.
            StoreError: If the relation or direction is unknown.
        """

    def follow(self, name: str, relations: Sequence[str]) -> list[str]:
        """Return the entities reached from ``name`` along a relation path (out-edges), sorted.

        This is the path query of the query benchmark: ``follow("Make_Coffee_a.t",
        ["start", "next", "object"])`` gives the object of the second action.

        Raises:
            UnknownEntityError: If the start entity is unknown.
            StoreError: If a relation is unknown.
        """
        self.get_entity(name)
        for relation in relations:
            check_relation(relation)
        frontier = {name}
        for relation in relations:
            frontier = {t for node in frontier for t in self.neighbours(node, relation)}
        return sorted(frontier)

    @abstractmethod
    def k_hop(self, name: str, k: int, direction: Direction = "both") -> Subgraph:
        """Return the entities within ``k`` hops of ``name`` and the triples among them.

        Args:
            name: The center entity.
            k: The number of hops (0 gives the entity alone).
            direction: Which edges to follow (``both`` ignores their direction).
        """

    @abstractmethod
    def shortest_path(self, source: str, target: str, directed: bool = False) -> list[str] | None:
        """Return a shortest path from ``source`` to ``target`` as a list of entity names.

        Among several shortest paths the lexicographically smallest sequence of names is
        returned, so that every backend gives the same path. ``None`` if there is no path.

        Args:
            source: Start entity.
            target: End entity.
            directed: Follow edges only from head to tail; otherwise in both directions.
        """

    def shortest_path_length(self, source: str, target: str, directed: bool = False) -> int | None:
        """Return the number of edges on a shortest path, or ``None`` if there is none."""
        path = self.shortest_path(source, target, directed=directed)
        return None if path is None else len(path) - 1

    # ------------------------------------------------------ templates, actions
    def templates(self, concept: str) -> list[str]:
        """Return the templates of a task or skill, sorted.

        These are the template entities linked to ``concept`` by ``instanceof``, and the entity
        itself when it is a template that owns an action sequence (as SkillKG's tasks do).

        Raises:
            UnknownEntityError: If the concept is unknown.
            StoreError: If it is not a task or skill.
        """
        entity = self.get_entity(concept)
        if entity.layer not in (Layer.TASK, Layer.SKILL):
            raise StoreError(f"{concept!r} is a {entity.layer.value}, not a task or skill")
        found = {
            name
            for name in self.neighbours(concept, "instanceof", direction="in")
            if self.get_entity(name).ktype is KnowledgeType.TEMPLATE
        }
        if entity.ktype is KnowledgeType.TEMPLATE and self.neighbours(concept, "start"):
            found.add(concept)
        return sorted(found)

    def action_sequence(self, template: str) -> list[ActionStep]:
        r"""Return the ordered action sequence of a template or instance.

        The sequence starts at the ``start`` action and follows ``next`` edges among the
        actions the template ``contain``\\ s (a task may also contain sub-tasks, which are
        skipped), stopping at the ``end`` action or when no unvisited action follows. Where
        ``next`` branches, the smallest name is taken, so the answer is deterministic.

        Raises:
            UnknownEntityError: If the template is unknown.
            StoreError: If it has no ``start`` action.
        """
        self.get_entity(template)
        starts = self.neighbours(template, "start")
        if not starts:
            raise StoreError(f"{template!r} has no 'start' action: it is not a template")
        contained = set(self.neighbours(template, "contain")) | set(starts)
        ends = set(self.neighbours(template, "end"))
        order: list[str] = []
        current: str | None = starts[0]
        while current is not None and current not in order:
            order.append(current)
            if current in ends:
                break
            following = [
                name
                for name in self.neighbours(current, "next")
                if name in contained and name not in order
            ]
            current = following[0] if following else None
        return [self.action_step(name) for name in order]

    def action_step(self, action: str) -> ActionStep:
        """Describe one action: its concept, subject, object and object complements."""
        out = self.out_edges(action)
        concepts = sorted(t for r, t in out if r == "instanceof")
        subjects = sorted(t for r, t in out if r == "subject")
        objects = sorted(t for r, t in out if r == "object")
        complements = tuple(sorted((r, t) for r, t in out if r in COMPLEMENT_RELATIONS))
        parsed = parse_name(action)
        concept = concepts[0] if concepts else parsed.concept
        return ActionStep(
            name=action,
            concept=concept,
            subject=subjects[0] if subjects else None,
            object=objects[0] if objects else None,
            complements=complements,
        )

    @abstractmethod
    def out_edges(self, name: str) -> list[tuple[str, str]]:
        """Return ``(relation, tail)`` pairs of the edges leaving ``name``, sorted."""

    # --------------------------------------------------------------- instances
    def add_instance(
        self,
        template: str,
        parameters: Mapping[str, PropertyValue],
        outcome: Mapping[str, PropertyValue],
        timestamp: str | None = None,
    ) -> InstanceRecord:
        """Log one execution of a template in the instance layer.

        Creates an instance entity (knowledge type ``instance``, same layer as the template)
        linked to the template by ``instanceof`` and holding the parameters and outcome as
        properties (``param.*``, ``outcome.*``), and one instance action per template action,
        each linked to its template action by ``executes`` and carrying the template action's
        subject, object, complements and order. Everything is written in one all-or-nothing
        write.

        Args:
            template: The executed template.
            parameters: Execution parameters.
            outcome: The outcome, e.g. ``{"success": True}``.
            timestamp: ISO-8601 time; now (UTC) when omitted.

        Returns:
            The logged instance.

        Raises:
            UnknownEntityError: If the template is unknown.
            StoreError: If it is not a template or a value cannot be stored.
        """
        entity = self.get_entity(template)
        if entity.ktype is not KnowledgeType.TEMPLATE:
            raise StoreError(f"{template!r} is a {entity.ktype.value}, not a template")
        steps = self.action_sequence(template)
        timestamp = timestamp or utc_now()
        ordinal = len(self.neighbours(template, "instanceof", direction="in"))
        ident = instance_identifier(template, timestamp, ordinal)
        parsed = parse_name(template)
        name = f"{parsed.stem}_{ident}.{parsed.suffix}"
        properties: dict[str, PropertyValue] = {"timestamp": timestamp}
        properties |= {PARAM_PREFIX + k: v for k, v in parameters.items()}
        properties |= {OUTCOME_PREFIX + k: v for k, v in outcome.items()}
        entities = [Entity(name, entity.layer, KnowledgeType.INSTANCE, "", properties)]
        triples = [Triple(name, "instanceof", template)]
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
            triples += [
                Triple(name, "start", action_names[0]),
                Triple(name, "end", action_names[-1]),
            ]
            triples += [Triple(a, "next", b) for a, b in itertools.pairwise(action_names)]
        self.add(entities, triples)
        return self._record(name)

    def instances(self, template: str) -> list[InstanceRecord]:
        """Return the logged executions of a template, oldest first (ties by name).

        Raises:
            UnknownEntityError: If the template is unknown.
        """
        self.get_entity(template)
        names = [
            name
            for name in self.neighbours(template, "instanceof", direction="in")
            if self.get_entity(name).ktype is KnowledgeType.INSTANCE
        ]
        records = [self._record(name) for name in names]
        return sorted(records, key=lambda record: (record.timestamp, record.name))

    def _record(self, name: str) -> InstanceRecord:
        entity = self.get_entity(name)
        props = entity.properties
        templates = self.neighbours(name, "instanceof")
        starts = self.neighbours(name, "start")
        actions = tuple(step.name for step in self.action_sequence(name)) if starts else ()
        return InstanceRecord(
            name=name,
            template=templates[0] if templates else "",
            timestamp=str(props.get("timestamp", "")),
            parameters={
                k[len(PARAM_PREFIX) :]: v for k, v in props.items() if k.startswith(PARAM_PREFIX)
            },
            outcome={
                k[len(OUTCOME_PREFIX) :]: v
                for k, v in props.items()
                if k.startswith(OUTCOME_PREFIX)
            },
            actions=actions,
        )


def validate_batch(
    kb: KnowledgeBase, entities: Sequence[Entity], triples: Sequence[Triple]
) -> None:
    """Check a write batch against the schema and the store's current content.

    Backends call this before they write anything, so that a bad batch leaves the store
    unchanged.

    Raises:
        StoreError: Naming the first problem found.
    """
    batch: dict[str, Entity] = {}
    for entity in entities:
        if not isinstance(entity, Entity):
            raise StoreError(f"expected an Entity, got {type(entity).__name__}: {entity!r}")
        previous = batch.get(entity.name)
        if previous is None and kb.has_entity(entity.name):
            previous = kb.get_entity(entity.name)
        if previous is not None and (
            previous.layer is not entity.layer or previous.ktype is not entity.ktype
        ):
            raise StoreError(
                f"entity {entity.name!r} exists as {previous.layer.value}/"
                f"{previous.ktype.value}; cannot re-add it as "
                f"{entity.layer.value}/{entity.ktype.value}"
            )
        batch[entity.name] = entity
    for triple in triples:
        if not isinstance(triple, Triple):
            raise StoreError(f"expected a Triple, got {type(triple).__name__}: {triple!r}")
        try:
            check_relation(triple.relation)
        except ValueError as error:
            raise StoreError(f"triple {triple}: {error}") from None
        for end in (triple.head, triple.tail):
            if end not in batch and not kb.has_entity(end):
                raise StoreError(
                    f"triple ({triple.head}, {triple.relation}, {triple.tail}): "
                    f"entity {end!r} does not exist; add it first or in the same write"
                )


def merged(previous: Entity | None, entity: Entity) -> Entity:
    """The entity as stored after ``entity`` is written over ``previous``."""
    if previous is None:
        return entity
    return Entity(
        name=entity.name,
        layer=entity.layer,
        ktype=entity.ktype,
        description=entity.description or previous.description,
        properties={**previous.properties, **entity.properties},
    )


def check_direction(direction: str) -> None:
    """Raise :class:`StoreError` unless ``direction`` is ``out``, ``in`` or ``both``."""
    if direction not in DIRECTIONS:
        raise StoreError(f"unknown direction {direction!r}; use one of {', '.join(DIRECTIONS)}")


def json_value(value: object) -> PropertyValue:
    """Turn an arbitrary JSON-like value into a storable property (nested ones as JSON text)."""
    if isinstance(value, (str, int, float, bool)):
        return value
    if isinstance(value, (list, tuple)) and all(isinstance(v, (int, float)) for v in value):
        return (
            [float(v) for v in value] if any(isinstance(v, float) for v in value) else list(value)
        )
    return json.dumps(value, sort_keys=True)
