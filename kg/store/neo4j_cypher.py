"""The Cypher texts of the Neo4j backend, and the schema mapping they rely on.

Graph model (one database, many stores):

* every entity is a node ``(:Entity:<Layer>:<KnowledgeType>)``, e.g. ``(:Entity:Object:Ontology)``,
  with the properties ``ns`` (the store's namespace), ``name``, ``layer``, ``ktype`` and
  ``description``, plus the entity's own properties (see :func:`encode_properties`);
* every triple is a relationship whose type is the relation in upper case (``:NEXT``,
  ``:INSTANCEOF``), carrying the exact relation name as its ``relation`` property;
* one composite uniqueness constraint on ``(:Entity).ns, .name`` (supported by Neo4j 5
  community) makes a name unique within a namespace and backs every lookup by name; a range
  index on ``(:Entity).name`` serves Cypher users who look a name up across namespaces;
* one ``(:SkillKGNamespace {ns})`` node per namespace (not an ``Entity``: no query of the
  knowledge sees it) is the namespace's write lock: a write that may touch existing entities
  (an import, a first fill, ``add``) sets a new random ``generation`` on it first, which holds
  Neo4j's lock on the node until the transaction ends, so such writes to one namespace run one
  after the other and a first fill is never done twice; the ``generation`` tells readers that
  cached action sequences may be stale. Logging an instance creates only new entities and
  needs no lock, so vector environments log side by side.

Why the namespace is a property under a composite constraint: Neo4j community has one user
database, so stores must share it; with the namespace as a parameter no query text is ever
built from it, and one constraint serves every namespace (tests create and drop namespaces
freely, without schema changes). A label per namespace (``NS_<name>``) would need the label
written into every query and a constraint per namespace.

Only values travel as parameters. The parts of a query Cypher cannot parameterise are built
here from closed vocabularies alone: labels from :class:`~kg.schema.Layer` /
:class:`~kg.schema.KnowledgeType` and relationship types from :data:`kg.schema.RELATIONS`
(checked, quoted in backticks), and the hop bound of :func:`reach_out` from a checked
integer. The path query passes its relationship types as a parameter list, so it has one
text (and one cached plan) per depth.
"""

from __future__ import annotations

from collections.abc import Collection, Iterator, Mapping, Sequence
from functools import lru_cache
from typing import Any

from kg.errors import StoreError
from kg.schema import RELATIONS, KnowledgeType, Layer, check_relation
from kg.store.base import Entity, Triple

ENTITY_LABEL = "Entity"
CONSTRAINT_NAME = "skillkg_entity_ns_name"
NAME_INDEX_NAME = "skillkg_entity_name"
LOCK_LABEL = "SkillKGNamespace"
#: The longest namespace name (it is part of every node's index key, with the entity's name).
MAX_NAMESPACE_LENGTH = 128
LOCK_CONSTRAINT_NAME = "skillkg_namespace_ns"

#: Node properties the backend uses itself; entity properties of these names are escaped.
RESERVED_KEYS: frozenset[str] = frozenset({"ns", "name", "layer", "ktype", "description"})
#: Prefix that escapes an entity property whose key is reserved (or itself starts so).
ESCAPE = "prop:"

LAYER_LABELS: dict[Layer, str] = {layer: layer.value.capitalize() for layer in Layer}
KTYPE_LABELS: dict[KnowledgeType, str] = {kt: kt.value.capitalize() for kt in KnowledgeType}
REL_TYPES: dict[str, str] = {relation: relation.upper() for relation in RELATIONS}

