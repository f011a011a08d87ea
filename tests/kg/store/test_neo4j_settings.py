"""Settings of the Neo4j store: arguments, environment, the connection file, clear errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from kg.store.neo4j import Neo4jStore
from kg.store.neo4j_settings import (
    Neo4jSettingsError,
    connection_file,
    load_settings,
    write_connection_file,
)


@pytest.fixture
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    for name in ("URI", "USER", "PASSWORD", "DATABASE", "CONNECT_TIMEOUT"):
        monkeypatch.delenv(f"SKILLKG_NEO4J_{name}", raising=False)
    monkeypatch.setenv("SKILLKG_CACHE", str(tmp_path))
    return tmp_path


def test_no_password_says_where_to_set_it(cache: Path) -> None:
    with pytest.raises(Neo4jSettingsError) as caught:
        Neo4jStore()
    message = str(caught.value)
    assert "no password for the Neo4j server at bolt://127.0.0.1:7687" in message
    assert "SKILLKG_NEO4J_PASSWORD" in message and "--password" in message
    assert "skillkg kb neo4j start" in message and str(connection_file()) in message


def test_a_uri_that_is_not_bolt_is_named(cache: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("SKILLKG_NEO4J_URI", "http://127.0.0.1:7474")
    with pytest.raises(
        Neo4jSettingsError, match=r"'http://127.0.0.1:7474' \(from SKILLKG_NEO4J_URI\)"
    ):
        Neo4jStore(password="x" * 8)
    with pytest.raises(Neo4jSettingsError, match="speaks Bolt"):
        load_settings("localhost:7687", password="x")


def test_order_of_the_sources(cache: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    secret = cache / "password"
    secret.write_text("from-the-file\n")
    write_connection_file(connection_file(), "bolt://127.0.0.1:7611", "tester", secret)
    from_file = load_settings()
    assert (from_file.uri, from_file.user, from_file.password) == (
        "bolt://127.0.0.1:7611",
        "tester",
        "from-the-file",
    )
    assert "from-the-file" not in repr(from_file)
    assert load_settings("bolt://127.0.0.1:7611", password="given").password == "given"
    with pytest.raises(Neo4jSettingsError, match="no password"):
        load_settings("bolt://elsewhere:7687")  # the file's password stays with its server
    monkeypatch.setenv("SKILLKG_NEO4J_URI", "bolt://env.example:7687")
    monkeypatch.setenv("SKILLKG_NEO4J_PASSWORD", "from-env")
    monkeypatch.setenv("SKILLKG_NEO4J_DATABASE", "kb")
    monkeypatch.setenv("SKILLKG_NEO4J_CONNECT_TIMEOUT", "2.5")
    from_env = load_settings()
    assert (from_env.uri, from_env.user, from_env.password) == (
        "bolt://env.example:7687",
        "neo4j",
        "from-env",
    )
    assert (from_env.database, from_env.connect_timeout_s, from_env.source) == (
        "kb",
        2.5,
        "SKILLKG_NEO4J_URI",
    )
    monkeypatch.setenv("SKILLKG_NEO4J_CONNECT_TIMEOUT", "soon")
    with pytest.raises(Neo4jSettingsError, match="not a number of seconds"):
        load_settings()


def test_a_broken_connection_file_is_named(cache: Path) -> None:
    path = connection_file()
    path.parent.mkdir(parents=True)
    path.write_text("{not json")
    with pytest.raises(Neo4jSettingsError, match="is not a Neo4j connection file"):
        load_settings()


def test_the_store_does_not_import_the_server_package() -> None:
    import os
    import subprocess
    import sys

    root = str(Path(__file__).resolve().parents[3])
    env = {**os.environ, "PYTHONPATH": root}
    code = (
        "import sys, kg.store, kg.store.neo4j, kg.store.sqlite, kg.store.neo4j_query; "
        "print(any(m.startswith('kg.neo4j_server') for m in sys.modules))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env, cwd=root
    )
    assert out.stdout.strip() == "False"
