"""Neo4j backend: schema mapping, all-or-nothing imports, faults, and parity with MemoryStore.

The contract suite (test_contract.py, test_export.py) runs over this backend through
conftest.BACKENDS; here are the tests only Neo4j needs, and the parity test on SkillKG-meta
and the make-drink knowledge.
"""

from __future__ import annotations

import random
import time
import uuid
from collections.abc import Iterator
from pathlib import Path

import pytest
from neo4j import Driver

from kg.errors import EntityExistsError, StoreError, UnknownEntityError
from kg.neo4j_server import ConnectionSettings
from kg.schema import KnowledgeType, Layer
from kg.store import Entity, KnowledgeBase, MemoryStore, Triple
from kg.store import neo4j_cypher as cypher
from kg.store.neo4j import (
    Neo4jAuthError,
    Neo4jConnectionError,
    Neo4jStore,
    ReadOnlyError,
)
from kg.store.neo4j_cypher import CONSTRAINT_NAME, LOCK_LABEL
from kg.store.neo4j_query import stream_cypher
from tests.kg.store.test_contract import ENTITIES, TRIPLES

E = Entity.from_name
AWKWARD = 'O\'Reilly "mug" \\ back`tick $ns {x} Ünïcødé 咖啡.o'


def _namespace() -> str:
    return f"test-{uuid.uuid4().hex[:12]}"


@pytest.fixture
def store(neo4j_settings: ConnectionSettings) -> Iterator[Neo4jStore]:
    kb = Neo4jStore(namespace=_namespace())
    yield kb
    kb.clear()
    kb.close()


# ------------------------------------------------------------------ schema mapping
@pytest.mark.neo4j
def test_labels_types_and_constraint(store: Neo4jStore, neo4j_driver: Driver) -> None:
    store.add(ENTITIES, TRIPLES)
    ns = store.namespace
    records, _, _ = neo4j_driver.execute_query(
        "MATCH (n:Entity {ns: $ns, name: 'cup.o'}) RETURN labels(n) AS labels, n AS node", ns=ns
    )
    assert sorted(records[0]["labels"]) == ["Entity", "Object", "Ontology"]
    assert records[0]["node"]["height_m"] == 0.09  # entity properties are node properties
    records, _, _ = neo4j_driver.execute_query(
        "MATCH (:Entity {ns: $ns, name: 'pick_AAAAA1.a'})-[r]->(t) "
        "RETURN type(r) AS type, r.relation AS relation, t.name AS tail ORDER BY tail",
        ns=ns,
    )
    assert ("NEXT", "next", "scoop_AAAAA2.a") in [tuple(r.values()) for r in records]
    assert ("FROM", "from", "production_area.l") in [tuple(r.values()) for r in records]
    records, _, _ = neo4j_driver.execute_query(
        "SHOW CONSTRAINTS YIELD name, type, properties WHERE name = $name RETURN type, properties",
        name=CONSTRAINT_NAME,
    )
    assert records[0]["type"] == "UNIQUENESS" and records[0]["properties"] == ["ns", "name"]


@pytest.mark.neo4j
def test_awkward_names_and_reserved_property_keys_round_trip(store: Neo4jStore) -> None:
    properties = {
        "description": "a property, not the description",
        "ns": "not the namespace",
        "prop:x": 1,
        "empty": [],
        "flags": [True, False],
        "big": 2**62,
    }
    weird = E(AWKWARD, description="line\nbreak \\n 'quoted'", properties=properties)
    tea = E("tea_ü'\\.o")
    store.add([weird, tea], [Triple(AWKWARD, "on", tea.name)])
    assert store.get_entity(AWKWARD) == weird
    assert store.neighbours(AWKWARD) == [tea.name]
    assert store.follow(AWKWARD, ["on"]) == [tea.name]
    assert store.shortest_path(tea.name, AWKWARD) == [tea.name, AWKWARD]
    assert [e.name for e in store.entities()] == sorted([AWKWARD, tea.name])