CREATE_CONSTRAINT = (
    f"CREATE CONSTRAINT {CONSTRAINT_NAME} IF NOT EXISTS "
    f"FOR (n:{ENTITY_LABEL}) REQUIRE (n.ns, n.name) IS UNIQUE"
)
CREATE_NAME_INDEX = (
    f"CREATE INDEX {NAME_INDEX_NAME} IF NOT EXISTS FOR (n:{ENTITY_LABEL}) ON (n.name)"
)
CREATE_LOCK_CONSTRAINT = (
    f"CREATE CONSTRAINT {LOCK_CONSTRAINT_NAME} IF NOT EXISTS "
    f"FOR (n:{LOCK_LABEL}) REQUIRE n.ns IS UNIQUE"
)
SHOW_SCHEMA = "SHOW INDEXES YIELD name RETURN name"  # a constraint's index has its name
AWAIT_INDEXES = "CALL db.awaitIndexes(60)"
#: Takes the namespace's write lock (held until the transaction ends).
LOCK_NAMESPACE = (
    f"MERGE (l:{LOCK_LABEL} {{ns: $ns}}) SET l.generation = randomUUID() RETURN count(l) AS n"
)
#: The token of the namespace's last write that may have changed stored knowledge.
GENERATION = f"OPTIONAL MATCH (l:{LOCK_LABEL} {{ns: $ns}}) RETURN l.generation AS generation"
DROP_LOCK = f"MATCH (l:{LOCK_LABEL} {{ns: $ns}}) DELETE l"

_MATCH_ONE = "MATCH (a:Entity {ns: $ns, name: $name})"
#: Every node of the namespace; ``name IS NOT NULL`` lets the planner seek the (ns, name) index.
_IN_NS = "MATCH (n:Entity {ns: $ns}) WHERE n.name IS NOT NULL"

FETCH = (
    "UNWIND $names AS name MATCH (n:Entity {ns: $ns, name: name}) "
    "RETURN n.name AS name, properties(n) AS props"
)
GET_ENTITY = f"{_MATCH_ONE} RETURN properties(a) AS props"
HAS_ENTITY = f"{_MATCH_ONE} RETURN count(a) AS found"
LIST_ENTITIES = (
    f"{_IN_NS} AND ($layer IS NULL OR n.layer = $layer) "
    "AND ($ktype IS NULL OR n.ktype = $ktype) RETURN properties(n) AS props"
)
ANY_ENTITY = f"{_IN_NS} RETURN n.name AS name LIMIT 1"
COUNT_BY_TYPE = f"{_IN_NS} RETURN n.layer AS layer, n.ktype AS ktype, count(*) AS c"
COUNT_BY_RELATION = f"{_IN_NS} MATCH (n)-[r]->() RETURN r.relation AS relation, count(*) AS c"
OUT_EDGES = f"{_MATCH_ONE} RETURN [(a)-[r]->(b) | [r.relation, b.name]] AS edges"
CLEAR = f"{_IN_NS} DETACH DELETE n"
OUT_EDGES_OF = (
    "UNWIND $names AS name MATCH (a:Entity {ns: $ns, name: name}) "
    "RETURN [(a)-[r]->(b) | [r.relation, b.name]] AS edges, name"
)


def check_namespace(namespace: object) -> None:
    """Raise :class:`StoreError` unless ``namespace`` is ``None`` or a usable namespace name."""
    if namespace is None:
        return
    if not isinstance(namespace, str) or not namespace.strip():
        raise StoreError(f"namespace must be a non-empty string, got {namespace!r}")
    if len(namespace) > MAX_NAMESPACE_LENGTH:
        raise StoreError(
            f"namespace {namespace[:40]!r}... has {len(namespace)} characters; the limit is "
            f"{MAX_NAMESPACE_LENGTH}"
        )


def quoted(identifier: str) -> str:
    """Quote a label or relationship type in backticks (it comes from the schema only)."""
    if "`" in identifier or not identifier:
        raise ValueError(f"not a schema identifier: {identifier!r}")
    return f"`{identifier}`"


def rel_type(relation: str) -> str:
    """The quoted relationship type of a schema relation (``next`` gives ```NEXT```)."""
    return quoted(REL_TYPES[check_relation(relation)])


def _arrow(relation: str | None, direction: str) -> str:
    body = f"[:{rel_type(relation)}]" if relation is not None else ""
    if direction == "out":
        return f"-{body}->"
    if direction == "in":
        return f"<-{body}-"
    if direction == "both":
        return f"-{body}-"
    raise ValueError(f"unknown direction {direction!r}")


