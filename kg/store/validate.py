"""Checking a write batch before anything is written (every backend calls this first)."""

from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence
from typing import Protocol

from kg.errors import EntityExistsError, StoreError
from kg.schema import check_relation
from kg.store.records import Entity, Triple


class EntityLookup(Protocol):
    """What :func:`validate_batch` needs of a store: two look-ups by name."""

    def has_entity(self, name: str) -> bool:
        """Whether the store holds an entity of that name."""
        ...

    def get_entity(self, name: str) -> Entity:
        """The stored entity of that name."""
        ...


class KnownEntities:
    """The stored entities a batch names, fetched by a backend inside its write transaction."""

    def __init__(self, found: Mapping[str, Entity]) -> None:
        self._found = found

    def has_entity(self, name: str) -> bool:
        """Whether the entity was found."""
        return name in self._found

    def get_entity(self, name: str) -> Entity:
        """The entity found under that name."""
        return self._found[name]


def batch_names(entities: Sequence[object], triples: Sequence[object]) -> set[str]:
    """Every entity name a batch mentions (its entities and its triples' ends)."""
    names = {e.name for e in entities if isinstance(e, Entity)}
    names |= {n for t in triples if isinstance(t, Triple) for n in (t.head, t.tail)}
    return names


def changes_existing(
    entities: Sequence[Entity], triples: Sequence[Triple], new: Collection[str]
) -> bool:
    """Whether a write may change what is stored, rather than only add new entities.

    A write whose entities are all new and whose triples all start at a new entity (logging
    an instance) cannot change an existing entity's properties or out-edges, hence no
    template's action sequence: such writes need no lock and keep cached sequences valid.
    """
    fresh = set(new)
    return any(e.name not in fresh for e in entities) or any(t.head not in fresh for t in triples)


def validate_batch(
    kb: EntityLookup,
    entities: Sequence[Entity],
    triples: Sequence[Triple],
    new: Collection[str] = (),
) -> None:
    """Check a write batch against the schema and the store's current content.

    Backends call this before they write anything, so that a bad batch leaves the store
    unchanged.

    Args:
        kb: The store (or the entities of it the batch names).
        entities: The entities to write.
        triples: The triples to write.
        new: Names of batch entities that must not exist yet (a logged instance).

    Raises:
        EntityExistsError: If an entity of ``new`` exists already.
        StoreError: Naming the first other problem found.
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
    for name in new:
        if name not in batch:
            raise StoreError(f"entity {name!r} must be new but is not in the batch")
        if kb.has_entity(name):
            raise EntityExistsError(name)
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