@pytest.mark.neo4j
def test_namespaces_are_isolated(store: Neo4jStore) -> None:
    other = Neo4jStore(namespace=_namespace())
    try:
        store.add(ENTITIES, TRIPLES)
        other.add([E("cup.o", properties={"colour": "red"})])
        assert other.stats().entities == 1 and other.get_entity("cup.o").properties == {
            "colour": "red"
        }
        assert store.get_entity("cup.o").properties["colour"] == "white"
        assert not other.has_entity("spoon.o")
    finally:
        other.clear()
        other.close()


# ------------------------------------------------------------------ imports
@pytest.mark.neo4j
def test_repeats_within_a_batch_merge_in_order(store: Neo4jStore) -> None:
    batch = [
        E("a.o", description="one", properties={"x": 1}),
        E("a.o", properties={"y": 2}),
        E("a.o", properties={"x": 3}),
    ]
    memory = MemoryStore()
    for kb in (memory, store):
        kb.add([E("a.o", description="zero")])
        kb.add(batch)
    assert store.get_entity("a.o") == memory.get_entity("a.o")
    assert store.get_entity("a.o").description == "one"


@pytest.mark.neo4j
def test_repeated_import_changes_nothing(store: Neo4jStore) -> None:
    first = store.import_batches(ENTITIES, TRIPLES)
    assert (first.entities_created, first.triples_created) == (len(ENTITIES), len(TRIPLES))
    before = (store.stats(), store.entities(), store.triples())
    again = store.import_batches(ENTITIES, TRIPLES + TRIPLES[:4])
    assert (again.entities_created, again.triples_created) == (0, 0)
    assert (again.entities, again.triples) == (len(ENTITIES), len(TRIPLES))
    assert (store.stats(), store.entities(), store.triples()) == before


@pytest.mark.neo4j
def test_interrupted_import_leaves_nothing(neo4j_settings: ConnectionSettings) -> None:
    kb = Neo4jStore(namespace=_namespace(), batch_size=3)
    try:
        kb.add(ENTITIES[:2])
        before = (kb.stats(), kb.entities(), kb.triples())
        staged: list[int] = []

        def interrupt(rows: int) -> None:
            staged.append(rows)
            if len(staged) == 4:  # part-way through the batches
                raise KeyboardInterrupt("simulated interruption")

        with pytest.raises(KeyboardInterrupt):
            kb.import_batches(ENTITIES, TRIPLES, progress=interrupt)
        assert len(staged) == 4
        assert (kb.stats(), kb.entities(), kb.triples()) == before
        # The same import, run again, reaches the full state.
        summary = kb.import_batches(ENTITIES, TRIPLES)
        assert (summary.entities, summary.triples) == (len(ENTITIES), len(TRIPLES))
        assert summary.batches > 4
    finally:
        kb.clear()
        kb.close()


@pytest.mark.neo4j
def test_a_value_the_server_cannot_hold_rolls_back(store: Neo4jStore) -> None:
    store.add(ENTITIES, TRIPLES)
    before = (store.stats(), store.entities())
    batch = [E("mug.o"), E("plate.o", properties={"serial": 2**70})]  # > 64-bit
    with pytest.raises(StoreError, match="out of range"):
        store.add(batch, [Triple("mug.o", "on", "plate.o")])
    assert (store.stats(), store.entities()) == before and not store.has_entity("mug.o")


@pytest.mark.neo4j
def test_replace_empties_the_namespace_first(store: Neo4jStore) -> None:
    store.add([E("mug.o")])
    summary = store.import_batches(ENTITIES, TRIPLES, replace=True)
    assert summary.entities == len(ENTITIES) and not store.has_entity("mug.o")


@pytest.mark.neo4j
def test_follow_may_reuse_an_edge_like_the_embedded_store(store: Neo4jStore) -> None:
    # a -typeof-> b -hypernym-> a: the path typeof/hypernym/typeof uses the first edge twice.
    entities = [E("a.o"), E("b.o"), E("c.o")]
    triples = [Triple("a.o", "typeof", "b.o"), Triple("b.o", "hypernym", "a.o")]
    triples.append(Triple("c.o", "on", "c.o"))  # a self-loop
    memory = MemoryStore()
    for kb in (memory, store):
        kb.add(entities, triples)
    for start, path in [
        ("a.o", ["typeof", "hypernym", "typeof"]),
        ("c.o", ["on", "on", "on"]),
        ("a.o", ["typeof", "typeof"]),
    ]:
        assert store.follow(start, path) == memory.follow(start, path)
    assert store.follow("c.o", ["on", "on"]) == ["c.o"]
    assert store.k_hop("c.o", 1) == memory.k_hop("c.o", 1)