@lru_cache(maxsize=256)
def merge_entities(layer: Layer, ktype: KnowledgeType) -> str:
    """Upsert one batch of entities of one layer and knowledge type (rows: name, desc, props)."""
    labels = f"{quoted(LAYER_LABELS[layer])}:{quoted(KTYPE_LABELS[ktype])}"
    return (
        "UNWIND $rows AS row "
        "MERGE (n:Entity {ns: $ns, name: row.name}) "
        f"ON CREATE SET n:{labels}, n.layer = $layer, n.ktype = $ktype, "
        "n.description = row.description "
        "ON MATCH SET n.description = CASE row.description WHEN '' THEN n.description "
        "ELSE row.description END "
        "SET n += row.props "
        "RETURN count(n) AS written"
    )


@lru_cache(maxsize=256)
def create_entities(layer: Layer, ktype: KnowledgeType) -> str:
    """Create one batch of new entities (the uniqueness constraint refuses a taken name)."""
    labels = f"{quoted(LAYER_LABELS[layer])}:{quoted(KTYPE_LABELS[ktype])}"
    return (
        "UNWIND $rows AS row "
        f"CREATE (n:Entity:{labels} {{ns: $ns, name: row.name, layer: $layer, ktype: $ktype, "
        "description: row.description}) "
        "SET n += row.props "
        "RETURN count(n) AS written"
    )


@lru_cache(maxsize=256)
def merge_triples(relation: str) -> str:
    """Add one batch of triples of one relation (rows: ``[head, tail]``), set semantics."""
    return (
        "UNWIND $rows AS row "
        "MATCH (h:Entity {ns: $ns, name: row[0]}) "
        "MATCH (t:Entity {ns: $ns, name: row[1]}) "
        f"MERGE (h)-[r:{rel_type(relation)}]->(t) "
        "ON CREATE SET r.relation = $relation "
        "RETURN count(r) AS written"
    )


@lru_cache(maxsize=256)
def neighbours(relation: str | None, direction: str) -> str:
    """The neighbour names of one entity (no row when it does not exist)."""
    return f"{_MATCH_ONE} RETURN [(a){_arrow(relation, direction)}(b) | b.name] AS names"


@lru_cache(maxsize=8)
def adjacency(direction: str, instances: bool = True) -> str:
    """The neighbour names of a list of entities, one row per entity (for breadth-first search).

    With ``instances`` false, neighbours of knowledge type instance are left out.
    """
    where = "" if instances else " WHERE b.ktype <> 'instance'"
    return (
        "UNWIND $names AS name MATCH (a:Entity {ns: $ns, name: name}) "
        f"RETURN name, [(a){_arrow(None, direction)}(b){where} | b.name] AS names"
    )


@lru_cache(maxsize=64)
def reach_out(k: int) -> str:
    """Every entity within ``k`` out-hops of ``$name`` with its hop distance, in one query.

    ``ANY SHORTEST`` finds one shortest path per reached entity, so its length is the hop
    distance a breadth-first search gives. The bound is part of the pattern and cannot be a
    parameter: it is written from a checked integer.
    """
    if isinstance(k, bool) or not isinstance(k, int) or k < 1:
        raise ValueError(f"k must be a positive integer, got {k!r}")
    return (
        "MATCH (a:Entity {ns: $ns, name: $name}) "
        f"RETURN COLLECT {{ MATCH p = ANY SHORTEST (a)-->{{1,{k:d}}}(m) "
        "RETURN [m.name, length(p)] AS hop } AS reached"
    )


@lru_cache(maxsize=64)
def list_triples(relation: str | None) -> str:
    """Every triple of the namespace (optionally of one relation)."""
    typed = f":{rel_type(relation)}" if relation is not None else ""
    return (
        "MATCH (h:Entity {ns: $ns}) WHERE h.name IS NOT NULL "
        f"MATCH (h)-[r{typed}]->(t) RETURN h.name AS head, r.relation AS relation, t.name AS tail"
    )


