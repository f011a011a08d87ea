"""The Neo4j backend: the knowledge-base interface over the official ``neo4j`` driver.

Every store lives in a *namespace* of one Neo4j database: its nodes carry ``ns = <namespace>``
and a composite uniqueness constraint on ``(ns, name)`` keeps names unique within it, so tests
and datasets can share a server (Neo4j community has a single user database). The graph model
(labels per layer and knowledge type, one relationship type per relation) is described in
:mod:`kg.store.neo4j_cypher`, which holds every query text.

Writes are all-or-nothing: :meth:`Neo4jStore.add` validates the batch, writes it in ``UNWIND``
batches and checks the counts, all inside one transaction, committed only at the end; a
failure anywhere rolls everything back. ``MERGE`` makes a repeated import a no-op. Queries
return the same answers as :class:`~kg.store.memory.MemoryStore` (sorted in Python; breadth-first
searches expand level by level in the embedded store's order).

Example:
    >>> kb = Neo4jStore(namespace="demo")  # doctest: +SKIP
    >>> kb.follow("Make_Coffee_a.t", ["start", "next", "object"])  # doctest: +SKIP
    ['coffee_a.o']
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from typing import Any

from neo4j import READ_ACCESS, WRITE_ACCESS, Driver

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
    Neo4jConnectionError,
    ReadOnlyError,
    connect,
    driver_errors,
    ensure_schema,
    resolve_connection,
    run_query,
)
from kg.store.neo4j_write import ImportSummary, write_batches
from kg.store.search import unwind_path

__all__ = [
    "ImportSummary",
    "Neo4jAuthError",
    "Neo4jConnectionError",
    "Neo4jStore",
    "ReadOnlyError",
    "resolve_connection",
]

DEFAULT_NAMESPACE = "default"
DEFAULT_BATCH_SIZE = 2000


class Neo4jStore(KnowledgeBase):
    """A knowledge base in a Neo4j database (one namespace of it).

    Args:
        uri: Bolt URI. Missing settings come from ``SKILLKG_NEO4J_URI`` / ``_USER`` /
            ``_PASSWORD`` when the URI variable is set, else from the running dev server
            (:func:`~kg.store.neo4j_connection.resolve_connection`).
        user: User name.
        password: Password.
        database: Database name; the server's home database when omitted.
        namespace: Which store of the database this is (default ``"default"``).
        connect_timeout_s: Seconds to wait for the server before giving up.
        batch_size: Rows per ``UNWIND`` batch of a write.
        create_schema: Create the uniqueness constraint and name index if missing.

    Raises:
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
        connect_timeout_s: float = 5.0,
        batch_size: int = DEFAULT_BATCH_SIZE,
        create_schema: bool = True,
    ) -> None:
        self.uri, self.user, secret = resolve_connection(uri, user, password)
        if namespace is not None and (not isinstance(namespace, str) or not namespace):
            raise StoreError(f"namespace must be a non-empty string, got {namespace!r}")
        if batch_size < 1:
            raise StoreError(f"batch_size must be >= 1, got {batch_size}")
        self.namespace = namespace or DEFAULT_NAMESPACE
        self.batch_size = batch_size
        self.database = database or ""
        self._driver: Driver | None = connect(self.uri, self.user, secret, connect_timeout_s)
        try:
            with self._errors(), self._driver.session(database=database) as session:
                self.database = session.run("RETURN 1").consume().database or self.database
            if create_schema:
                self._ensure_schema()
        except BaseException:
            self.close()
            raise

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

    def close(self) -> None:
        """Close the driver (and its connections); the store cannot be used afterwards."""
        if self._driver is not None:
            self._driver.close()
            self._driver = None

    # ----------------------------------------------------------------- writes
    def add(self, entities: Iterable[Entity] = (), triples: Iterable[Triple] = ()) -> None:
        """Add entities and triples in one all-or-nothing transaction (see the interface)."""
        self.import_batches(entities, triples)

    def import_batches(
        self,
        entities: Iterable[Entity] = (),
        triples: Iterable[Triple] = (),
        replace: bool = False,
        progress: Callable[[int], None] | None = None,
    ) -> ImportSummary:
        """Write entities and triples in batches inside ONE transaction, then check the counts.

        Args:
            entities: Entities to add or update.
            triples: Triples to add.
            replace: First delete everything the namespace holds (in the same transaction).
            progress: Called with the number of rows after each batch (e.g. a tqdm update).

        Returns:
            What the write did.

        Raises:
            StoreError: If the batch is invalid, the counts after the write disagree with what
                was sent, or the server fails; the transaction is rolled back then (and on any
                exception ``progress`` raises), so the namespace is unchanged.
        """
        with self._transaction() as tx:
            summary = write_batches(
                tx,
                self.namespace,
                list(entities),
                list(triples),
                self.batch_size,
                replace,
                progress,
            )
            tx.commit()
        return summary

    def clear(self) -> None:
        """Delete every entity and triple of this namespace (one transaction)."""
        with self._transaction() as tx:
            tx.run(cypher.CLEAR, ns=self.namespace).consume()
            tx.commit()

    # --------------------------------------------------------------- entities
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
        layers = {layer.value: 0 for layer in Layer}
        ktypes = {ktype.value: 0 for ktype in KnowledgeType}
        for row in self._read(cypher.COUNT_BY_TYPE):
            layers[row["layer"]] += row["c"]
            ktypes[row["ktype"]] += row["c"]
        relations = {row["relation"]: row["c"] for row in self._read(cypher.COUNT_BY_RELATION)}
        return KBStats(
            entities=sum(layers.values()),
            triples=sum(relations.values()),
            by_layer=layers,
            by_ktype=ktypes,
            by_relation=dict(sorted((r, c) for r, c in relations.items() if c)),
        )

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

    def k_hop(self, name: str, k: int, direction: Direction = "both") -> Subgraph:
        """Return the entities within ``k`` hops of ``name`` and the triples among them.

        Out-hops are one ``ANY SHORTEST`` query (out-neighbourhoods of these graphs are
        small); ``in`` and ``both`` reach the hubs, where a breadth-first search with one
        query per level moves less data. The triples among the entities are one more query.
        """
        self._check_arguments(name, lambda: _check_k(k, direction))
        if direction == "out" and k > 0:
            rows = self._read(cypher.reach_out(k), name=name)
            if not rows:
                raise UnknownEntityError(name)
            hops = {reached: hop for reached, hop in rows[0]["reached"]}
            hops[name] = 0
        else:
            hops = self._levels(name, k, direction)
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
        if source == target:
            return [source]
        parent: dict[str, str | None] = {source: None}
        frontier = [source]
        while frontier:
            adjacent = self._adjacency(frontier, "out" if directed else "both")
            following = []
            for node in frontier:
                for neighbour in adjacent[node]:
                    if neighbour in parent:
                        continue
                    parent[neighbour] = node
                    if neighbour == target:
                        return unwind_path(parent, target)
                    following.append(neighbour)
            frontier = following
        return None

    # ---------------------------------------------------------------- helpers
    def run_cypher(
        self, query: str, parameters: Mapping[str, object] | None = None, write: bool = False
    ) -> tuple[list[str], list[dict[str, Any]]]:
        """Run a user's Cypher query; read-only unless ``write`` (the server refuses writes).

        Returns:
            The column names and the records (as dicts of driver values).

        Raises:
            ReadOnlyError: If the query writes and ``write`` is false.
            StoreError: If the server refuses the query.
        """
        with self._errors(), self._session(WRITE_ACCESS if write else READ_ACCESS) as session:
            return run_query(session, query, parameters, write)

    def _levels(self, name: str, k: int, direction: Direction) -> dict[str, int]:
        """Hop distances within ``k`` hops by breadth-first search, one query per level."""
        if not self.has_entity(name):
            raise UnknownEntityError(name)
        hops = {name: 0}
        frontier = [name]
        for depth in range(1, k + 1):
            adjacent = self._adjacency(frontier, direction)
            frontier = [n for node in adjacent for n in adjacent[node] if n not in hops]
            frontier = list(dict.fromkeys(frontier))
            hops |= dict.fromkeys(frontier, depth)
            if not frontier:
                break
        return hops

    def _adjacency(self, names: Sequence[str], direction: Direction) -> dict[str, list[str]]:
        """Sorted distinct neighbours of each name, in the order of ``names``."""
        found: dict[str, list[str]] = {}
        for chunk in cypher.chunks(list(names), 10 * self.batch_size):
            for row in self._read(cypher.adjacency(direction), names=list(chunk)):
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

    def _read(self, query: str, **params: object) -> list[Any]:
        with self._errors(), self._session(READ_ACCESS) as session:
            return list(session.run(query, params, ns=self.namespace))

    @contextmanager
    def _session(self, mode: str) -> Iterator[Any]:
        if self._driver is None:
            raise StoreError(f"{self!r} is closed")
        with self._driver.session(database=self.database or None, default_access_mode=mode) as s:
            yield s

    @contextmanager
    def _transaction(self) -> Iterator[Any]:
        with (
            self._errors(),
            self._session(WRITE_ACCESS) as session,
            session.begin_transaction() as tx,
        ):
            yield tx

    def _errors(self) -> Any:
        return driver_errors(self.uri, self.user)

    def _ensure_schema(self) -> None:
        with self._errors(), self._session(WRITE_ACCESS) as session:
            ensure_schema(session)


def _check_query(relation: str | None, direction: str) -> None:
    check_direction(direction)
    if relation is not None:
        check_relation(relation)


def _check_k(k: int, direction: str) -> None:
    check_direction(direction)
    if isinstance(k, bool) or not isinstance(k, int) or k < 0:
        raise StoreError(f"k must be an integer >= 0, got {k!r}")
