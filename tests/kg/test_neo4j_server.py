"""The Neo4j development server: state-file logic (no Java) and a live server (``neo4j``)."""

from __future__ import annotations

import os
import shutil
import socket
import stat
import subprocess
import sys
import time
import uuid
from collections.abc import Iterator
from pathlib import Path

import pytest
from typer.testing import CliRunner

from kg.neo4j_server import (
    AlreadyRunningError,
    BoltAuthError,
    ConnectionSettings,
    Neo4jServerError,
    ServerInfo,
    check_bolt,
    connection_settings,
    server,
    status,
    stop,
)
from kg.neo4j_server.build import is_up_to_date, source_hash
from kg.neo4j_server.cli import neo4j_app
from kg.neo4j_server.paths import LAUNCHER_MARKER, LAUNCHER_SOURCE, ServerPaths
from kg.neo4j_server.settings import export_lines
from kg.neo4j_server.state import pid_alive, read_state, write_private, write_state
from kg.store.neo4j_settings import Neo4jSettingsError, load_settings, write_connection_file

# --------------------------------------------------------------------------- helpers


class _BuildCalledError(Exception):
    """Raised by the stand-in for the Maven build: start() got past its checks."""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _info(pid: int, cache: Path, port: int = 7687) -> ServerInfo:
    paths = ServerPaths.for_cache(cache)
    return ServerInfo(
        pid=pid,
        port=port,
        uri=f"bolt://127.0.0.1:{port}",
        user="neo4j",
        password="pa'ss\"word-1",
        home=str(paths.home),
        log_file=str(paths.log_file),
        started_at="2026-01-01T00:00:00+00:00",
    )


@pytest.fixture
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """An empty cache root; the SKILLKG_NEO4J_* variables cleared; no Maven build possible."""
    for name in ("SKILLKG_NEO4J_URI", "SKILLKG_NEO4J_USER", "SKILLKG_NEO4J_PASSWORD"):
        monkeypatch.delenv(name, raising=False)

    def no_build(*args: object, **kwargs: object) -> None:
        raise _BuildCalledError

    monkeypatch.setattr(server, "ensure_launcher", no_build)
    return tmp_path / "cache"


@pytest.fixture
def fake_launcher() -> Iterator[subprocess.Popen[bytes]]:
    """A live process whose command line carries the launcher's marker."""
    proc = subprocess.Popen(
        [sys.executable, "-c", "import time; time.sleep(120)", LAUNCHER_MARKER],
        stdin=subprocess.DEVNULL,
    )
    yield proc
    proc.kill()
    proc.wait()


def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


# --------------------------------------------------------------------------- state file


def test_state_file_round_trip_is_private(cache: Path) -> None:
    path = ServerPaths.for_cache(cache).state_file
    info = _info(1234, cache)
    write_state(path, info)
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    assert read_state(path) == info
    assert "pa'ss" not in repr(info)


def test_unreadable_state_file_names_itself(cache: Path) -> None:
    path = ServerPaths.for_cache(cache).state_file
    path.parent.mkdir(parents=True)
    path.write_text("not json")
    with pytest.raises(Neo4jServerError, match=r"server\.json"):
        read_state(path)


def test_start_refuses_when_state_names_a_live_launcher(
    cache: Path, fake_launcher: subprocess.Popen[bytes]
) -> None:
    paths = ServerPaths.for_cache(cache)
    write_state(paths.state_file, _info(fake_launcher.pid, cache))
    with pytest.raises(AlreadyRunningError) as err:
        server.start(port=_free_port(), cache_dir=cache, log=lambda _: None)
    assert str(fake_launcher.pid) in str(err.value)
    assert "bolt://127.0.0.1:7687" in str(err.value)
    assert "stop" in str(err.value)
    assert paths.state_file.exists(), "the running server's state must be kept"


def test_start_cleans_a_stale_state_file(cache: Path) -> None:
    paths = ServerPaths.for_cache(cache)
    write_state(paths.state_file, _info(_dead_pid(), cache))
    messages: list[str] = []
    with pytest.raises(_BuildCalledError):  # got past the checks to the build
        server.start(port=_free_port(), cache_dir=cache, log=messages.append)
    assert not paths.state_file.exists()
    assert any("stale" in m for m in messages)


def test_a_reused_pid_is_not_taken_for_the_launcher(cache: Path) -> None:
    paths = ServerPaths.for_cache(cache)
    write_state(paths.state_file, _info(os.getpid(), cache))  # alive, but pytest
    assert status(cache_dir=cache) is None
    assert not paths.state_file.exists()


