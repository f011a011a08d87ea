"""The SQL of the file backend (:mod:`kg.store.sqlite`): schema, query texts, row format.

Two tables hold the knowledge, one row per entity and per triple:

* ``kb_entities(name, layer, ktype, description, properties)``: ``properties`` is the JSON
  object of the entity's properties (JSON keeps ints, floats, booleans, strings and lists
  apart, and Python writes floats so that they read back exactly);
* ``kb_triples(head, relation, tail, head_instance, tail_instance)``: primary key
  ``(head, relation, tail)`` (a set of triples; it also serves the out-edges of a node), and
  an index ``(tail, head_instance, relation, head)`` for the in-edges. ``head_instance`` and
  ``tail_instance`` copy whether each end is an instance (an entity's knowledge type never
  changes), so that a walk which leaves the instance layer out reads only the index range
  of the others: an ontology node's in-edges from thousands of logged actions are never read.

``kb_meta`` records the format, so that a file of another program is never written into.
Only values travel as parameters; the texts below are constants, and the ``IN (...)`` lists
are built from a count of ``?`` placeholders.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from functools import lru_cache

from kg.schema import KnowledgeType, Layer
from kg.store.records import Entity

#: Identifies a knowledge-base file, and the version of its layout.
FORMAT = "skillkg-gym-kb"
VERSION = "1"
#: Names per ``IN (...)`` list (SQLite allows 32,766 parameters per statement).
CHUNK = 900

SCHEMA = (
    "CREATE TABLE IF NOT EXISTS kb_meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)",
    "CREATE TABLE IF NOT EXISTS kb_entities ("
    " name TEXT PRIMARY KEY, layer TEXT NOT NULL, ktype TEXT NOT NULL,"
    " description TEXT NOT NULL, properties TEXT NOT NULL) WITHOUT ROWID",
    "CREATE TABLE IF NOT EXISTS kb_triples ("
    " head TEXT NOT NULL, relation TEXT NOT NULL, tail TEXT NOT NULL,"
    " head_instance INTEGER NOT NULL, tail_instance INTEGER NOT NULL,"
    " PRIMARY KEY (head, relation, tail)) WITHOUT ROWID",
    "CREATE INDEX IF NOT EXISTS kb_triples_in ON kb_triples (tail, head_instance, relation, head)",
)
META_SET = "INSERT OR IGNORE INTO kb_meta (key, value) VALUES (?, ?)"
META_GET = "SELECT key, value FROM kb_meta"
#: A token every write that may change stored knowledge replaces (see ``_generation``).
GENERATION_GET = "SELECT value FROM kb_meta WHERE key = 'generation'"
GENERATION_BUMP = "UPDATE kb_meta SET value = lower(hex(randomblob(8))) WHERE key = 'generation'"
TABLES = "SELECT name FROM sqlite_master WHERE type = 'table'"

ENTITY_COLUMNS = "name, layer, ktype, description, properties"
UPSERT_ENTITY = (
    f"INSERT INTO kb_entities ({ENTITY_COLUMNS}) VALUES (?, ?, ?, ?, ?) "
    "ON CONFLICT (name) DO UPDATE SET description = excluded.description, "
    "properties = excluded.properties"
)
INSERT_TRIPLE = (
    "INSERT OR IGNORE INTO kb_triples (head, relation, tail, head_instance, tail_instance) "
    "VALUES (?, ?, ?, ?, ?)"
)
GET_ENTITY = f"SELECT {ENTITY_COLUMNS} FROM kb_entities WHERE name = ?"
HAS_ENTITY = "SELECT 1 FROM kb_entities WHERE name = ?"
ANY_ENTITY = "SELECT 1 FROM kb_entities LIMIT 1"
ALL_ENTITIES = f"SELECT {ENTITY_COLUMNS} FROM kb_entities"
ALL_TRIPLES = "SELECT head, relation, tail FROM kb_triples"
TRIPLES_OF = "SELECT head, relation, tail FROM kb_triples WHERE relation = ?"
COUNT_BY_TYPE = "SELECT layer, ktype, count(*) FROM kb_entities GROUP BY layer, ktype"
COUNT_BY_RELATION = "SELECT relation, count(*) FROM kb_triples GROUP BY relation"
OUT_EDGES = "SELECT relation, tail FROM kb_triples WHERE head = ?"


def _marks(n: int) -> str:
    return ", ".join("?" * n)


@lru_cache(maxsize=64)
def fetch_entities(n: int) -> str:
    """The entities of ``n`` names."""
    return f"SELECT {ENTITY_COLUMNS} FROM kb_entities WHERE name IN ({_marks(n)})"


@lru_cache(maxsize=64)
def kinds(n: int) -> str:
    """The layer and knowledge type of ``n`` names (what validating a write needs of them)."""
    return f"SELECT name, layer, ktype FROM kb_entities WHERE name IN ({_marks(n)})"


@lru_cache(maxsize=256)
def edges(n: int, side: str, relation: bool, instances: bool) -> str:
    """``(node, neighbour)`` rows of the edges of ``n`` nodes on one side.

    Args:
        n: How many nodes (``?`` placeholders, then the relation's if ``relation``).
        side: ``out`` (the nodes are heads) or ``in`` (the nodes are tails).
        relation: Only edges of one relation (the last parameter).
        instances: Include neighbours that are instances.
    """
    node, other = ("head", "tail") if side == "out" else ("tail", "head")
    where = f"{node} IN ({_marks(n)})"
    if not instances:
        where += f" AND {other}_instance = 0"
    if relation:
        where += " AND relation = ?"
    return f"SELECT {node}, {other} FROM kb_triples WHERE {where}"


@lru_cache(maxsize=64)
def out_triples(n: int) -> str:
    """Every triple whose head is one of ``n`` names."""
    return f"SELECT head, relation, tail FROM kb_triples WHERE head IN ({_marks(n)})"


def entity_row(entity: Entity) -> tuple[str, str, str, str, str]:
    """The ``kb_entities`` row of an entity (properties as JSON)."""
    properties = json.dumps(dict(entity.properties), ensure_ascii=False, allow_nan=False)
    return (entity.name, entity.layer.value, entity.ktype.value, entity.description, properties)


def entity_of(row: Sequence[object]) -> Entity:
    """The entity of a ``kb_entities`` row (``ENTITY_COLUMNS`` order)."""
    name, layer, ktype, description, properties = row
    props: Mapping[str, object] = json.loads(str(properties))
    return Entity(str(name), Layer(layer), KnowledgeType(ktype), str(description), props)  # type: ignore[arg-type]
