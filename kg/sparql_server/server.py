"""Start, stop and check the SPARQL development server (Oxigraph, read-only, on loopback).

:func:`start` builds the endpoint's store from the SkillKG construction files and WordNet
(:mod:`kg.sparql_server.dataset`; cached by a digest of the source files), starts
``oxigraph serve-read-only`` detached on ``127.0.0.1`` (it outlives the caller; output to
``server.log``), records it in a state file and returns once a SPARQL query is answered.
:func:`stop` ends it (SIGTERM, SIGKILL after a timeout). One server per cache directory; see
:mod:`kg.sparql_server.paths`. The endpoint speaks the SPARQL 1.1 protocol at
``http://127.0.0.1:<port>/query`` (GET or POST; JSON results).
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.parse
import urllib.request
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass, fields, replace
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from kg.errors import KGError
from kg.neo4j_server.state import pid_alive, remove_state, write_private
from kg.sparql_server.dataset import build_store, construction_dir, source_digest
from kg.sparql_server.paths import DEFAULT_HOST, DEFAULT_PORT, SERVER_MARKER, ServerPaths

Log = Callable[[str], None]
_POLL_S = 0.2  # s between readiness probes
#: Environment variable naming the SkillKG dataset root (as everywhere in the project).
ENV_DATA = "SKILLKG_DATA"


class SparqlServerError(KGError, RuntimeError):
    """The SPARQL development server cannot be built, started, reached or stopped."""


class AlreadyRunningError(SparqlServerError):
    """A server started from the same cache directory is still running."""


@dataclass(frozen=True)
class ServerInfo:
    """A SPARQL development server, as its state file records it.

    Args:
        pid: Process id of the Oxigraph server.
        port: Its port on 127.0.0.1.
        endpoint: The SPARQL query URL, e.g. ``http://127.0.0.1:7878/query``.
        store: The Oxigraph store directory it serves.
        digest: Digest of the source files the store was built from.
        log_file: The server's stdout and stderr.
        started_at: When it was started (ISO 8601, UTC).
        contents: Counts of the DBpedia graph (resources, abstracts, triples, redirects).
        ready: Whether it answered a query (at the last check).
    """

    pid: int
    port: int
    endpoint: str
    store: str
    digest: str
    log_file: str
    started_at: str
    contents: dict[str, int]
    ready: bool = False

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> ServerInfo:
        """Builds a :class:`ServerInfo` from its JSON, ignoring unknown keys."""
        names = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in data.items() if k in names})


def _stderr(message: str) -> None:
    print(f"[sparql] {message}", file=sys.stderr, flush=True)


def probe(endpoint: str, timeout_s: float = 3.0) -> bool:
    """Whether ``endpoint`` answers ``ASK {}`` with SPARQL JSON results within ``timeout_s``."""
    url = endpoint + "?" + urllib.parse.urlencode({"query": "ASK {}"})
    request = urllib.request.Request(url, headers={"Accept": "application/sparql-results+json"})
    try:
        with urllib.request.urlopen(request, timeout=timeout_s) as response:
            return "boolean" in json.loads(response.read().decode("utf-8"))
    except (OSError, ValueError, urllib.error.URLError):
        return False


def port_in_use(host: str, port: int) -> bool:
    """Whether something accepts TCP connections on ``host:port``."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.settimeout(0.5)
        return sock.connect_ex((host, port)) == 0


def find_oxigraph() -> str:
    """The ``oxigraph`` executable of this environment (PyPI package ``oxigraph``).

    Raises:
        SparqlServerError: It is not installed.
    """
    beside = Path(sys.executable).parent / "oxigraph"
    found = str(beside) if beside.is_file() else shutil.which("oxigraph")
    if not found:
        raise SparqlServerError(
            "the Oxigraph server is not installed: pip install oxigraph (see constraints.txt)"
        )
    return found


@contextlib.contextmanager
def _locked(paths: ServerPaths) -> Iterator[None]:
    paths.root.mkdir(mode=0o700, parents=True, exist_ok=True)
    with paths.lock_file.open("a") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def _read_state(path: Path) -> ServerInfo | None:
    try:
        return ServerInfo.from_json(json.loads(path.read_text(encoding="utf-8")))
    except FileNotFoundError:
        return None
    except (ValueError, TypeError) as e:
        raise SparqlServerError(
            f"{path}: not a SPARQL server state file ({e}); delete it if no server is running"
        ) from e


