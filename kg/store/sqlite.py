"""The file backend: the embedded store kept in one SQLite file (``sqlite:///path/kb.sqlite``).

Nothing but the Python standard library: the knowledge sits in a file (tables in
:mod:`kg.store.sqlite_sql`), so it outlives the process, and several processes may use one
file at once (vector environments logging instances, a benchmark reading while a run logs).

* **All-or-nothing writes.** Every write is one transaction opened with ``BEGIN IMMEDIATE``:
  it takes the file's write lock first, validates the batch against what is stored *then*
  (:func:`kg.store.validate.validate_batch`), writes, and commits; any error rolls it back.
* **Writers that coexist.** Writers queue on the lock (up to ``busy_timeout_s``) instead of
  failing; readers never wait (write-ahead log), and each read sees the last committed write.
  :meth:`SqliteStore.fill_if_empty` checks and fills under the lock, so of several processes
  filling a new file exactly one writes and the others find it done.
* **Memory.** The process holds a page cache of ``cache_mib`` (default 2 MiB) whatever the
  file's size; logged instances do not grow it.

Answers equal the embedded store's (the contract suite runs over this backend too).

Example:
    >>> import tempfile, pathlib
    >>> from kg.store import Entity
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "kb.sqlite"
    >>> with SqliteStore(path) as kb:
    ...     kb.add([Entity.from_name("cup.o")])
    >>> SqliteStore(path).has_entity("cup.o")
    True
"""

from __future__ import annotations

import sqlite3
from collections.abc import Collection, Iterable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

from kg.errors import StoreError, UnknownEntityError
from kg.schema import KnowledgeType, Layer, check_relation
from kg.store import sqlite_sql as sql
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
from kg.store.search import level_hops, level_shortest_path
from kg.store.validate import KnownEntities, batch_names, changes_existing, validate_batch

#: Seconds a write waits for another process's write to finish.
DEFAULT_BUSY_TIMEOUT_S = 60.0
#: Page cache of one connection, MiB (SQLite's default size; the RSS it adds is bounded by it).
DEFAULT_CACHE_MIB = 2