@pytest.mark.neo4j
def test_writes_take_the_namespace_lock_and_clear_drops_it(
    store: Neo4jStore, neo4j_driver: Driver
) -> None:
    def locks() -> int:
        query = f"MATCH (l:{LOCK_LABEL} {{ns: $ns}}) RETURN count(l) AS n"
        records, _, _ = neo4j_driver.execute_query(query, ns=store.namespace)
        return records[0]["n"]

    store.add(ENTITIES, TRIPLES)
    assert locks() == 1 and store.stats().entities == len(ENTITIES)  # not an Entity
    store.add([E("mug.o")], new=["mug.o"])
    with pytest.raises(EntityExistsError, match="mug"):
        store.add([E("mug.o")], new=["mug.o"])
    store.clear()
    assert locks() == 0 and store.is_empty()


@pytest.mark.neo4j
def test_creating_a_taken_name_is_refused_by_the_constraint(store: Neo4jStore) -> None:
    """The race a concurrent writer wins between our read and our CREATE is refused too."""
    store.add([E("mug.o")])
    create = cypher.create_entities(Layer.OBJECT, KnowledgeType.ONTOLOGY)
    row = {"name": "mug.o", "description": "", "props": {}}

    def work(tx: object) -> None:
        tx.run(create, layer="object", ktype="ontology", rows=[row], ns=store.namespace).consume()  # type: ignore[attr-defined]

    with pytest.raises(EntityExistsError, match=r"'mug\.o'"):
        store._write(work)
    assert store.stats().entities == 1


# ------------------------------------------------------------------ faults
def test_unreachable_server_fails_fast_with_the_fix() -> None:
    begin = time.perf_counter()
    with pytest.raises(Neo4jConnectionError) as caught:
        Neo4jStore(uri="bolt://127.0.0.1:1", user="neo4j", password="x")
    assert time.perf_counter() - begin < 5.0
    message = str(caught.value)
    assert "bolt://127.0.0.1:1" in message and "skillkg kb neo4j start" in message
    assert isinstance(caught.value, StoreError)


@pytest.mark.neo4j
def test_wrong_password_names_the_variable(neo4j_settings: ConnectionSettings) -> None:
    begin = time.perf_counter()
    with pytest.raises(Neo4jAuthError) as caught:
        Neo4jStore(neo4j_settings.uri, neo4j_settings.user, "not-the-password-" + "x" * 8)
    assert time.perf_counter() - begin < 5.0
    assert neo4j_settings.uri in str(caught.value)
    assert "SKILLKG_NEO4J_PASSWORD" in str(caught.value)


@pytest.mark.neo4j
def test_an_unknown_database_is_named(neo4j_settings: ConnectionSettings) -> None:
    with pytest.raises(StoreError, match="no_such_db"):
        Neo4jStore(database="no_such_db", namespace=_namespace())


@pytest.mark.neo4j
def test_reads_are_read_only_and_closed_stores_refuse(store: Neo4jStore) -> None:
    create = "CREATE (n:Entity {ns: $ns, name: 'x.o'})"
    with (
        pytest.raises(ReadOnlyError, match="writes"),
        stream_cypher(store, create, {"ns": store.namespace}),
    ):
        pass
    assert not store.has_entity("x.o")
    with stream_cypher(store, "RETURN $v AS v", {"v": AWKWARD}) as rows:
        assert rows.keys == ["v"] and list(rows) == [{"v": AWKWARD}]
    other = Neo4jStore(namespace=store.namespace)
    other.close()
    other.close()  # idempotent
    with pytest.raises(StoreError, match="closed"):
        other.has_entity("cup.o")


# ------------------------------------------------------------------ parity
@pytest.fixture(scope="module")
def skillkg_pair(
    neo4j_settings: ConnectionSettings, skillkg_root: Path
) -> Iterator[tuple[KnowledgeBase, Neo4jStore]]:
    from kg.datasets import load_skillkg

    memory = load_skillkg(skillkg_root, variant="meta").to_knowledge_base(MemoryStore())
    neo4j = Neo4jStore.from_knowledge_base(memory, namespace=_namespace())
    yield memory, neo4j
    neo4j.clear()
    neo4j.close()


