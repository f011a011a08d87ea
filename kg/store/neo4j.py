"""The Neo4j backend: the knowledge-base interface over the official ``neo4j`` driver.

Every store lives in a *namespace* of one Neo4j database: its nodes carry ``ns = <namespace>``
and a composite uniqueness constraint on ``(ns, name)`` keeps names unique within it, so tests
and datasets can share a server (Neo4j community has a single user database). The graph model
(labels per layer and knowledge type, one relationship type per relation) is described in
:mod:`kg.store.neo4j_cypher`, which holds every query text.

Writes are all-or-nothing: :meth:`Neo4jStore.add` validates the batch, writes it in ``UNWIND``
batches and checks what it wrote, all inside one transaction, committed only at the end; a
failure anywhere rolls everything back. ``MERGE`` makes a repeated import a no-op. Writers
coexist: a write that may touch existing entities takes the namespace's lock first (so two
identical imports, or two first fills, run one after the other and the second finds the work
done), instance logging creates only new entities and runs without it, and the checks look at
the write's own entities and triples, never at the namespace's totals
(:mod:`kg.store.neo4j_write`). A deadlock Neo4j detects between writers is retried. Queries
return the same answers as :class:`~kg.store.memory.MemoryStore` (sorted in Python; breadth-first
searches expand level by level in the embedded store's order).

Settings (URI, user, password, database, timeout) are passed in or read by
:func:`kg.store.neo4j_settings.load_settings`; the store never looks at the test server.

Example:
    >>> kb = Neo4jStore(namespace="demo")  # doctest: +SKIP
    >>> kb.follow("Make_Coffee_a.t", ["start", "next", "object"])  # doctest: +SKIP
    ['coffee_a.o']
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterable, Sequence
from typing import Any

from kg.errors import SchemaError, StoreError, UnknownEntityError
from kg.schema import KnowledgeType, Layer, check_relation
from kg.store import neo4j_cypher as cypher
from kg.store.base import (
    Direction,
    Entity,
    KBStats,
    KnowledgeBase,
    Subgraph,
    Triple,
    check_direction,
)
from kg.store.neo4j_connection import (
    Neo4jAuthError,
    Neo4jClient,
    Neo4jConnectionError,
    ReadOnlyError,
)
from kg.store.neo4j_cypher import check_namespace
from kg.store.neo4j_settings import Neo4jSettings, Neo4jSettingsError, load_settings
from kg.store.neo4j_write import ImportSummary, write_batches
from kg.store.search import level_hops, level_shortest_path
from kg.store.validate import changes_existing

__all__ = [
    "ImportSummary",
    "Neo4jAuthError",
    "Neo4jConnectionError",
    "Neo4jSettings",
    "Neo4jSettingsError",
    "Neo4jStore",
    "ReadOnlyError",
]

DEFAULT_NAMESPACE = "default"
DEFAULT_BATCH_SIZE = 2000


class Neo4jStore(Neo4jClient, KnowledgeBase):
    """A knowledge base in a Neo4j database (one namespace of it).

    Args:
        uri: Bolt URI; settings not given here come from
            :func:`~kg.store.neo4j_settings.load_settings` (``SKILLKG_NEO4J_*`` variables, the
            test server's connection file, defaults).
        user: User name.
        password: Password.
        database: Database name; the server's home database when omitted.
        namespace: Which store of the database this is (default ``"default"``).
        connect_timeout_s: Seconds to wait for the server before giving up.
        batch_size: Rows per ``UNWIND`` batch of a write.
        create_schema: Create the uniqueness constraints and the name index if missing.
        settings: All connection settings at once (then ``uri`` ... ``connect_timeout_s``
            must not be given).

    Raises:
        Neo4jSettingsError: If no password is given or configured (says where to set it).
        Neo4jAuthError: If the server refuses the credentials.
        Neo4jConnectionError: If no server answers within ``connect_timeout_s``.
        StoreError: If the database does not exist or the schema cannot be created.
    """

    def __init__(
        self,
        uri: str | None = None,
        user: str | None = None,
        password: str | None = None,
        database: str | None = None,
        namespace: str | None = None,
        connect_timeout_s: float | None = None,
        batch_size: int = DEFAULT_BATCH_SIZE,
        create_schema: bool = True,
        settings: Neo4jSettings | None = None,
    ) -> None:
        if settings is None:
            settings = load_settings(uri, user, password, database, connect_timeout_s)
        elif any(v is not None for v in (uri, user, password, database, connect_timeout_s)):
            raise StoreError("give either settings or uri/user/password/database/timeout")
        check_namespace(namespace)
        if batch_size < 1:
            raise StoreError(f"batch_size must be >= 1, got {batch_size}")
        super().__init__(settings, namespace or DEFAULT_NAMESPACE, batch_size, create_schema)

    def __repr__(self) -> str:
        return (
            f"Neo4jStore(uri={self.uri!r}, database={self.database!r}, "
            f"namespace={self.namespace!r})"
        )

    @classmethod
    def from_knowledge_base(
        cls, source: KnowledgeBase, replace: bool = True, **kwargs: Any
    ) -> Neo4jStore:
        """Copy a store into a Neo4j namespace (emptied first unless ``replace`` is false).

        Args:
            source: The store to copy (e.g. a loaded :class:`~kg.store.memory.MemoryStore`).
            replace: Delete what the namespace held before (in the same transaction).
            **kwargs: :class:`Neo4jStore` arguments (``namespace``, ``uri``, ...).
        """
        store = cls(**kwargs)
        try:
            store.import_batches(source.entities(), source.triples(), replace=replace)
        except BaseException:
            store.close()
            raise
        return store

    # ----------------------------------------------------------------- writes
    def add(
        self,
        entities: Iterable[Entity] = (),
        triples: Iterable[Triple] = (),
        *,
        new: Collection[str] = (),
    ) -> None:
        """Add entities and triples in one all-or-nothing transaction (see the interface).

        A write that only adds new entities and triples from them (logging an instance) runs
        without the namespace lock; any other takes it.
        """
        entities, triples = list(entities), list(triples)
        typed = all(isinstance(e, Entity) for e in entities)
        typed = typed and all(isinstance(t, Triple) for t in triples)
        lock = not typed or changes_existing(entities, triples, new)
        self._write(lambda tx: self._write_in(tx, entities, triples, new=new, lock=lock))

    def import_batches(
        self,
        entities: Iterable[Entity] = (),
        triples: Iterable[Triple] = (),
        replace: bool = False,
        progress: Callable[[int], None] | None = None,
    ) -> ImportSummary:
        """Write entities and triples in batches inside ONE transaction, checking each batch.

        The namespace's lock is taken first: concurrent imports into one namespace run one
        after the other (the second finds the work done and creates nothing).

        Args:
            entities: Entities to add or update.
            triples: Triples to add.
            replace: First delete everything the namespace holds (in the same transaction).
            progress: Called with the number of rows after each batch (e.g. a tqdm update).

        Returns:
            What the write did.

        Raises:
            StoreError: If the batch is invalid, a check of what was written fails,
                or the server fails; the transaction is rolled back then (and on any
                exception ``progress`` raises), so the namespace is unchanged.
        """
        entities, triples = list(entities), list(triples)
        return self._write(
            lambda tx: self._write_in(tx, entities, triples, replace=replace, progress=progress)
        )

    def fill_if_empty(self, entities: Iterable[Entity], triples: Iterable[Triple]) -> bool:
        """Fill an empty namespace under its lock; a concurrent second caller finds it full."""
        entities, triples = list(entities), list(triples)

        def work(tx: Any) -> bool:
            self._lock(tx)
            if tx.run(cypher.ANY_ENTITY, ns=self.namespace).single() is not None:
                return False
            self._write_in(tx, entities, triples, lock=False)
            return True

        return self._write(work)

    def clear(self) -> None:
        """Delete every entity and triple of this namespace, and its lock (one transaction)."""

        def work(tx: Any) -> None:
            self._lock(tx)
            tx.run(cypher.CLEAR, ns=self.namespace).consume()
            tx.run(cypher.DROP_LOCK, ns=self.namespace).consume()

        self._write(work)

    def _write_in(
        self,
        tx: Any,
        entities: list[Entity],
        triples: list[Triple],
        *,
        new: Collection[str] = (),
        replace: bool = False,
        progress: Callable[[int], None] | None = None,
        lock: bool = True,
    ) -> ImportSummary:
        if lock:
            self._lock(tx)
        return write_batches(
            tx, self.namespace, entities, triples, self.batch_size, replace, progress, new
        )

    def _lock(self, tx: Any) -> None:
        tx.run(cypher.LOCK_NAMESPACE, ns=self.namespace).consume()

    # --------------------------------------------------------------- entities
    def _generation(self) -> object | None:
        return self._read(cypher.GENERATION)[0]["generation"] or "none"

    def is_empty(self) -> bool:
        """Whether the namespace holds no entity."""
        return not self._read(cypher.ANY_ENTITY)

    def has_entity(self, name: str) -> bool:
        """Whether the namespace holds an entity of that name."""
        return bool(self._read(cypher.HAS_ENTITY, name=name)[0]["found"])

    def get_entity(self, name: str) -> Entity:
        """Return an entity, or raise :class:`UnknownEntityError`."""
        rows = self._read(cypher.GET_ENTITY, name=name)
        if not rows:
            raise UnknownEntityError(name)
        return cypher.entity_from_node(rows[0]["props"])

    def entities(
        self, layer: Layer | None = None, ktype: KnowledgeType | None = None
    ) -> list[Entity]:
        """Return the entities, optionally of one layer and/or knowledge type, sorted."""
        rows = self._read(
            cypher.LIST_ENTITIES,
            layer=None if layer is None else Layer(layer).value,
            ktype=None if ktype is None else KnowledgeType(ktype).value,
        )
        return sorted((cypher.entity_from_node(row["props"]) for row in rows), key=lambda e: e.name)

    def triples(self, relation: str | None = None) -> list[Triple]:
        """Return the triples, optionally of one relation, sorted."""
        if relation is not None:
            check_relation(relation)
        rows = self._read(cypher.list_triples(relation))
        return sorted(Triple(row["head"], row["relation"], row["tail"]) for row in rows)

    def stats(self) -> KBStats:
        """Return counts per layer, knowledge type and relation."""
        kinds = [(r["layer"], r["ktype"], r["c"]) for r in self._read(cypher.COUNT_BY_TYPE)]
        relations = {row["relation"]: row["c"] for row in self._read(cypher.COUNT_BY_RELATION)}
        return KBStats.count(kinds, relations)

    # ---------------------------------------------------------------- queries
    def neighbours(
        self, name: str, relation: str | None = None, direction: Direction = "out"
    ) -> list[str]:
        """Return the distinct neighbours of an entity, sorted (see the interface)."""
        self._check_arguments(name, lambda: _check_query(relation, direction))
        rows = self._read(cypher.neighbours(relation, direction), name=name)
        if not rows:
            raise UnknownEntityError(name)
        return sorted(set(rows[0]["names"]))

    def out_edges(self, name: str) -> list[tuple[str, str]]:
        """Return ``(relation, tail)`` pairs of the edges leaving ``name``, sorted."""
        rows = self._read(cypher.OUT_EDGES, name=name)
        if not rows:
            raise UnknownEntityError(name)
        return sorted((relation, tail) for relation, tail in rows[0]["edges"])

    def follow(self, name: str, relations: Sequence[str]) -> list[str]:
        """Return the entities reached along a relation path, in one Cypher query, sorted."""
        relations = tuple(relations)
        self._check_arguments(name, lambda: [check_relation(r) for r in relations])
        if not relations:
            if not self.has_entity(name):
                raise UnknownEntityError(name)
            return [name]
        types = [cypher.REL_TYPES[relation] for relation in relations]
        rows = self._read(cypher.follow(len(relations)), name=name, types=types)
        if not rows:
            raise UnknownEntityError(name)
        return sorted(rows[0]["names"])

    def k_hop(
        self, name: str, k: int, direction: Direction = "both", instances: bool = True
    ) -> Subgraph:
        """Return the entities within ``k`` hops of ``name`` and the triples among them.

        Out-hops are one ``ANY SHORTEST`` query (out-neighbourhoods of these graphs are
        small); ``in`` and ``both`` reach the hubs, where a breadth-first search with one
        query per level moves less data (and where ``instances=False`` filters each level).
        The triples among the entities are one more query.
        """
        self._check_arguments(name, lambda: _check_k(k, direction))
        if direction == "out" and k > 0 and instances:
            rows = self._read(cypher.reach_out(k), name=name)
            if not rows:
                raise UnknownEntityError(name)
            hops = {reached: hop for reached, hop in rows[0]["reached"]}
            hops[name] = 0
        else:
            if not self.has_entity(name):
                raise UnknownEntityError(name)
            hops = level_hops(name, k, lambda nodes: self._adjacency(nodes, direction, instances))
        triples = set()
        for chunk in cypher.chunks(list(hops), 10 * self.batch_size):
            for row in self._read(cypher.OUT_EDGES_OF, names=list(chunk)):
                triples |= {Triple(row["name"], r, t) for r, t in row["edges"] if t in hops}
        return Subgraph(center=name, hops=hops, triples=tuple(sorted(triples)))

    def shortest_path(self, source: str, target: str, directed: bool = False) -> list[str] | None:
        """Return the lexicographically smallest shortest path, or ``None`` (see the interface).

        Breadth-first search, one query per level; each level is expanded in the embedded
        store's order (frontier in path order, neighbours by name), so the first path found
        is the smallest.
        """
        for name in (source, target):
            if not self.has_entity(name):
                raise UnknownEntityError(name)
        direction: Direction = "out" if directed else "both"
        return level_shortest_path(source, target, lambda nodes: self._adjacency(nodes, direction))

    # ---------------------------------------------------------------- helpers
    def _adjacency(
        self, names: Sequence[str], direction: Direction, instances: bool = True
    ) -> dict[str, list[str]]:
        """Sorted distinct neighbours of each name, in the order of ``names``."""
        found: dict[str, list[str]] = {}
        for chunk in cypher.chunks(list(names), 10 * self.batch_size):
            for row in self._read(cypher.adjacency(direction, instances), names=list(chunk)):
                found[row["name"]] = sorted(set(row["names"]))
        return {name: found.get(name, []) for name in names}

    def _check_arguments(self, name: str, check: Callable[[], object]) -> None:
        """Run argument checks; an unknown entity is reported before a bad argument."""
        try:
            check()
        except (StoreError, SchemaError):
            if not self.has_entity(name):
                raise UnknownEntityError(name) from None
            raise


def _check_query(relation: str | None, direction: str) -> None:
    check_direction(direction)
    if relation is not None:
        check_relation(relation)


def _check_k(k: int, direction: str) -> None:
    check_direction(direction)
    if isinstance(k, bool) or not isinstance(k, int) or k < 0:
        raise StoreError(f"k must be an integer >= 0, got {k!r}")
