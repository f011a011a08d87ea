"""``skillkg kb import`` / ``skillkg kb query`` against the real Neo4j test server."""

from __future__ import annotations

import json
import multiprocessing
import time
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


def _invoke(args: list[str]) -> tuple[int, str]:
    """Run the commands in this process (a spawned one: a second user at the same time)."""
    result = runner.invoke(app, args)
    return result.exit_code, result.output


@pytest.mark.neo4j
def test_two_identical_imports_at_once_both_succeed(namespace: str, connection: list[str]) -> None:
    args = ["import", "--make-drink", "--namespace", namespace, *connection]
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        answers = pool.map(_invoke, [args, args])
    assert [code for code, _ in answers] == [0, 0], answers
    created = sorted("created 175 entities" in output for _, output in answers)
    assert created == [False, True], "one imports, the other finds the work done"
    assert all("MISMATCH" not in output for _, output in answers)


def test_import_into_a_file_store(tmp_path: Path) -> None:
    address = f"sqlite:///{tmp_path / 'kb.sqlite'}"
    first = runner.invoke(app, ["import", "--make-drink", "--kb", address])
    assert first.exit_code == 0, first.output
    assert "created 175 entities and 581 triples" in first.stdout
    again = runner.invoke(app, ["import", "--make-drink", "--kb", address])
    assert again.exit_code == 0 and "created 0 entities and 0 triples" in again.stdout
    refused = runner.invoke(app, ["import", "--make-drink", "--kb", address, "--replace"])
    assert refused.exit_code == 2 and "--replace needs a Neo4j store" in refused.output
    bogus = runner.invoke(app, ["import", "--variant", "bogus", "--kb", address])
    assert bogus.exit_code == 2 and "unknown variant 'bogus'" in bogus.output


@pytest.mark.neo4j
@pytest.mark.parametrize(
    "params",
    [
        ["--cypher", "LOAD CSV FROM 'file:///etc/passwd' AS l RETURN l"],
        ["--cypher", "LOAD CSV FROM $u AS l RETURN l", "--param", "u=file:///etc/passwd"],
        ["--cypher", "CALL () { LOAD CSV FROM 'file:///etc/hostname' AS l RETURN l } RETURN l"],
    ],
)
def test_a_read_only_query_cannot_read_server_files(
    connection: list[str], params: list[str]
) -> None:
    result = runner.invoke(app, ["query", *params, *connection])
    assert result.exit_code == 2, result.output
    assert "LOAD CSV" in result.output and "--write" in result.output
    assert "root:" not in result.output


@pytest.mark.neo4j
def test_a_huge_result_is_cut_by_the_limit_quickly(connection: list[str]) -> None:
    query = ["query", "--cypher", "UNWIND range(1, 2000000) AS i RETURN i", *connection]
    begin = time.perf_counter()
    result = runner.invoke(app, [*query, "--format", "jsonl"])
    assert time.perf_counter() - begin < 15.0
    assert result.exit_code == 0, result.output
    assert [json.loads(line)["i"] for line in result.stdout.splitlines()] == list(range(1, 1001))
    assert "stopped at --limit 1000 rows" in result.stderr
    few = runner.invoke(app, [*query, "--limit", "3"])
    assert few.exit_code == 0 and "(3 rows)" in few.stdout


@pytest.mark.neo4j
def test_a_long_query_is_stopped_by_the_timeout(connection: list[str]) -> None:
    slow = "UNWIND range(1, 2000000000) AS i WITH i WHERE i < 0 RETURN count(i) AS n"
    begin = time.perf_counter()
    result = runner.invoke(app, ["query", "--cypher", slow, "--timeout", "1", *connection])
    assert time.perf_counter() - begin < 20.0
    assert result.exit_code == 2, result.output
    assert "ran past its timeout of 1 s" in result.output


@pytest.mark.neo4j
def test_the_table_stays_readable(connection: list[str]) -> None:
    wide = (
        "UNWIND range(1, 300) AS i RETURN i, "
        "CASE i WHEN 300 THEN reduce(s = '', x IN range(1, 20000) | s + 'w') ELSE 'a' END AS text"
    )
    result = runner.invoke(app, ["query", "--cypher", wide, *connection])
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    assert len(lines) == 2 + 300 + 1 and lines[-1] == "(300 rows)"
    assert max(len(line) for line in lines) <= 80
    assert lines[-2].endswith("…") and len(result.stdout) < 30_000
    full = _query(connection, wide)
    assert len(full[-1]["text"]) == 20000  # JSON keeps whole values