@pytest.fixture(scope="module")
def make_drink_pair(
    neo4j_settings: ConnectionSettings,
) -> Iterator[tuple[KnowledgeBase, Neo4jStore]]:
    from kg.makedrink import build_make_drink_kb

    neo4j = Neo4jStore(namespace=_namespace())
    build_make_drink_kb(kb=neo4j)  # written straight into Neo4j by the builder
    yield build_make_drink_kb(), neo4j
    neo4j.clear()
    neo4j.close()


def _compare(memory: KnowledgeBase, neo4j: Neo4jStore, seed: int, samples: int) -> None:
    rng = random.Random(seed)
    assert neo4j.stats() == memory.stats()
    assert neo4j.entities() == memory.entities() and neo4j.triples() == memory.triples()
    names = [e.name for e in memory.entities()]
    for name in rng.sample(names, samples):
        for direction in ("out", "in", "both"):
            assert neo4j.neighbours(name, direction=direction) == memory.neighbours(
                name, direction=direction
            ), name
        assert neo4j.neighbours(name, "instanceof", "in") == memory.neighbours(
            name, "instanceof", "in"
        )
        assert neo4j.out_edges(name) == memory.out_edges(name)
        for k in (1, 2):
            assert neo4j.k_hop(name, k) == memory.k_hop(name, k), (name, k)
        assert neo4j.k_hop(name, 2, "out") == memory.k_hop(name, 2, "out")
    for _ in range(samples):
        source, target = rng.sample(names, 2)
        for directed in (False, True):
            assert neo4j.shortest_path(source, target, directed) == memory.shortest_path(
                source, target, directed
            ), (source, target, directed)
    tasks = [e.name for e in memory.entities(Layer.TASK)]
    for task in rng.sample(tasks, min(samples, len(tasks))):
        assert neo4j.templates(task) == memory.templates(task)
        sequenced = [t for t in memory.templates(task) if memory.neighbours(t, "start")]
        for template in sequenced[:2]:  # test tasks of make-drink have no sequence yet
            assert neo4j.action_sequence(template) == memory.action_sequence(template)


@pytest.mark.neo4j
@pytest.mark.skillkg_data
def test_parity_with_memory_on_skillkg_meta(skillkg_pair) -> None:
    memory, neo4j = skillkg_pair
    assert neo4j.stats().entities == 3064 and neo4j.stats().triples == 13148
    _compare(memory, neo4j, seed=0, samples=12)
    from benchmarks.speed.kb_query import sample_queries

    for depth in range(1, 7):
        for query in sample_queries(memory, depth, 40, seed=depth):
            assert neo4j.follow(query.start, query.relations) == memory.follow(
                query.start, query.relations
            ), query


@pytest.mark.neo4j
def test_parity_with_memory_on_make_drink(make_drink_pair) -> None:
    memory, neo4j = make_drink_pair
    _compare(memory, neo4j, seed=1, samples=15)
    template = memory.templates("Make_Coffee_a.t")[0]
    for kb in (memory, neo4j):
        for second in range(2):
            kb.add_instance(
                template,
                {"seed": second, "cup_xy_m": [0.4, 0.1 * second]},
                {"success": second == 0},
                timestamp=f"2026-12-14T10:00:0{second}+00:00",
            )
    assert neo4j.instances(template) == memory.instances(template)
    assert neo4j.stats() == memory.stats() and neo4j.triples() == memory.triples()
    assert neo4j.entities(ktype=KnowledgeType.INSTANCE) == memory.entities(
        ktype=KnowledgeType.INSTANCE
    )
    with pytest.raises(UnknownEntityError):
        neo4j.instances("Make_Milk_z.t")


@pytest.mark.neo4j
@pytest.mark.skillkg_data
@pytest.mark.slow
def test_parity_on_skillkg_meta_wide_sample(skillkg_pair) -> None:
    memory, neo4j = skillkg_pair
    _compare(memory, neo4j, seed=7, samples=120)