def _write_state(path: Path, info: ServerInfo) -> None:
    write_private(path, json.dumps(asdict(info), indent=2) + "\n")


def _is_ours(info: ServerInfo) -> bool:
    """Whether the state's pid is a live Oxigraph server serving its store (not a reused pid)."""
    if not pid_alive(info.pid):
        return False
    try:
        cmdline = Path(f"/proc/{info.pid}/cmdline").read_bytes()
    except OSError:
        return True
    return SERVER_MARKER.encode() in cmdline and info.store.encode() in cmdline


def _live(paths: ServerPaths, log: Log | None = None) -> ServerInfo | None:
    info = _read_state(paths.state_file)
    if info is None:
        return None
    if _is_ours(info):
        return info
    if log is not None:
        log(f"removing a stale state file: pid {info.pid} ({info.endpoint}) is not running")
    remove_state(paths.state_file)
    return None


def _data_root(data: str | os.PathLike[str] | None) -> Path:
    if data is not None:
        return Path(data)
    env = os.environ.get(ENV_DATA)
    if not env:
        raise SparqlServerError(
            f"no SkillKG data: pass --data (the dataset root or its construction/) or set "
            f"${ENV_DATA}"
        )
    return Path(env)


def ensure_store(
    paths: ServerPaths, data: Path, wordnet: Path | None, log: Log, include_wordnet: bool = True
) -> tuple[Path, str, dict[str, int]]:
    """Builds the store for the current source files unless it exists (removes older ones)."""
    digest = source_digest(data, wordnet if include_wordnet else None, include_wordnet)
    target = paths.store(digest)
    counts_file = target / "skillkg-contents.json"
    if counts_file.is_file():
        return target, digest, json.loads(counts_file.read_text(encoding="utf-8"))
    for old in paths.root.glob("store-*"):
        shutil.rmtree(old, ignore_errors=True)
    tmp = paths.root / f".build-{os.getpid()}"
    shutil.rmtree(tmp, ignore_errors=True)
    log(f"building the endpoint's store from {construction_dir(data)} and WordNet")
    started = time.monotonic()
    store, contents = build_store(data, tmp, wordnet, wordnet=include_wordnet)
    del store  # closes the RocksDB files before the move
    counts = {
        k: getattr(contents, k)
        for k in ("resources", "abstracts", "triples", "redirects", "skipped_lines")
    }
    counts["missed"] = len(contents.missed)
    counts["wordnet"] = int(include_wordnet)
    (tmp / "skillkg-contents.json").write_text(json.dumps(counts) + "\n", encoding="utf-8")
    os.replace(tmp, target)
    log(f"store built in {time.monotonic() - started:.1f} s: {counts}")
    return target, digest, counts


def _spawn(cmd: list[str], log_file: Path) -> int:
    """Starts ``cmd`` detached (own session, not our child) and returns its pid."""
    script = 'log=$1; shift; "$@" </dev/null >>"$log" 2>&1 & echo $!'
    out = subprocess.run(
        ["sh", "-c", script, "sh", str(log_file), *cmd],
        capture_output=True,
        text=True,
        start_new_session=True,
        check=False,
    )
    if out.returncode != 0 or not out.stdout.strip().isdigit():
        raise SparqlServerError(f"could not start {cmd[0]}: {out.stderr.strip() or out.stdout}")
    return int(out.stdout.strip())


def _terminate(pid: int, timeout_s: float) -> bool:
    with contextlib.suppress(ProcessLookupError):
        os.kill(pid, signal.SIGTERM)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if not pid_alive(pid):
            return True
        time.sleep(0.05)
    with contextlib.suppress(ProcessLookupError):
        os.kill(pid, signal.SIGKILL)
    deadline = time.monotonic() + 10.0
    while pid_alive(pid):
        if time.monotonic() > deadline:
            raise SparqlServerError(f"the SPARQL server (pid {pid}) survives SIGKILL")
        time.sleep(0.05)
    return False


def _tail(path: Path, lines: int = 20) -> str:
    try:
        return "\n".join(path.read_text(errors="replace").splitlines()[-lines:]) or "(empty log)"
    except OSError:
        return "(no log)"


