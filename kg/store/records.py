"""The records a knowledge base holds and answers with: entities, triples, action steps, ...

:class:`Entity` (a typed node), :class:`Triple` (a directed, labelled edge), :class:`ActionStep`
(one step of a template's action sequence), :class:`Subgraph`, :class:`InstanceRecord` (a
logged execution) and :class:`KBStats`, with the small helpers the backends share. The
interface itself is :class:`kg.store.base.KnowledgeBase`, which re-exports these names.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from typing import Literal, NamedTuple, Union

from kg.errors import StoreError
from kg.schema import (
    KnowledgeType,
    Layer,
    default_knowledge_type,
    layer_of,
    parse_name,
)

#: A property value a backend can hold (Neo4j's property types, less temporal and spatial).
Scalar = Union[str, int, float, bool]
PropertyValue = Union[Scalar, list[str], list[int], list[float], list[bool]]
Direction = Literal["out", "in", "both"]
DIRECTIONS: tuple[str, ...] = ("out", "in", "both")


#: Property value types stored as they are (exact types: the fast path of check_properties).
_SCALAR_TYPES = (str, int, float, bool)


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
        if type(key) is not str or not key or key == "name":
            _bad_key(key, owner)
        kind = type(value)
        if kind in _SCALAR_TYPES:  # the common case, checked without building lists
            if kind is float and not math.isfinite(value):  # type: ignore[arg-type]
                raise StoreError(f"{owner}: property {key!r} is not finite")
            checked[key] = value  # type: ignore[assignment]
            continue
        if kind is list and value and type(value[0]) in _SCALAR_TYPES:
            first = type(value[0])
            if all(type(item) is first for item in value) and (
                first is not float or all(math.isfinite(item) for item in value)
            ):
                checked[key] = list(value)
                continue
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
        checked[key] = list(value) if isinstance(value, list) else value  # type: ignore[assignment]
    return checked


def _bad_key(key: object, owner: str) -> None:
    if key == "name":
        raise StoreError(f"{owner}: 'name' is reserved and cannot be a property")
    raise StoreError(f"{owner}: property names must be non-empty strings, got {key!r}")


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


class Triple(NamedTuple):
    """A directed, labelled edge ``head --relation--> tail``.

    A named tuple: immutable, ordered by (head, relation, tail), and hashed and compared at C
    speed, which matters for a store that holds hundreds of thousands of them.
    """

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

    @classmethod
    def count(cls, kinds: Iterable[tuple[str, str, int]], relations: Mapping[str, int]) -> KBStats:
        """The statistics of a store from its counts, whatever the backend computed them with.

        Args:
            kinds: ``(layer, knowledge type, entities)`` rows (a pair may come more than once).
            relations: Triples per relation (relations counted 0 are left out).
        """
        layers = {layer.value: 0 for layer in Layer}
        ktypes = {ktype.value: 0 for ktype in KnowledgeType}
        for layer, ktype, number in kinds:
            layers[layer] += number
            ktypes[ktype] += number
        return cls(
            entities=sum(layers.values()),
            triples=sum(relations.values()),
            by_layer=layers,
            by_ktype=ktypes,
            by_relation=dict(sorted((r, c) for r, c in relations.items() if c)),
        )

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


def instance_identifier(template: str, timestamp: str, attempt: int) -> str:
    """A deterministic 6-character identifier of an instance (or instance action) name.

    Args:
        template: What the name belongs to (the template, or the instance of an action).
        timestamp: The execution's time (or, for an action, its template action).
        attempt: Which name to try (the next one after a name turned out to be taken).
    """
    digest = hashlib.blake2b(f"{template}|{timestamp}|{attempt}".encode(), digest_size=8)
    number = int.from_bytes(digest.digest(), "big")
    chars = []
    for _ in range(6):
        number, index = divmod(number, 62)
        chars.append(_BASE62[index])
    return "".join(chars)


_BASE62 = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"


def utc_now() -> str:
    """The current UTC time as an ISO-8601 string with microseconds."""
    return datetime.now(UTC).isoformat(timespec="microseconds")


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
