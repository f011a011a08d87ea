"""``skillkg kb import`` / ``skillkg kb query`` against the real Neo4j test server."""

from __future__ import annotations

import json
import uuid
from collections.abc import Iterator
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from kg.kb_cli import parse_param, register
from kg.neo4j_server import ConnectionSettings
from kg.store import Entity
from kg.store.neo4j import Neo4jStore

runner = CliRunner()
app = typer.Typer()
register(app)


@pytest.fixture
def namespace(neo4j_settings: ConnectionSettings) -> Iterator[str]:
    name = f"test-cli-{uuid.uuid4().hex[:10]}"
    yield name
    with Neo4jStore(namespace=name) as kb:
        kb.clear()  # type: ignore[attr-defined]


@pytest.fixture
def connection(neo4j_settings: ConnectionSettings) -> list[str]:
    settings = neo4j_settings
    return ["--uri", settings.uri, "--user", settings.user, "--password", settings.password or ""]


def _query(connection: list[str], cypher: str, *params: str, write: bool = False) -> list[dict]:
    args = ["query", "--cypher", cypher, "--format", "json", *connection]
    for param in params:
        args += ["--param", param]
    result = runner.invoke(app, [*args, "--write"] if write else args)
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def test_parse_param() -> None:
    assert parse_param("k=3") == ("k", 3)
    assert parse_param("name=cup.o") == ("name", "cup.o")
    assert parse_param('xs=["a", 1]') == ("xs", ["a", 1])
    assert parse_param("s=a=b") == ("s", "a=b")
    with pytest.raises(typer.BadParameter):
        parse_param("novalue")


@pytest.mark.neo4j
def test_import_make_drink_is_checked_and_idempotent(namespace: str, connection: list[str]) -> None:
    args = ["import", "--make-drink", "--namespace", namespace, *connection]
    first = runner.invoke(app, args)
    assert first.exit_code == 0, first.output
    assert "created 175 entities and 581 triples" in first.stdout
    assert "MISMATCH" not in first.stdout
    assert any(line.split() == ["entities", "175", "175"] for line in first.stdout.splitlines())
    again = runner.invoke(app, args)
    assert again.exit_code == 0 and "created 0 entities and 0 triples" in again.stdout
    rows = _query(
        connection,
        "MATCH (n:Entity {ns: $ns}) RETURN count(n) AS n, "
        "count { (:Entity {ns: $ns})-[:NEXT]->() } AS next",
        f"ns={namespace}",
    )
    assert rows == [{"n": 175, "next": 36}]


@pytest.mark.neo4j
def test_import_exits_non_zero_on_a_count_mismatch(namespace: str, connection: list[str]) -> None:
    with Neo4jStore(namespace=namespace) as kb:
        kb.add([Entity.from_name("stray_mug.o")])
    args = ["import", "--make-drink", "--namespace", namespace, *connection]
    mismatch = runner.invoke(app, args)
    assert mismatch.exit_code == 1
    assert "MISMATCH" in mismatch.stdout and "--replace" in mismatch.output
    replaced = runner.invoke(app, [*args, "--replace"])
    assert replaced.exit_code == 0, replaced.output


@pytest.mark.neo4j
@pytest.mark.skillkg_data
def test_import_skillkg_meta(namespace: str, connection: list[str], skillkg_root: Path) -> None:
    args = ["import", "--data", str(skillkg_root), "--namespace", namespace, *connection]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert any(line.split() == ["triples", "13148", "13148"] for line in result.stdout.splitlines())


@pytest.mark.neo4j
def test_query_is_read_only_unless_write(namespace: str, connection: list[str]) -> None:
    create = "CREATE (n:Entity {ns: $ns, name: $name, layer: 'object', ktype: 'ontology'})"
    params = ["--param", f"ns={namespace}", "--param", 'name=O\'Reilly "mug" ☕.o']
    refused = runner.invoke(app, ["query", "--cypher", create, *params, *connection])
    assert refused.exit_code == 2 and "--write" in refused.output
    assert (
        _query(connection, "MATCH (n:Entity {ns: $ns}) RETURN n.name AS name", f"ns={namespace}")
        == []
    )
    _query(connection, create, f"ns={namespace}", 'name=O\'Reilly "mug" ☕.o', write=True)
    rows = _query(connection, "MATCH (n:Entity {ns: $ns}) RETURN n", f"ns={namespace}")
    assert rows[0]["n"]["labels"] == ["Entity"]
    assert rows[0]["n"]["properties"]["name"] == 'O\'Reilly "mug" ☕.o'
    listing = "MATCH (n:Entity {ns: $ns}) RETURN n.name AS name"
    table = runner.invoke(app, ["query", "--cypher", listing, *params[:2], *connection])
    assert table.exit_code == 0 and "(1 row)" in table.stdout and "☕" in table.stdout


def test_unreachable_server_is_a_clear_error() -> None:
    uri = "bolt://127.0.0.1:1"
    result = runner.invoke(app, ["query", "--cypher", "RETURN 1", "--uri", uri, "--password", "x"])
    assert result.exit_code == 2
    assert uri in result.output and "skillkg kb neo4j start" in result.output
