"""The endpoint's contents, built in process from the published construction files."""

from __future__ import annotations

import pytest

from kg.sparql_server.dataset import (
    DBPEDIA_GRAPH,
    ConstructionDataError,
    Contents,
    build_store,
    construction_dir,
    dbpedia_quads,
    derived_redirects,
    read_abstracts,
    read_descriptions,
    resource_iri,
    resource_name,
)

pytestmark = pytest.mark.skillkg_data


@pytest.fixture(scope="module")
def store(skillkg_root):
    built, contents = build_store(skillkg_root, wordnet=False)
    return built, contents


def _ask(store, query: str) -> bool:
    return bool(store.query(query, use_default_graph_as_union=True))


def test_resource_names_follow_the_authors_lookup():
    assert resource_name("soy_sauce.o") == "Soy_sauce"
    assert resource_name("human.i") == "Human"
    assert resource_name("CaO_reagent_bottle.o") == "CaO_reagent_bottle"
    assert resource_iri("bedroom.l") == "http://dbpedia.org/resource/Bedroom"


def test_counts_match_the_files(store):
    _, contents = store
    assert contents.missed and len(contents.missed) == 122
    assert contents.triples == 391  # unique kept triples of both searches
    assert contents.skipped_lines == 2  # the malformed lines of db_triple_list.txt
    assert contents.resources == 623
    assert 0 < contents.redirects < contents.resources


def test_kept_triples_use_dbpedia_predicates(store):
    built, _ = store
    assert _ask(
        built,
        "ASK { <http://dbpedia.org/resource/Salt> <http://purl.org/linguistics/gold/hypernym> "
        "<http://dbpedia.org/resource/Mineral> }",
    )
    assert _ask(
        built,
        "ASK { <http://dbpedia.org/resource/Soy_sauce> <http://dbpedia.org/ontology/ingredient> "
        "<http://dbpedia.org/resource/Soybean> }",
    )
    graphs = {q.graph_name.value for q in built.quads_for_pattern(None, None, None)}
    assert graphs == {DBPEDIA_GRAPH}


def test_missed_objects_are_no_resources(store, skillkg_root):
    built, contents = store
    for name in ("bottled_soy_sauce.o", "bagged_salt.o", "fpc_x.o"):
        assert name in contents.missed
        assert not _ask(built, f"ASK {{ <{resource_iri(name)}> ?p ?o }}")
    # descs_final.txt holds a (generated) text for them: it is not loaded as an abstract
    final = read_descriptions(construction_dir(skillkg_root) / "descs_final.txt")
    assert "bottled_soy_sauce.o" in final


def test_redirects_are_derived_from_abstracts(store):
    built, _ = store
    assert _ask(
        built,
        "ASK { <http://dbpedia.org/resource/Chopping_board> "
        "<http://dbpedia.org/ontology/wikiPageRedirects> "
        "<http://dbpedia.org/resource/Cutting_board> }",
    )


def test_derived_redirects_rule():
    text = "A cutting board (or chopping board) is a durable board on which to place material."
    assert derived_redirects(text) == ["chopping board"]
    assert derived_redirects("Toast is bread (or both) browned by heat.") == []
    assert derived_redirects("A kettle (also called a teakettle) is a pot.") == ["teakettle"]
    assert derived_redirects("No parenthesis here.") == []


def test_missing_construction_files_are_named(tmp_path):
    with pytest.raises(ConstructionDataError, match="construction"):
        list(dbpedia_quads(tmp_path, Contents()))


def test_abstracts_are_only_what_dbpedia_gave(tmp_path):
    first = tmp_path / "first_search"
    first.mkdir()
    (tmp_path / "descs_final.txt").write_text(
        "cup.o\tA cup is a small open container.\nmade of clay\n"
        "gizmo.o\tWritten by the authors.\nbare.o\tNo abstract retrieved.\n",
        encoding="utf-8",
    )
    (first / "obj_not_in_wiki.txt").write_text("gizmo.o\n", encoding="utf-8")
    (first / "obj_no_desc.txt").write_text("bare.o\n", encoding="utf-8")
    (first / "obj_desc.txt").write_text("tap.o\tA tap controls water.\n", encoding="utf-8")
    assert read_abstracts(tmp_path) == {
        "cup.o": "A cup is a small open container.\nmade of clay",
        "tap.o": "A tap controls water.",
    }
