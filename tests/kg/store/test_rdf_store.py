"""RDF/OWL baseline: the OWL graph it builds and follow() parity with the embedded store.

The contract suite also runs over this backend (conftest.BACKENDS).
"""

from __future__ import annotations

from pathlib import Path

import pytest
from rdflib import OWL, RDF, RDFS, Graph

from kg.store import Entity, MemoryStore, Triple
from kg.store.rdf import KGR, KGS, ONTOLOGY, RdfStore, entity_name, entity_uri, follow_text
from tests.kg.store.test_contract import ENTITIES, TRIPLES

E = Entity.from_name


@pytest.fixture
def rdf() -> RdfStore:
    store = RdfStore()
    store.add(ENTITIES, TRIPLES)
    return store


def test_owl_header_and_individuals(rdf: RdfStore) -> None:
    g = rdf.graph
    assert (ONTOLOGY, RDF.type, OWL.Ontology) in g
    assert (KGS.Object, RDFS.subClassOf, KGS.Entity) in g
    assert (KGR["next"], RDF.type, OWL.ObjectProperty) in g
    cup = entity_uri("cup.o")
    assert {(cup, RDF.type, c) for c in (OWL.NamedIndividual, KGS.Object, KGS.Ontology)} <= set(g)
    assert (entity_uri("pick_AAAAA1.a"), KGR["next"], entity_uri("scoop_AAAAA2.a")) in g


def test_follow_is_a_sparql_property_path(rdf: RdfStore) -> None:
    assert follow_text(["start", "next", "object"]) == (
        "SELECT DISTINCT ?x WHERE { ?start kgr:start/kgr:next/kgr:object ?x }"
    )
    assert rdf.follow("Make_Coffee_a.t", ["start", "next", "object"]) == ["coffee_a.o"]
    unprepared = RdfStore.from_knowledge_base(rdf, prepared=False)
    assert unprepared.follow("Make_Coffee_a.t", ["contain", "subject"]) == ["ur5.i"]


def test_awkward_names_and_properties_round_trip() -> None:
    name = 'O\'Reilly "mug" <x> #1 \\ Ünïcødé 咖啡.o'
    entity = E(name, description="a\nb", properties={"l": [0.5, 1.0], "b": True, "s": "x"})
    store = RdfStore()
    store.add([entity, E("t.o")], [Triple(name, "on", "t.o")])
    assert entity_name(entity_uri(name)) == name
    assert store.get_entity(name) == entity
    assert store.follow(name, ["on"]) == ["t.o"]
    store.add([E(name, properties={"b": False}), E(name, description="c"), E(name)])
    assert store.get_entity(name).properties == {"l": [0.5, 1.0], "b": False, "s": "x"}
    assert store.get_entity(name).description == "c"


def test_serialised_graph_parses_back(rdf: RdfStore, tmp_path: Path) -> None:
    path = rdf.serialize(tmp_path / "kb.ttl")
    parsed = Graph().parse(path, format="turtle")
    assert len(parsed) == len(rdf.graph)


def _parity(memory: MemoryStore, rdf: RdfStore, queries_per_depth: int) -> None:
    from benchmarks.speed.kb_query import sample_queries

    for depth in range(1, 7):
        queries = sample_queries(memory, depth, queries_per_depth, seed=depth)
        assert queries
        for query in queries:
            assert rdf.follow(query.start, query.relations) == memory.follow(
                query.start, query.relations
            ), query
    for name in [e.name for e in memory.entities()][::50]:
        assert rdf.get_entity(name) == memory.get_entity(name)
        assert rdf.neighbours(name, direction="both") == memory.neighbours(name, direction="both")


def test_follow_parity_on_make_drink() -> None:
    from kg.makedrink import build_make_drink_kb

    memory = build_make_drink_kb()
    rdf = RdfStore.from_knowledge_base(memory)
    assert rdf.stats() == memory.stats()
    _parity(memory, rdf, 60)  # type: ignore[arg-type]


@pytest.mark.skillkg_data
def test_follow_parity_on_skillkg_meta(skillkg_root: Path) -> None:
    from kg.datasets import load_skillkg

    memory = load_skillkg(skillkg_root, variant="meta").to_knowledge_base(MemoryStore())
    rdf = RdfStore.from_knowledge_base(memory)
    assert rdf.stats() == memory.stats()
    _parity(memory, rdf, 60)  # type: ignore[arg-type]
