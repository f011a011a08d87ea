"""SPARQL sources and retrieval as the SkillKG authors did it."""

from __future__ import annotations

import socket
import time

import pytest

from kg.sparql_server.dataset import build_store, read_triples, resource_name
from kg.update.external import (
    DBR,
    EndpointUnavailableError,
    ExternalKBError,
    HttpEndpoint,
    LocalEndpoint,
    entity_name,
    known_names,
    retrieve,
)


@pytest.fixture(scope="module")
def local(skillkg_root):
    store, _ = build_store(skillkg_root, wordnet=False)
    return LocalEndpoint(store)


@pytest.fixture(scope="module")
def kb_names(skillkg_root):
    from kg.datasets import load_skillkg

    kb = load_skillkg(skillkg_root, "meta").to_knowledge_base()
    return sorted(e.name for e in kb.entities())


def _kept(root):
    rows = read_triples(root / "construction" / "first_search" / "db_triple_list.txt")[0]
    rows += read_triples(root / "construction" / "second_search" / "db_triple_list2.txt")[0]
    return {(h, r, resource_name(t)) for h, r, t in rows if r in ("hypernym", "ingredient")}


@pytest.mark.skillkg_data
def test_retrieval_reproduces_the_authors_kept_triples(local, kb_names, skillkg_root):
    objects = [n for n in kb_names if n[-2:] in (".o", ".i", ".l")]
    found = retrieve(local, objects)
    got = {(n, rel, iri[len(DBR) :]) for n, r in found.items() for rel, iri, _ in r.facts}
    kept = {t for t in _kept(skillkg_root) if t[0] in set(objects)}
    assert got == kept
    assert sum(r.resource is None for r in found.values()) == 122  # string matching misses
    assert found["bottled_soy_sauce.o"].resource is None
    assert found["salt.o"].abstract.startswith("Salt is")


@pytest.mark.skillkg_data
def test_redirects_are_followed(local):
    found = retrieve(local, ["chopping_board.o", "cutting_board.o"])
    assert found["chopping_board.o"].resource == DBR + "Cutting_board"
    assert found["chopping_board.o"].redirected and not found["cutting_board.o"].redirected
    assert found["chopping_board.o"].facts == found["cutting_board.o"].facts


def test_entity_names_reuse_the_kb_layers():
    known = known_names(["room.l", "drink.a", "salt.o", "Fe.o"])
    assert entity_name(DBR + "Room", known) == "room.l"
    assert entity_name(DBR + "Drink", known) == "drink.o"  # never an action
    assert entity_name(DBR + "Jinhua_ham", known) == "jinhua_ham.o"
    assert entity_name(DBR + "Fe", known) == "Fe.o"


def test_an_endpoint_that_is_down_fails_fast():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]  # closed again below: nothing listens there
    source = HttpEndpoint(f"http://127.0.0.1:{port}/query", timeout_s=2.0)
    begin = time.monotonic()
    with pytest.raises(EndpointUnavailableError, match="no SPARQL endpoint answers"):
        retrieve(source, ["salt.o"])
    assert time.monotonic() - begin < 3.0


def test_a_bad_endpoint_url_is_named():
    with pytest.raises(ExternalKBError, match="not a SPARQL endpoint URL"):
        HttpEndpoint("ftp://example/query")


@pytest.mark.sparql
@pytest.mark.skillkg_data
def test_the_server_answers_like_the_local_store(sparql_endpoint, local):
    names = ["salt.o", "soy_sauce.o", "chopping_board.o", "bottled_soy_sauce.o", "bedroom.l"]
    over_http = retrieve(HttpEndpoint(sparql_endpoint), names)
    in_process = retrieve(local, names)
    for name in names:
        assert over_http[name].resource == in_process[name].resource
        assert over_http[name].facts == in_process[name].facts


def test_names_with_iri_illegal_characters_are_encoded(local):
    found = retrieve(local, ['odd"name{x}.o', "salt.o"])
    assert found['odd"name{x}.o'].resource is None
    assert found["salt.o"].resource == DBR + "Salt"
