"""The embedded, in-process knowledge-base backend (the default: no server needed).

Adjacency is kept as ``name -> relation -> list of neighbours`` in both directions, so that a
neighbour lookup is two dictionary look-ups and a path query of depth ``d`` is ``d`` rounds of
look-ups over the frontier. Neighbours that are instances (logged executions) are kept apart
from the others, in lists appended to in O(1): an ontology node such as ``pour.a`` gains an
edge from every logged action, and a walk that leaves the instance layer out
(``k_hop(..., instances=False)``) never touches them. The other lists stay sorted.
"""

from __future__ import annotations

import bisect
from collections import Counter, deque
from collections.abc import Collection, Iterable, Iterator, Sequence

from kg.errors import StoreError, UnknownEntityError
from kg.schema import KnowledgeType, Layer, check_relation
from kg.store.base import (
    Direction,
    Entity,
    KBStats,
    KnowledgeBase,
    Subgraph,
    Triple,
    check_direction,
    merged,
)
from kg.store.search import bfs_hops, unwind_path
from kg.store.validate import changes_existing, validate_batch

_Adjacency = dict[str, dict[str, list[str]]]


class MemoryStore(KnowledgeBase):
    """A knowledge base held in Python dictionaries.

    Example:
        >>> from kg.store import Entity, MemoryStore, Triple
        >>> kb = MemoryStore()
        >>> kb.add([Entity.from_name("pour.a"), Entity.from_name("pour_AbC123.a")],
        ...        [Triple("pour_AbC123.a", "instanceof", "pour.a")])
        >>> kb.neighbours("pour_AbC123.a")
        ['pour.a']
    """

    def __init__(self) -> None:
        self._entities: dict[str, Entity] = {}
        self._out: _Adjacency = {}  # neighbours that are not instances (sorted lists)
        self._in: _Adjacency = {}
        self._out_i: _Adjacency = {}  # neighbours that are instances (in insertion order)
        self._in_i: _Adjacency = {}
        self._triples: set[Triple] = set()
        self._relation_counts: Counter[str] = Counter()
        self._version = 0  # bumped by every write that may change stored knowledge

    # ----------------------------------------------------------------- writes
    def add(
        self,
        entities: Iterable[Entity] = (),
        triples: Iterable[Triple] = (),
        *,
        new: Collection[str] = (),
    ) -> None:
        """Add entities and triples in one all-or-nothing write (see the interface)."""
        entities, triples = list(entities), list(triples)
        validate_batch(self, entities, triples, new=new)
        if changes_existing(entities, triples, new):
            self._version += 1
        for entity in entities:
            self._entities[entity.name] = merged(self._entities.get(entity.name), entity)
        stored, counts, kinds = self._triples, self._relation_counts, self._entities
        for triple in triples:
            if triple in stored:
                continue
            stored.add(triple)
            head, relation, tail = triple
            counts[relation] += 1
            if kinds[tail].ktype is KnowledgeType.INSTANCE:
                _append(self._out_i, head, relation, tail)
            else:
                _insert(self._out, head, relation, tail)
            if kinds[head].ktype is KnowledgeType.INSTANCE:
                _append(self._in_i, tail, relation, head)
            else:
                _insert(self._in, tail, relation, head)

    def is_empty(self) -> bool:
        """Whether the store holds no entity."""
        return not self._entities

    def _generation(self) -> object | None:
        return self._version

    # --------------------------------------------------------------- entities
    def has_entity(self, name: str) -> bool:
        """Whether the store holds an entity of that name."""
        return name in self._entities

    def get_entity(self, name: str) -> Entity:
        """Return an entity, or raise :class:`UnknownEntityError`."""
        try:
            return self._entities[name]
        except KeyError:
            raise UnknownEntityError(name) from None

    def entities(
        self, layer: Layer | None = None, ktype: KnowledgeType | None = None
    ) -> list[Entity]:
        """Return the entities, optionally of one layer and/or knowledge type, sorted."""
        return [
            entity
            for name, entity in sorted(self._entities.items())
            if (layer is None or entity.layer is layer) and (ktype is None or entity.ktype is ktype)
        ]

    def triples(self, relation: str | None = None) -> list[Triple]:
        """Return the triples, optionally of one relation, sorted."""
        if relation is not None:
            check_relation(relation)
            return sorted(t for t in self._triples if t.relation == relation)
        return sorted(self._triples)

    def stats(self) -> KBStats:
        """Return counts per layer, knowledge type and relation."""
        kinds = Counter((e.layer.value, e.ktype.value) for e in self._entities.values())
        return KBStats.count(((*kind, n) for kind, n in kinds.items()), self._relation_counts)

    # ---------------------------------------------------------------- queries
    def neighbours(
        self, name: str, relation: str | None = None, direction: Direction = "out"
    ) -> list[str]:
        """Return the distinct neighbours of an entity, sorted (see the interface)."""
        if name not in self._entities:
            raise UnknownEntityError(name)
        check_direction(direction)
        if relation is not None:
            check_relation(relation)
        found: set[str] = set()
        for adjacency in self._maps(direction, instances=True):
            found.update(_lookup(adjacency, name, relation))
        return sorted(found)

    def out_edges(self, name: str) -> list[tuple[str, str]]:
        """Return ``(relation, tail)`` pairs of the edges leaving ``name``, sorted."""
        if name not in self._entities:
            raise UnknownEntityError(name)
        return sorted(
            (relation, tail)
            for adjacency in (self._out, self._out_i)
            for relation, tails in adjacency.get(name, {}).items()
            for tail in tails
        )

    def follow(self, name: str, relations: Sequence[str]) -> list[str]:
        """Return the entities reached from ``name`` along a relation path (out-edges), sorted.

        This is the path query of the query benchmark: ``follow("Make_Coffee_a.t",
        ["start", "next", "object"])`` gives the object of the second action.

        Raises:
            UnknownEntityError: If the start entity is unknown.
            StoreError: If a relation is unknown.
        """
        if name not in self._entities:
            raise UnknownEntityError(name)
        for relation in relations:
            check_relation(relation)
        frontier = {name}
        for relation in relations:
            following: set[str] = set()
            for node in frontier:
                following.update(self._out.get(node, {}).get(relation, ()))
                following.update(self._out_i.get(node, {}).get(relation, ()))
            frontier = following
            if not frontier:
                break
        return sorted(frontier)

    def k_hop(
        self, name: str, k: int, direction: Direction = "both", instances: bool = True
    ) -> Subgraph:
        """Return the entities within ``k`` hops of ``name`` and the triples among them."""
        if name not in self._entities:
            raise UnknownEntityError(name)
        check_direction(direction)
        if k < 0:
            raise StoreError(f"k must be >= 0, got {k}")
        hops = bfs_hops(name, k, lambda node: self._adjacent(node, direction, instances))
        triples = [
            Triple(head, relation, tail)
            for head in hops
            for adjacency in (self._out, self._out_i)
            for relation, tails in adjacency.get(head, {}).items()
            for tail in tails
            if tail in hops
        ]
        return Subgraph(center=name, hops=hops, triples=tuple(sorted(triples)))

    def shortest_path(self, source: str, target: str, directed: bool = False) -> list[str] | None:
        """Return the lexicographically smallest shortest path, or ``None`` (see the interface).

        Breadth-first search that expands each frontier in path order and each node's
        neighbours in name order finds, for every node, the smallest shortest path first.
        """
        for name in (source, target):
            if name not in self._entities:
                raise UnknownEntityError(name)
        if source == target:
            return [source]
        direction: Direction = "out" if directed else "both"
        parent: dict[str, str | None] = {source: None}
        queue = deque([source])
        while queue:
            node = queue.popleft()
            for neighbour in self._sorted_adjacent(node, direction):
                if neighbour in parent:
                    continue
                parent[neighbour] = node
                if neighbour == target:
                    return unwind_path(parent, target)
                queue.append(neighbour)
        return None

    # ---------------------------------------------------------------- helpers
    def _maps(self, direction: Direction, instances: bool) -> Iterator[_Adjacency]:
        if direction in ("out", "both"):
            yield self._out
            if instances:
                yield self._out_i
        if direction in ("in", "both"):
            yield self._in
            if instances:
                yield self._in_i

    def _adjacent(self, name: str, direction: Direction, instances: bool = True) -> Iterable[str]:
        for adjacency in self._maps(direction, instances):
            for others in adjacency.get(name, {}).values():
                yield from others

    def _sorted_adjacent(self, name: str, direction: Direction) -> list[str]:
        return sorted(set(self._adjacent(name, direction)))


def _insert(adjacency: _Adjacency, node: str, relation: str, other: str) -> None:
    bucket = adjacency.setdefault(node, {}).setdefault(relation, [])
    bisect.insort(bucket, other)


def _append(adjacency: _Adjacency, node: str, relation: str, other: str) -> None:
    by_relation = adjacency.get(node)
    if by_relation is None:
        by_relation = adjacency[node] = {}
    bucket = by_relation.get(relation)
    if bucket is None:
        by_relation[relation] = [other]
    else:
        bucket.append(other)


def _lookup(adjacency: _Adjacency, node: str, relation: str | None) -> Iterable[str]:
    by_relation = adjacency.get(node, {})
    if relation is not None:
        return by_relation.get(relation, ())
    return (other for others in by_relation.values() for other in others)
