"""``kg.store.open(address)``: every backend from one address, bad addresses named."""

from __future__ import annotations

from pathlib import Path

import pytest

import kg.store
from kg.errors import StoreError
from kg.store import AddressError, Entity, MemoryStore, parse_address
from kg.store.rdf import RdfStore
from kg.store.sqlite import SqliteStore


def test_embedded_and_file_addresses(tmp_path: Path) -> None:
    assert isinstance(kg.store.open(), MemoryStore)
    assert isinstance(kg.store.open("memory:"), MemoryStore)
    for address in (
        f"sqlite:///{tmp_path / 'a.sqlite'}",
        tmp_path / "b.db",
        str(tmp_path / "c.sqlite3"),
    ):
        with kg.store.open(address) as kb:
            assert isinstance(kb, SqliteStore) and kb.is_empty()
            kb.add([Entity.from_name("cup.o")])
        with kg.store.open(address) as kb:  # the file keeps what was written
            assert kb.has_entity("cup.o")
    relative = parse_address("sqlite:kb/x.sqlite")
    assert relative.kind == "file" and relative.path == Path("kb/x.sqlite")


def test_rdf_addresses(tmp_path: Path) -> None:
    assert isinstance(kg.store.open("rdf:"), RdfStore)
    written = RdfStore()
    written.add([Entity.from_name("cup.o", description="white")])
    path = written.serialize(tmp_path / "kb.ttl")
    for address in (path, f"rdf:{path}", f"rdf://{path}"):
        assert kg.store.open(address).get_entity("cup.o").description == "white"
    (tmp_path / "other.ttl").write_text("<urn:a> <urn:b> <urn:c> .\n")
    with pytest.raises(StoreError, match="not a SkillKG-Gym knowledge graph"):
        kg.store.open(tmp_path / "other.ttl")


def test_neo4j_addresses_are_parsed_without_connecting() -> None:
    parsed = parse_address("bolt://reader@127.0.0.1:7687?namespace=envs&database=neo4j")
    assert (parsed.kind, parsed.uri, parsed.user) == ("neo4j", "bolt://127.0.0.1:7687", "reader")
    assert (parsed.namespace, parsed.database) == ("envs", "neo4j")
    for scheme in ("bolt+s", "bolt+ssc", "neo4j", "neo4j+s", "neo4j+ssc"):
        assert parse_address(f"{scheme}://db.example:7687").uri == f"{scheme}://db.example:7687"


@pytest.mark.parametrize(
    ("address", "message"),
    [
        ("http://127.0.0.1:7474", "unknown knowledge-base address scheme 'http'"),
        ("bolt://neo4j:secret@127.0.0.1:7687", "do not put the password in the address"),
        ("bolt://127.0.0.1:7687/neo4j", "has no path"),
        ("bolt://127.0.0.1:7687?ns=x", "unknown key"),
        ("bolt://127.0.0.1:7687?namespace=", "exactly once, with a value"),
        ("bolt://127.0.0.1:99999", "out of range"),
        ("bolt://?namespace=x", "names no host"),
        ("sqlite://host/kb.sqlite", "names no host"),
        ("sqlite:", "name a file"),
        ("memory:x", "takes nothing"),
        ("kb.txt", "not a knowledge-base address"),
        ("", "empty knowledge-base address"),
    ],
)
def test_bad_addresses_name_the_problem_and_what_is_accepted(address: str, message: str) -> None:
    with pytest.raises(AddressError, match=message):
        parse_address(address)


def test_a_missing_folder_is_named(tmp_path: Path) -> None:
    with pytest.raises(StoreError, match="does not exist"):
        kg.store.open(tmp_path / "nowhere" / "kb.sqlite")
    assert not (tmp_path / "nowhere").exists()


def test_a_file_of_another_program_is_left_alone(tmp_path: Path) -> None:
    import sqlite3

    path = tmp_path / "theirs.db"
    with sqlite3.connect(path) as conn:
        conn.execute("CREATE TABLE accounts (id INTEGER)")
    with pytest.raises(StoreError, match="another program"):
        kg.store.open(path)
    with sqlite3.connect(path) as conn:
        tables = {row[0] for row in conn.execute("SELECT name FROM sqlite_master")}
    assert tables == {"accounts"}
    (tmp_path / "text.sqlite").write_text("not a database " * 100)
    with pytest.raises(StoreError, match="not a knowledge-base file"):
        kg.store.open(tmp_path / "text.sqlite")