def test_start_refuses_a_taken_port(cache: Path) -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        with pytest.raises(Neo4jServerError, match=f"port {port}.*in use"):
            server.start(port=port, cache_dir=cache, log=lambda _: None)


def test_start_rejects_a_short_password(cache: Path) -> None:
    with pytest.raises(Neo4jServerError, match="at least 8 characters"):
        server.start(port=_free_port(), password="short", cache_dir=cache, log=lambda _: None)


def test_stop_and_status_without_a_server(cache: Path) -> None:
    assert status(cache_dir=cache) is None
    assert stop(cache_dir=cache, log=lambda _: None) is None


def test_stop_terminates_the_launcher_and_removes_the_state(
    cache: Path, fake_launcher: subprocess.Popen[bytes]
) -> None:
    paths = ServerPaths.for_cache(cache)
    write_state(paths.state_file, _info(fake_launcher.pid, cache))
    stopped = stop(cache_dir=cache, timeout_s=10, log=lambda _: None)
    assert stopped is not None and stopped.pid == fake_launcher.pid
    assert not pid_alive(fake_launcher.pid)
    assert not paths.state_file.exists()


# --------------------------------------------------------------------------- password, settings


def test_password_precedence_and_persistence(cache: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    paths = ServerPaths.for_cache(cache)
    paths.root.mkdir(parents=True)
    generated = server.resolve_password(paths, None)
    assert len(generated) >= 20
    assert stat.S_IMODE(paths.password_file.stat().st_mode) == 0o600
    assert server.resolve_password(paths, None) == generated, "kept for the store"
    monkeypatch.setenv("SKILLKG_NEO4J_PASSWORD", "from-the-env")
    assert server.resolve_password(paths, None) == "from-the-env"
    assert server.resolve_password(paths, "from-the-arg") == "from-the-arg"


def test_connection_settings_sources(cache: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("SKILLKG_CACHE", str(cache))
    default = connection_settings(cache)
    assert (default.uri, default.user, default.source) == (
        "bolt://127.0.0.1:7687",
        "neo4j",
        "default",
    )
    assert default.password is None

    write_state(ServerPaths.for_cache(cache).state_file, _info(1, cache, port=7999))
    from_state = connection_settings(cache)
    assert from_state.source == "state"
    assert from_state.uri == "bolt://127.0.0.1:7999"
    assert from_state.password == "pa'ss\"word-1"

    paths = ServerPaths.for_cache(cache)
    write_private(paths.password_file, "from-the-file\n")
    write_connection_file(
        paths.connection_file, "bolt://127.0.0.1:7998", "tester", paths.password_file
    )
    from_file = connection_settings(cache)
    assert (from_file.uri, from_file.user, from_file.password) == (
        "bolt://127.0.0.1:7998",
        "tester",
        "from-the-file",
    )
    assert str(paths.connection_file) in from_file.source

    monkeypatch.setenv("SKILLKG_NEO4J_URI", "bolt://example.invalid:1")
    monkeypatch.setenv("SKILLKG_NEO4J_PASSWORD", "env-password")
    from_env = connection_settings(cache)
    assert (from_env.source, from_env.user, from_env.password) == (
        "SKILLKG_NEO4J_URI",
        "neo4j",
        "env-password",
    )
    monkeypatch.delenv("SKILLKG_NEO4J_PASSWORD")
    with pytest.raises(
        Neo4jSettingsError, match="no password for the Neo4j server at bolt://example"
    ):
        load_settings(cache_dir=cache)  # the file's password is never sent to another server


def test_export_lines_read_the_password_from_its_file(tmp_path: Path) -> None:
    password = 'it\'s "odd" $HOME `x` \\ é'
    secret = tmp_path / "pass word"
    secret.write_text(password + "\n")
    lines = export_lines("bolt://127.0.0.1:7687", "neo4j", secret)
    assert [line.split("=", 1)[0] for line in lines] == [
        "export SKILLKG_NEO4J_URI",
        "export SKILLKG_NEO4J_USER",
        "export SKILLKG_NEO4J_PASSWORD",
    ]
    assert password not in "\n".join(lines) and "odd" not in "\n".join(lines)
    out = subprocess.run(
        ["sh", "-c", "\n".join(lines) + '\nprintf %s "$SKILLKG_NEO4J_PASSWORD"'],
        capture_output=True,
        text=True,
        check=True,
    )
    assert out.stdout == password


# --------------------------------------------------------------------------- build cache, CLI


def test_source_hash_tracks_the_launcher_sources(tmp_path: Path) -> None:
    copy = tmp_path / "launcher"
    shutil.copytree(LAUNCHER_SOURCE, copy, ignore=shutil.ignore_patterns("target"))
    before = source_hash(copy)
    assert before == source_hash(LAUNCHER_SOURCE)
    java = next((copy / "src").rglob("Launcher.java"))
    java.write_text(java.read_text() + "\n// changed\n")
    assert source_hash(copy) != before
    assert not is_up_to_date(ServerPaths(tmp_path / "neo4j"), before)


def test_cli_status_and_start_exit_codes(
    cache: Path, fake_launcher: subprocess.Popen[bytes]
) -> None:
    runner = CliRunner()
    result = runner.invoke(neo4j_app, ["status", "--cache-dir", str(cache)])
    assert result.exit_code == 3
    assert "no Neo4j server running" in result.stdout

    write_state(ServerPaths.for_cache(cache).state_file, _info(fake_launcher.pid, cache))
    result = runner.invoke(neo4j_app, ["start", "--cache-dir", str(cache)])
    assert result.exit_code == 1
    assert "already running" in result.stderr
    assert result.stdout == "", "nothing for eval on failure"


def test_start_and_env_never_print_the_password(
    cache: Path, fake_launcher: subprocess.Popen[bytes], monkeypatch: pytest.MonkeyPatch
) -> None:
    info = _info(fake_launcher.pid, cache)
    paths = ServerPaths.for_cache(cache)
    write_state(paths.state_file, info)
    write_private(paths.password_file, info.password + "\n")
    monkeypatch.setattr(server, "start", lambda **kwargs: info)
    runner = CliRunner()
    for command in ("start", "env"):
        result = runner.invoke(neo4j_app, [command, "--cache-dir", str(cache)])
        assert result.exit_code == 0, result.output
        assert "pa'ss" not in result.stdout and "pa'ss" not in result.stderr
        assert str(paths.password_file) in result.stdout
        shell = subprocess.run(
            ["sh", "-c", result.stdout + 'printf %s "$SKILLKG_NEO4J_PASSWORD"'],
            capture_output=True,
            text=True,
            check=True,
        )
        assert shell.stdout == info.password
    assert (
        f"password in {paths.password_file}"
        in runner.invoke(neo4j_app, ["start", "--cache-dir", str(cache)]).stderr
    )


# --------------------------------------------------------------------------- live server


@pytest.mark.neo4j
def test_bolt_answers_return_1(neo4j_driver) -> None:
    records, _, _ = neo4j_driver.execute_query("RETURN 1 AS one")
    assert [r["one"] for r in records] == [1]


@pytest.mark.neo4j
def test_a_wrong_password_is_refused_quickly(neo4j_settings: ConnectionSettings) -> None:
    started = time.monotonic()
    with pytest.raises(BoltAuthError, match="refused the credentials") as err:
        check_bolt(neo4j_settings.uri, neo4j_settings.user, "not-the-password", timeout_s=5.0)
    assert time.monotonic() - started < 5.0
    assert "unauthorized" in str(err.value).lower()


@pytest.mark.neo4j
def test_node_with_awkward_name_round_trips(neo4j_driver) -> None:
    name = 'O\'Brien "quoted" back\\slash \\n `tick` café ☕ 中文 — end'
    token = uuid.uuid4().hex
    try:
        records, _, _ = neo4j_driver.execute_query(
            "CREATE (n:SkillkgServerSelfTest {name: $name, token: $token}) RETURN n.name AS name",
            name=name,
            token=token,
            database_="neo4j",
        )
        assert records[0]["name"] == name
        records, _, _ = neo4j_driver.execute_query(
            "MATCH (n:SkillkgServerSelfTest {name: $name}) WHERE n.token = $token "
            "RETURN count(n) AS n",
            name=name,
            token=token,
            database_="neo4j",
        )
        assert records[0]["n"] == 1
    finally:
        neo4j_driver.execute_query(
            "MATCH (n:SkillkgServerSelfTest {token: $token}) DELETE n",
            token=token,
            database_="neo4j",
        )
    records, _, _ = neo4j_driver.execute_query(
        "MATCH (n:SkillkgServerSelfTest {token: $token}) RETURN count(n) AS n",
        token=token,
        database_="neo4j",
    )
    assert records[0]["n"] == 0


@pytest.mark.neo4j
def test_the_server_reads_no_local_files_even_for_writes(neo4j_driver) -> None:
    """``LOAD CSV`` from file URLs is off on the test server (a read-only session allows it)."""
    from neo4j.exceptions import ClientError

    with pytest.raises(ClientError, match="allow_csv_import_from_file_urls") as caught:
        neo4j_driver.execute_query(
            "LOAD CSV FROM 'file:///etc/passwd' AS line RETURN line LIMIT 1", database_="neo4j"
        )
    assert "root:" not in str(caught.value)
