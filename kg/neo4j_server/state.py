"""The state file of the Neo4j development server, and checks on its process.

The state file (``server.json``, mode 0600: it holds the password) is written when the launcher
has been started and again once Bolt answers; it is removed by :func:`~kg.neo4j_server.stop`
and whenever it is found to name a process that is gone (a stale file).
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from kg.neo4j_server.errors import Neo4jServerError
from kg.neo4j_server.paths import LAUNCHER_MARKER, ServerPaths


@dataclass(frozen=True)
class ServerInfo:
    """A Neo4j development server, as its state file records it.

    Args:
        pid: Process id of the launcher (a JVM).
        port: The Bolt port on 127.0.0.1.
        uri: The Bolt URI, e.g. ``bolt://127.0.0.1:7687``.
        user: The user name.
        password: The password (not shown in ``repr``).
        home: The Neo4j home: ``data/`` holds the store.
        log_file: The launcher's stdout and stderr.
        started_at: When it was started (ISO 8601, UTC).
        neo4j_version: The Neo4j version, once it has reported it.
        ready: Whether Bolt answered with these credentials (at the last check).
    """

    pid: int
    port: int
    uri: str
    user: str
    password: str = field(repr=False)
    home: str
    log_file: str
    started_at: str
    neo4j_version: str | None = None
    ready: bool = False

    @property
    def data_dir(self) -> Path:
        """The store's directory."""
        return Path(self.home) / "data"

    def to_json(self) -> dict[str, Any]:
        """Returns the fields as a JSON-ready dict (password included)."""
        return asdict(self)

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> ServerInfo:
        """Builds a :class:`ServerInfo` from :meth:`to_json` output, ignoring unknown keys."""
        names = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in data.items() if k in names})


def write_private(path: Path, text: str) -> None:
    """Writes ``text`` to ``path`` atomically, readable by the owner only (mode 0600)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        os.fchmod(fd, 0o600)
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_state(path: Path, info: ServerInfo) -> None:
    """Writes the state file (mode 0600)."""
    write_private(path, json.dumps(info.to_json(), indent=2) + "\n")


def read_state(path: Path) -> ServerInfo | None:
    """Reads the state file.

    Returns:
        The recorded server, or ``None`` if there is no state file.

    Raises:
        Neo4jServerError: The file exists but is not a state file (names it; delete it).
    """
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        return None
    try:
        return ServerInfo.from_json(json.loads(text))
    except (ValueError, TypeError) as e:
        raise Neo4jServerError(
            f"{path}: not a Neo4j server state file ({e}); delete it if no server is running"
        ) from e


def remove_state(path: Path) -> None:
    """Removes the state file, if any."""
    with contextlib.suppress(FileNotFoundError):
        path.unlink()


def remove_connection_file(paths: ServerPaths) -> None:
    """Removes the connection file clients read (the server is gone or going)."""
    with contextlib.suppress(FileNotFoundError):
        paths.connection_file.unlink()


def _proc_file(pid: int, name: str) -> bytes | None:
    try:
        return Path(f"/proc/{pid}/{name}").read_bytes()
    except OSError:
        return None


def pid_alive(pid: int) -> bool:
    """Whether process ``pid`` exists and is not a zombie.

    A child of this process that has exited is reaped here, so that it does not linger as a
    zombie that ``kill(pid, 0)`` would still report.
    """
    if pid <= 0:
        return False
    with contextlib.suppress(ChildProcessError, OSError):
        done, _ = os.waitpid(pid, os.WNOHANG)
        if done == pid:
            return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass  # exists, owned by someone else
    stat = _proc_file(pid, "stat")
    if stat is not None:
        # "pid (comm) S ...": the state letter follows the last ')'.
        state = stat[stat.rfind(b")") + 2 : stat.rfind(b")") + 3]
        if state in (b"Z", b"X"):
            return False
    return True


def is_launcher(pid: int) -> bool:
    """Whether ``pid`` is a live launcher process (guards against a reused pid).

    Where ``/proc`` cannot be read the command line is not checked, and a live pid counts.
    """
    if not pid_alive(pid):
        return False
    cmdline = _proc_file(pid, "cmdline")
    if cmdline is None:
        return True
    return LAUNCHER_MARKER.encode() in cmdline


def live_server(path: Path) -> ServerInfo | None:
    """Returns the server the state file names if its launcher still runs.

    A state file naming a process that is gone (or a pid now used by another program) is
    stale: it is removed and ``None`` is returned.
    """
    info = read_state(path)
    if info is None:
        return None
    if is_launcher(info.pid):
        return info
    remove_state(path)
    remove_connection_file(ServerPaths(path.parent))
    return None