class SqliteStore(KnowledgeBase):
    """A knowledge base in a SQLite file (created, with its tables, when missing).

    Args:
        path: The file. Its folder must exist.
        busy_timeout_s: Seconds a write waits for the write lock another process holds.
        cache_mib: Page cache of this connection, MiB.

    Raises:
        StoreError: If the folder is missing, the file is not a SQLite database, or it is one
            of another program (no SkillKG-Gym tables, but others).
    """

    def __init__(
        self,
        path: str | Path,
        busy_timeout_s: float = DEFAULT_BUSY_TIMEOUT_S,
        cache_mib: int = DEFAULT_CACHE_MIB,
    ) -> None:
        self.path = Path(path).expanduser()
        if not self.path.parent.is_dir():
            raise StoreError(
                f"cannot create the knowledge-base file {self.path}: folder "
                f"{self.path.parent} does not exist"
            )
        self.busy_timeout_s = busy_timeout_s
        self._conn: sqlite3.Connection | None = None
        try:
            self._conn = sqlite3.connect(self.path, timeout=busy_timeout_s, isolation_level=None)
            self._conn.execute("PRAGMA journal_mode = WAL")
            self._conn.execute("PRAGMA synchronous = NORMAL")
            self._conn.execute(f"PRAGMA cache_size = {-1024 * int(cache_mib)}")
            self._init_schema()
        except sqlite3.DatabaseError as error:
            self.close()
            raise StoreError(f"{self.path} is not a knowledge-base file: {error}") from None
        except BaseException:
            self.close()
            raise

    def __repr__(self) -> str:
        return f"SqliteStore({str(self.path)!r})"

    def close(self) -> None:
        """Close the file; the store cannot be used afterwards."""
        if self._conn is not None:
            self._conn.close()
            self._conn = None

    def _init_schema(self) -> None:
        with self._write() as cur:
            tables = {row[0] for row in cur.execute(sql.TABLES)}
            if tables and "kb_meta" not in tables:
                raise StoreError(
                    f"{self.path} is a SQLite database of another program (tables "
                    f"{', '.join(sorted(tables))}); give a new file for the knowledge base"
                )
            for statement in sql.SCHEMA:
                cur.execute(statement)
            meta = [("format", sql.FORMAT), ("version", sql.VERSION), ("generation", "0")]
            cur.executemany(sql.META_SET, meta)
            meta = dict(cur.execute(sql.META_GET).fetchall())
        if meta.get("format") != sql.FORMAT or meta.get("version") != sql.VERSION:
            raise StoreError(
                f"{self.path} holds format {meta.get('format')!r} version "
                f"{meta.get('version')!r}; this code reads {sql.FORMAT!r} version {sql.VERSION}"
            )

    # ----------------------------------------------------------------- writes
    def add(
        self,
        entities: Iterable[Entity] = (),
        triples: Iterable[Triple] = (),
        *,
        new: Collection[str] = (),
    ) -> None:
        """Add entities and triples in one all-or-nothing transaction (see the interface)."""
        entities, triples = list(entities), list(triples)
        with self._write() as cur:
            self._write_batch(cur, entities, triples, new)

    def fill_if_empty(self, entities: Iterable[Entity], triples: Iterable[Triple]) -> bool:
        """Fill an empty file in one transaction; the check holds the write lock too."""
        entities, triples = list(entities), list(triples)
        with self._write() as cur:
            if cur.execute(sql.ANY_ENTITY).fetchone() is not None:
                return False
            self._write_batch(cur, entities, triples, ())
        return True

    def _write_batch(
        self,
        cur: sqlite3.Cursor,
        entities: list[Entity],
        triples: list[Triple],
        new: Collection[str],
    ) -> None:
        kinds = self._kinds(cur, sorted(batch_names(entities, triples)))
        validate_batch(KnownEntities(kinds), entities, triples, new=new)
        batch = {e.name for e in entities}
        stored = self._fetch(cur, sorted(batch & set(kinds)))  # what the batch merges into
        final: dict[str, Entity] = {}
        for entity in entities:
            final[entity.name] = merged(final.get(entity.name) or stored.get(entity.name), entity)
        cur.executemany(sql.UPSERT_ENTITY, [sql.entity_row(e) for e in final.values()])
        instance = {n: e.ktype is KnowledgeType.INSTANCE for n, e in (kinds | final).items()}
        rows = [
            (t.head, t.relation, t.tail, instance[t.head], instance[t.tail])
            for t in dict.fromkeys(triples)
        ]
        cur.executemany(sql.INSERT_TRIPLE, rows)
        if changes_existing(entities, triples, new):
            cur.execute(sql.GENERATION_BUMP)

    @staticmethod
    def _kinds(cur: sqlite3.Cursor, names: Sequence[str]) -> dict[str, Entity]:
        """The stored entities of ``names`` with layer and knowledge type only."""
        found = {}
        for chunk in _chunks(names):
            for name, layer, ktype in cur.execute(sql.kinds(len(chunk)), chunk):
                found[name] = Entity(name, Layer(layer), KnowledgeType(ktype))
        return found

    @staticmethod
    def _fetch(cur: sqlite3.Cursor, names: Sequence[str]) -> dict[str, Entity]:
        found = {}
        for chunk in _chunks(names):
            for row in cur.execute(sql.fetch_entities(len(chunk)), chunk):
                found[row[0]] = sql.entity_of(row)
        return found

    def _generation(self) -> object | None:
        row = self._one(sql.GENERATION_GET)
        return None if row is None else row[0]

    # --------------------------------------------------------------- entities
    def is_empty(self) -> bool:
        """Whether the file holds no entity."""
        return self._one(sql.ANY_ENTITY) is None

    def has_entity(self, name: str) -> bool:
        """Whether the file holds an entity of that name."""
        return self._one(sql.HAS_ENTITY, name) is not None

    def get_entity(self, name: str) -> Entity:
        """Return an entity, or raise :class:`UnknownEntityError`."""
        row = self._one(sql.GET_ENTITY, name)
        if row is None:
            raise UnknownEntityError(name)
        return sql.entity_of(row)

    def entities(
        self, layer: Layer | None = None, ktype: KnowledgeType | None = None
    ) -> list[Entity]:
        """Return the entities, optionally of one layer and/or knowledge type, sorted."""
        query, params = sql.ALL_ENTITIES, []
        conditions = []
        if layer is not None:
            conditions.append("layer = ?")
            params.append(Layer(layer).value)
        if ktype is not None:
            conditions.append("ktype = ?")
            params.append(KnowledgeType(ktype).value)
        if conditions:
            query += " WHERE " + " AND ".join(conditions)
        found = [sql.entity_of(row) for row in self._all(query, *params)]
        return sorted(found, key=lambda entity: entity.name)

    def triples(self, relation: str | None = None) -> list[Triple]:
        """Return the triples, optionally of one relation, sorted."""
        if relation is None:
            rows = self._all(sql.ALL_TRIPLES)
        else:
            rows = self._all(sql.TRIPLES_OF, check_relation(relation))
        return sorted(Triple(*row) for row in rows)

    def stats(self) -> KBStats:
        """Return counts per layer, knowledge type and relation."""
        with self._reading():
            kinds = list(self._all(sql.COUNT_BY_TYPE))
            relations = dict(self._all(sql.COUNT_BY_RELATION))
        return KBStats.count(kinds, relations)

    # ---------------------------------------------------------------- queries
    def neighbours(
        self, name: str, relation: str | None = None, direction: Direction = "out"
    ) -> list[str]:
        """Return the distinct neighbours of an entity, sorted (see the interface)."""
        self._require(name)
        check_direction(direction)
        if relation is not None:
            check_relation(relation)
        return self._adjacent([name], direction, relation=relation)[name]

    def out_edges(self, name: str) -> list[tuple[str, str]]:
        """Return ``(relation, tail)`` pairs of the edges leaving ``name``, sorted."""
        with self._reading():
            self._require(name)
            return sorted(self._all(sql.OUT_EDGES, name))

    def follow(self, name: str, relations: Sequence[str]) -> list[str]:
        """Return the entities reached along a relation path (out-edges), one query per hop."""
        relations = [check_relation(relation) for relation in relations]
        with self._reading():
            self._require(name)
            frontier = [name]
            for relation in relations:
                adjacent = self._adjacent(frontier, "out", relation=relation)
                frontier = sorted({n for names in adjacent.values() for n in names})
                if not frontier:
                    break
        return frontier

    def k_hop(
        self, name: str, k: int, direction: Direction = "both", instances: bool = True
    ) -> Subgraph:
        """Return the entities within ``k`` hops of ``name`` and the triples among them."""
        check_direction(direction)
        if isinstance(k, bool) or not isinstance(k, int) or k < 0:
            raise StoreError(f"k must be an integer >= 0, got {k!r}")
        with self._reading():
            self._require(name)
            hops = level_hops(
                name, k, lambda nodes: self._adjacent(nodes, direction, instances=instances)
            )
            triples = {
                Triple(*row)
                for chunk in _chunks(list(hops))
                for row in self._all(sql.out_triples(len(chunk)), *chunk)
                if row[2] in hops
            }
        return Subgraph(center=name, hops=hops, triples=tuple(sorted(triples)))

    def shortest_path(self, source: str, target: str, directed: bool = False) -> list[str] | None:
        """Return the lexicographically smallest shortest path, or ``None`` (see the interface)."""
        with self._reading():
            for name in (source, target):
                self._require(name)
            direction: Direction = "out" if directed else "both"
            return level_shortest_path(
                source, target, lambda nodes: self._adjacent(nodes, direction)
            )

    # ---------------------------------------------------------------- helpers
    def _adjacent(
        self,
        names: Sequence[str],
        direction: Direction,
        relation: str | None = None,
        instances: bool = True,
    ) -> dict[str, list[str]]:
        """Sorted distinct neighbours of each name."""
        found: dict[str, set[str]] = {name: set() for name in names}
        sides = ("out", "in") if direction == "both" else (direction,)
        for chunk in _chunks(list(found)):
            params = [*chunk, relation] if relation is not None else chunk
            for side in sides:
                query = sql.edges(len(chunk), side, relation is not None, instances)
                for node, other in self._all(query, *params):
                    found[node].add(other)
        return {name: sorted(others) for name, others in found.items()}

    def _require(self, name: str) -> None:
        if not self.has_entity(name):
            raise UnknownEntityError(name)

    def _connection(self) -> sqlite3.Connection:
        if self._conn is None:
            raise StoreError(f"{self!r} is closed")
        return self._conn

    def _one(self, query: str, *params: object) -> tuple | None:
        with self._errors():
            return self._connection().execute(query, params).fetchone()

    def _all(self, query: str, *params: object) -> list[tuple]:
        with self._errors():
            return self._connection().execute(query, params).fetchall()

    @contextmanager
    def _reading(self) -> Iterator[None]:
        """One snapshot for the queries inside (nested uses join the outer one)."""
        conn = self._connection()
        if conn.in_transaction:
            yield
            return
        with self._errors():
            conn.execute("BEGIN")
        try:
            yield
        finally:
            if conn.in_transaction:
                conn.execute("COMMIT")

    @contextmanager
    def _write(self) -> Iterator[sqlite3.Cursor]:
        """One write transaction: the write lock first, committed at the end, else rolled back."""
        conn = self._connection()
        if conn.in_transaction:
            raise StoreError(f"{self!r}: a write cannot start inside a read of the same store")
        with self._errors():
            cur = conn.execute("BEGIN IMMEDIATE")
            try:
                yield cur
            except BaseException:
                conn.execute("ROLLBACK")
                raise
            conn.execute("COMMIT")

    @contextmanager
    def _errors(self) -> Iterator[None]:
        try:
            yield
        except sqlite3.OperationalError as error:
            if "locked" in str(error) or "busy" in str(error):
                raise StoreError(
                    f"{self.path}: another process held the write lock for more than "
                    f"{self.busy_timeout_s:g} s ({error}); nothing was written"
                ) from None
            raise StoreError(f"{self.path}: {error}") from None
        except (sqlite3.DatabaseError, sqlite3.InterfaceError) as error:
            raise StoreError(f"{self.path}: {error}") from None
        except (UnicodeEncodeError, OverflowError) as error:
            raise StoreError(f"cannot store a value in {self.path}: {error}") from None


def _chunks(names: Sequence[str]) -> Iterator[Sequence[str]]:
    for start in range(0, len(names), sql.CHUNK):
        yield names[start : start + sql.CHUNK]
