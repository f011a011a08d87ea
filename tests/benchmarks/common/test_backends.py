"""Backends of the episodes: results in item order, and bad choices refused fast and clearly."""

from __future__ import annotations

import socket
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from benchmarks.cli import app
from benchmarks.common import backends
from benchmarks.common.backends import BackendError, check_backend, open_backend

runner = CliRunner()


def slow_square(x: int) -> int:
    """Later items finish first, so the order must come from the items, not the workers."""
    time.sleep(0.05 * (4 - x))
    return x * x


def test_pool_returns_results_in_item_order() -> None:
    with open_backend("pool", workers=2) as pool:
        assert pool.map(slow_square, [0, 1, 2, 3]) == [0, 1, 4, 9]
        batch = pool.submit(slow_square, [3, 2])
        assert len(batch) == 2 and batch.results() == [9, 4]
    with open_backend("pool", workers=1) as serial:
        assert serial.map(slow_square, [2, 0]) == [4, 0]
        assert serial.describe()["backend"] == "pool"


def test_ray_returns_results_in_item_order(ray_session) -> None:
    with open_backend("ray", workers=2) as ray_backend:
        assert ray_backend.map(slow_square, [0, 1, 2, 3]) == [0, 1, 4, 9]
        described = ray_backend.describe()
    assert described["backend"] == "ray" and described["cpus"] == 2
    assert ray_session.is_initialized()  # a caller's Ray session is left running


def _closed_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]  # closed again when the block ends


@pytest.mark.parametrize(
    ("name", "address", "message"),
    [
        ("spark", None, "unknown backend 'spark'; use pool or ray"),
        ("pool", "127.0.0.1:6379", "add --backend ray"),
        ("ray", "nohost", "is not HOST:PORT"),
        ("ray", "127.0.0.1:99999", "is not HOST:PORT"),
    ],
)
def test_bad_backend_choices_are_refused(name: str, address: str | None, message: str) -> None:
    with pytest.raises(BackendError, match=message):
        check_backend(name, address)


def test_an_unreachable_address_is_refused_within_seconds() -> None:
    pytest.importorskip("ray")
    port = _closed_port()
    begin = time.perf_counter()
    with pytest.raises(BackendError, match=f"no Ray cluster answers at 127.0.0.1:{port}"):
        check_backend("ray", f"127.0.0.1:{port}")
    assert time.perf_counter() - begin < 10


def test_ray_missing_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(backends, "ray_installed", lambda: False)
    with pytest.raises(BackendError, match=r"pip install 'skillkg-gym\[ray\]'"):
        check_backend("ray")


@pytest.mark.parametrize(
    "command",
    [
        ["bench", "skill-transfer", "--execution", "physics", "--agents", "pattern"],
        ["bench", "oracle", "--templates", "Stir_Milk_a"],
        ["leaderboard", "--quick", "--stages", "skill-transfer"],
    ],
)
@pytest.mark.parametrize("problem", ["missing", "unreachable"])
def test_the_commands_refuse_a_bad_ray_backend_and_write_nothing(
    command: list[str], problem: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("SKILLKG_RUNS", str(tmp_path / "runs"))
    if problem == "missing":
        monkeypatch.setattr(backends, "ray_installed", lambda: False)
        extra, expected = [], "pip install 'skillkg-gym[ray]'"
    else:
        pytest.importorskip("ray")
        extra, expected = ["--address", f"127.0.0.1:{_closed_port()}"], "no Ray cluster answers"
    begin = time.perf_counter()
    result = runner.invoke(app, [*command, "--backend", "ray", *extra])
    assert result.exit_code == 2, result.output
    assert expected in result.output and "Traceback" not in result.output
    assert time.perf_counter() - begin < 10
    assert not (tmp_path / "runs").exists()  # no run directory, nothing written


def test_a_port_that_is_not_a_ray_head_is_refused_within_seconds(tmp_path: Path) -> None:
    """A listening socket that never speaks Ray: joining gives up after CONNECT_TIMEOUT_S."""
    pytest.importorskip("ray")
    script = textwrap.dedent(
        """
        import socket, sys, time
        from benchmarks.common.backends import BackendError, RayBackend
        server = socket.create_server(("127.0.0.1", 0))
        address = f"127.0.0.1:{server.getsockname()[1]}"
        import ray  # the import is not the join's time
        begin = time.perf_counter()
        try:
            RayBackend(1, address).__enter__()
        except BackendError as error:
            print(f"{time.perf_counter() - begin:.1f}", error)
            sys.exit(0)
        sys.exit("joined a socket that is not a Ray head")
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stdout + done.stderr
    seconds, _, message = done.stdout.strip().partition(" ")
    assert "could not join the Ray cluster" in message
    assert float(seconds) < backends.CONNECT_TIMEOUT_S + 2