def start(
    port: int = DEFAULT_PORT,
    data: str | os.PathLike[str] | None = None,
    wordnet: str | os.PathLike[str] | None = None,
    cache_dir: str | os.PathLike[str] | None = None,
    timeout_s: float = 30.0,
    *,
    include_wordnet: bool = True,
    log: Log = _stderr,
) -> ServerInfo:
    """Builds the store if needed, starts the server and waits until it answers a query.

    Args:
        port: Port on 127.0.0.1.
        data: SkillKG dataset root or its ``construction/`` (default ``$SKILLKG_DATA``).
        wordnet: WordNet ``dict`` directory (default ``$SKILLKG_WORDNET`` or Debian's).
        cache_dir: Cache root; the server's files go under ``<cache_dir>/sparql``.
        timeout_s: Seconds to wait for the first answer once the process is started.
        include_wordnet: Also serve the WordNet graph (building it takes some 15 s more).
        log: Receives progress lines (default: stderr).

    Raises:
        AlreadyRunningError: A server from this cache directory is running.
        SparqlServerError: The port is taken, data or Oxigraph are missing, or it did not
            come up (with the end of its log).
    """
    paths = ServerPaths.for_cache(cache_dir)
    with _locked(paths):
        running = _live(paths, log)
        if running is not None:
            raise AlreadyRunningError(
                f"a SPARQL server is already running from {paths.root}: pid {running.pid}, "
                f"{running.endpoint}; stop it first with `python -m kg.sparql_server stop`"
            )
        if port_in_use(DEFAULT_HOST, port):
            raise SparqlServerError(
                f"port {port} on {DEFAULT_HOST} is already in use by another program; "
                "choose another with --port"
            )
        oxigraph = find_oxigraph()
        root = _data_root(data)
        store, digest, counts = ensure_store(
            paths, root, Path(wordnet) if wordnet is not None else None, log, include_wordnet
        )
        cmd = [
            oxigraph,
            SERVER_MARKER,
            "--location",
            str(store),
            "--bind",
            f"{DEFAULT_HOST}:{port}",
            "--union-default-graph",
        ]
        now = datetime.now(UTC).isoformat(timespec="seconds")
        paths.log_file.write_text(f"# {now} {' '.join(cmd)}\n", encoding="utf-8")
        pid = _spawn(cmd, paths.log_file)
        info = ServerInfo(
            pid=pid,
            port=port,
            endpoint=f"http://{DEFAULT_HOST}:{port}/query",
            store=str(store),
            digest=digest,
            log_file=str(paths.log_file),
            started_at=now,
            contents=counts,
        )
        _write_state(paths.state_file, info)
        deadline = time.monotonic() + timeout_s
        while not probe(info.endpoint, timeout_s=1.0):
            if not pid_alive(pid) or time.monotonic() > deadline:
                if pid_alive(pid):
                    _terminate(pid, 5.0)
                remove_state(paths.state_file)
                why = (
                    "exited" if time.monotonic() <= deadline else f"gave no answer in {timeout_s} s"
                )
                raise SparqlServerError(
                    f"the SPARQL server {why}; last lines of {paths.log_file}:\n"
                    f"{_tail(paths.log_file)}"
                )
            time.sleep(_POLL_S)
        info = replace(info, ready=True)
        _write_state(paths.state_file, info)
        log(f"SPARQL endpoint ready: {info.endpoint} (pid {pid}, store {store.name})")
        return info


def stop(
    cache_dir: str | os.PathLike[str] | None = None, timeout_s: float = 10.0, *, log: Log = _stderr
) -> ServerInfo | None:
    """Stops the server of ``cache_dir``; ``None`` if none ran (a stale state is removed)."""
    paths = ServerPaths.for_cache(cache_dir)
    with _locked(paths):
        info = _live(paths, log)
        if info is None:
            return None
        clean = _terminate(info.pid, timeout_s)
        log(f"SPARQL server (pid {info.pid}) {'stopped' if clean else 'killed'}")
        remove_state(paths.state_file)
        return info


def status(cache_dir: str | os.PathLike[str] | None = None) -> ServerInfo | None:
    """The running server, ``ready`` telling whether it answers now; ``None`` if none runs."""
    paths = ServerPaths.for_cache(cache_dir)
    info = _live(paths)
    if info is None:
        return None
    return replace(info, ready=probe(info.endpoint))


def endpoint_url(cache_dir: str | os.PathLike[str] | None = None) -> str | None:
    """``$SKILLKG_SPARQL_ENDPOINT``, else the running dev server's endpoint, else ``None``."""
    from kg.sparql_server.paths import ENV_ENDPOINT

    env = os.environ.get(ENV_ENDPOINT)
    if env:
        return env
    info = _live(ServerPaths.for_cache(cache_dir))
    return info.endpoint if info is not None else None