@lru_cache(maxsize=64)
def follow(depth: int) -> str:
    """The path query of ``depth`` hops from ``$name`` along the relationship types ``$types``.

    Each hop is its own ``MATCH`` followed by ``WITH DISTINCT``, so that the answer is the set
    of frontier nodes hop by hop (as the embedded store computes it): a single path pattern
    would forbid the same relationship twice on one path and enumerate every path. The types
    are parameters (``type(r) = $types[i]``), so there is one query text, and one cached plan,
    per depth; with the types written into the text every new relation path would be planned
    afresh (measured: p99 above 60 ms at depth 3 and more). The whole query is one round trip;
    it returns no row when the start entity does not exist.

    Raises:
        ValueError: If ``depth`` < 1 (a path of length 0 needs no query).
    """
    if depth < 1:
        raise ValueError(f"a path query needs at least one hop, got {depth}")
    hops = " ".join(
        f"MATCH (n{i - 1})-[r{i}]->(n{i}) WHERE type(r{i}) = $types[{i - 1}] WITH DISTINCT n{i}"
        for i in range(1, depth + 1)
    )
    return (
        "MATCH (n0:Entity {ns: $ns, name: $name}) "
        f"RETURN COLLECT {{ {hops} RETURN n{depth}.name AS x }} AS names"
    )


def encode_properties(properties: Mapping[str, object]) -> dict[str, object]:
    """Entity properties as node properties: reserved keys (and escaped ones) get a prefix.

    ``description`` becomes ``prop:description`` and ``prop:x`` becomes ``prop:prop:x``, so the
    mapping is one-to-one and :func:`decode_properties` inverts it.
    """
    return {
        (ESCAPE + key if key in RESERVED_KEYS or key.startswith(ESCAPE) else key): value
        for key, value in properties.items()
    }


def decode_properties(node: Mapping[str, object]) -> dict[str, object]:
    """The entity properties of a node's property map (the inverse of encode_properties)."""
    return {
        (key[len(ESCAPE) :] if key.startswith(ESCAPE) else key): value
        for key, value in node.items()
        if key not in RESERVED_KEYS
    }


def chunks(rows: Sequence[object], size: int) -> list[Sequence[object]]:
    """Split rows into batches of at most ``size``."""
    return [rows[start : start + size] for start in range(0, len(rows), size)]


def write_plan(
    entities: Sequence[Entity], triples: Sequence[Triple], new: Collection[str] = ()
) -> Iterator[tuple[str, dict[str, object], list[object]]]:
    """The queries of a write: ``(query, parameters, rows)``, entities first.

    Entities are grouped by layer and knowledge type (their labels) and by whether they must be
    new (``CREATE``) or may exist (``MERGE``); triples by relation (their relationship type);
    each group is one ``UNWIND`` query text.
    """
    fresh = set(new)
    groups: dict[tuple[Layer, KnowledgeType, bool], list[object]] = {}
    for e in entities:
        row = {
            "name": e.name,
            "description": e.description,
            "props": encode_properties(e.properties),
        }
        groups.setdefault((e.layer, e.ktype, e.name in fresh), []).append(row)
    for (layer, ktype, create), rows in groups.items():
        query = create_entities(layer, ktype) if create else merge_entities(layer, ktype)
        yield query, {"layer": layer.value, "ktype": ktype.value}, rows
    by_relation: dict[str, list[object]] = {}
    for t in triples:
        by_relation.setdefault(t.relation, []).append([t.head, t.tail])
    for relation, rows in sorted(by_relation.items()):
        yield merge_triples(relation), {"relation": relation}, rows


def entity_from_node(props: Mapping[str, Any]) -> Entity:
    """The entity a node's property map describes."""
    return Entity(
        name=props["name"],
        layer=Layer(props["layer"]),
        ktype=KnowledgeType(props["ktype"]),
        description=props.get("description") or "",
        properties=decode_properties(props),
    )
