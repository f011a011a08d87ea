"""Start, stop and check the Neo4j development server.

The server is Neo4j 5.26 community, embedded in a small Java launcher (``launcher/``) that
enables the Bolt connector on 127.0.0.1 with authentication. :func:`start` builds the launcher
if needed (Maven, cached), starts it detached in its own session (it outlives the caller; its
stdout and stderr go to ``server.log`` in the cache directory), records it in a state file and
returns once Bolt accepts the credentials. :func:`stop` ends it with SIGTERM (SIGKILL after a
timeout). One server per cache directory; see :mod:`kg.neo4j_server.paths` for the layout.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import re
import secrets
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import replace
from datetime import UTC, datetime
from pathlib import Path

from kg.neo4j_server.bolt import check_bolt, port_in_use
from kg.neo4j_server.build import ensure_launcher, find_tool
from kg.neo4j_server.errors import (
    AlreadyRunningError,
    BoltAuthError,
    BoltUnavailableError,
    Neo4jServerError,
)
from kg.neo4j_server.paths import (
    DEFAULT_HOST,
    DEFAULT_PORT,
    DEFAULT_USER,
    ENV_HEAP,
    ENV_LAUNCHER_PASSWORD,
    ENV_PASSWORD,
    MIN_PASSWORD_LENGTH,
    ServerPaths,
)
from kg.neo4j_server.state import (
    ServerInfo,
    is_launcher,
    pid_alive,
    read_state,
    remove_connection_file,
    remove_state,
    write_private,
    write_state,
)
from kg.store.neo4j_settings import write_connection_file

Log = Callable[[str], None]

#: JVM heap unless ``$SKILLKG_NEO4J_HEAP`` or ``heap=`` says otherwise.
DEFAULT_HEAP = "768m"
#: Page cache of the store, in MiB.
PAGECACHE_MB = 128
#: JVM options besides the heap: the Serial collector suits a small heap on 2 cores; the -D
#: flags are those of Neo4j's own start script that matter embedded (the jar's manifest adds
#: the --add-opens it needs).
JVM_OPTIONS = (
    "-XX:+UseSerialGC",
    "-XX:+ExitOnOutOfMemoryError",
    "-XX:-OmitStackTraceInFastThrow",
    "-Dfile.encoding=UTF-8",
    "-Djdk.nio.maxCachedBufferSize=1024",
    "-Dio.netty.tryReflectionSetAccessible=true",
    "-Dlog4j2.disable.jmx=true",
)
_READY = re.compile(r"^READY (\S+) \(Neo4j ([^,]+),", re.MULTILINE)
_USER_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.@-]*")
_POLL_S = 0.25


def _stderr(message: str) -> None:
    print(f"[neo4j] {message}", file=sys.stderr, flush=True)


@contextlib.contextmanager
def _locked(paths: ServerPaths) -> Iterator[None]:
    """Holds an exclusive lock on the server's directory (start, stop, build)."""
    paths.root.mkdir(mode=0o700, parents=True, exist_ok=True)
    with paths.lock_file.open("a") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def resolve_password(paths: ServerPaths, password: str | None) -> str:
    """Chooses the password of a start.

    The argument, else ``$SKILLKG_NEO4J_PASSWORD``, else the password the store was last
    started with (``password`` file), else a new random one. The choice is written to the
    ``password`` file (mode 0600), so that a restart keeps the store's password.

    Raises:
        Neo4jServerError: The password is shorter than Neo4j's minimum of 8 characters.
    """
    chosen = password or os.environ.get(ENV_PASSWORD) or None
    if chosen is None and paths.password_file.is_file():
        chosen = paths.password_file.read_text(encoding="utf-8").strip() or None
    if chosen is None:
        chosen = secrets.token_urlsafe(18)
    if len(chosen) < MIN_PASSWORD_LENGTH:
        raise Neo4jServerError(
            f"the Neo4j password must have at least {MIN_PASSWORD_LENGTH} characters "
            f"(got {len(chosen)}); pass another with --password or ${ENV_PASSWORD}"
        )
    write_private(paths.password_file, chosen + "\n")
    return chosen


def find_java() -> tuple[str, int]:
    """Finds the ``java`` of ``$JAVA_HOME``, else of ``PATH``, and checks it is Java 17+.

    Returns:
        The executable and its major version (Neo4j 5.26 supports 17 and 21).

    Raises:
        Neo4jServerError: No Java, or one older than 17.
    """
    java_home = os.environ.get("JAVA_HOME")
    candidate = Path(java_home) / "bin" / "java" if java_home else None
    java = (
        str(candidate)
        if candidate and candidate.is_file()
        else find_tool("java", "install a Java 17 runtime (Debian: apt-get install openjdk-17-jre)")
    )
    out = subprocess.run([java, "-version"], capture_output=True, text=True, check=False)
    match = re.search(r'version "(\d+)', out.stderr + out.stdout)
    major = int(match.group(1)) if match else 0
    if major < 17:
        raise Neo4jServerError(
            f"{java} is Java {major or '?'}; Neo4j 5.26 needs Java 17 or 21 (set JAVA_HOME)"
        )
    return java, major


def _tail(path: Path, lines: int = 30) -> str:
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError:
        return "(no log)"
    return "\n".join(text.splitlines()[-lines:]) or "(empty log)"


def _spawn(cmd: list[str], env: dict[str, str], log_file: Path) -> int:
    """Starts ``cmd`` detached: own session, stdin from /dev/null, output to ``log_file``.

    A short-lived ``sh`` starts it in the background and exits, so the server is not a child
    of this process (no zombie, outlives it) and a Ctrl-C at the terminal does not reach it.

    Returns:
        The server's pid.
    """
    script = 'log=$1; shift; "$@" </dev/null >>"$log" 2>&1 & echo $!'
    out = subprocess.run(
        ["sh", "-c", script, "sh", str(log_file), *cmd],
        env=env,
        capture_output=True,
        text=True,
        start_new_session=True,
        check=False,
    )
    if out.returncode != 0 or not out.stdout.strip().isdigit():
        raise Neo4jServerError(f"could not start {cmd[0]}: {out.stderr.strip() or out.stdout}")
    return int(out.stdout.strip())


def _terminate(pid: int, timeout_s: float) -> bool:
    """Sends SIGTERM, waits up to ``timeout_s``, then SIGKILL.

    Returns:
        Whether the process ended on SIGTERM (``False``: it had to be killed).

    Raises:
        Neo4jServerError: It is still there 10 s after SIGKILL.
    """
    with contextlib.suppress(ProcessLookupError):
        os.kill(pid, signal.SIGTERM)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if not pid_alive(pid):
            return True
        time.sleep(0.1)
    with contextlib.suppress(ProcessLookupError):
        os.kill(pid, signal.SIGKILL)
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline:
        if not pid_alive(pid):
            return False
        time.sleep(0.1)
    raise Neo4jServerError(f"Neo4j (pid {pid}) is still running after SIGKILL")


def _check_not_running(paths: ServerPaths, log: Log) -> None:
    """Raises if the state file names a live launcher; removes it if it is stale."""
    info = read_state(paths.state_file)
    if info is None:
        return
    if is_launcher(info.pid):
        raise AlreadyRunningError(
            f"a Neo4j server is already running from {paths.root}: pid {info.pid}, {info.uri}; "
            "stop it first with `skillkg kb neo4j stop` (or `python -m kg.neo4j_server stop`)"
        )
    log(f"removing a stale state file: pid {info.pid} ({info.uri}) is no longer running")
    remove_state(paths.state_file)
    remove_connection_file(paths)


def _wait_ready(info: ServerInfo, timeout_s: float) -> str:
    """Waits until the launcher prints READY and Bolt accepts the credentials.

    Returns:
        The Neo4j version the launcher reported.

    Raises:
        Neo4jServerError: The process exited, Bolt refused the credentials, or time ran out.
    """
    log_file = Path(info.log_file)
    deadline = time.monotonic() + timeout_s
    while True:
        if not pid_alive(info.pid):
            raise Neo4jServerError(
                f"Neo4j exited during start-up (pid {info.pid}); last lines of {log_file} "
                f"(see also {info.home}/logs/debug.log):\n{_tail(log_file)}"
            )
        text = log_file.read_text(encoding="utf-8", errors="replace")
        ready = _READY.search(text)
        if ready is not None:
            try:
                check_bolt(info.uri, info.user, info.password, timeout_s=5.0)
                return ready.group(2)
            except BoltUnavailableError:
                pass
        if time.monotonic() >= deadline:
            raise Neo4jServerError(
                f"Neo4j did not answer on {info.uri} within {timeout_s:.0f} s; last lines of "
                f"{log_file}:\n{_tail(log_file)}"
            )
        time.sleep(_POLL_S)


def start(
    port: int = DEFAULT_PORT,
    user: str = DEFAULT_USER,
    password: str | None = None,
    cache_dir: str | os.PathLike[str] | None = None,
    timeout_s: float = 120.0,
    *,
    heap: str | None = None,
    fresh: bool = False,
    log: Log = _stderr,
) -> ServerInfo:
    """Starts the Neo4j development server and waits until Bolt answers.

    Args:
        port: Bolt port on 127.0.0.1.
        user: User to log in as (``neo4j``, or another that is created).
        password: Password; default ``$SKILLKG_NEO4J_PASSWORD``, else the store's last one,
            else a random one (see :func:`resolve_password`).
        cache_dir: Cache root (default ``$SKILLKG_CACHE`` or ``~/.cache/skillkg-gym``); the
            server's files go under ``<cache_dir>/neo4j``.
        timeout_s: Seconds to wait for Bolt once the launcher is started (the Maven build,
            on the first call, comes before and is not counted).
        heap: JVM heap, e.g. ``"768m"`` (default ``$SKILLKG_NEO4J_HEAP`` or 768m).
        fresh: Delete the store (and its password) first: start on an empty database.
        log: Receives progress lines (default: stderr).

    Returns:
        The running server (``ready=True``).

    Raises:
        AlreadyRunningError: A server from this cache directory is running.
        Neo4jServerError: The port is taken, the build failed, or Neo4j did not come up
            (with the end of its log).
    """
    if not _USER_NAME.fullmatch(user):
        raise Neo4jServerError(f"bad Neo4j user name {user!r}: use letters, digits and _.@-")
    paths = ServerPaths.for_cache(cache_dir)
    with _locked(paths):
        _check_not_running(paths, log)
        if port_in_use(DEFAULT_HOST, port):
            raise Neo4jServerError(
                f"port {port} on {DEFAULT_HOST} is already in use by another program; "
                "choose another with --port (start(port=...))"
            )
        if fresh:
            shutil.rmtree(paths.home, ignore_errors=True)
            paths.password_file.unlink(missing_ok=True)
        secret = resolve_password(paths, password)
        launcher = ensure_launcher(paths, log)
        java, major = find_java()
        if major not in (17, 21):
            log(f"warning: {java} is Java {major}; Neo4j 5.26 supports Java 17 and 21")
        cmd = [
            java,
            "-Xms256m",
            f"-Xmx{heap or os.environ.get(ENV_HEAP) or DEFAULT_HEAP}",
            *JVM_OPTIONS,
            "-jar",
            str(launcher.jar),
            "--home",
            str(paths.home),
            "--host",
            DEFAULT_HOST,
            "--port",
            str(port),
            "--user",
            user,
            "--pagecache",
            str(PAGECACHE_MB),
        ]
        env = {**os.environ, ENV_LAUNCHER_PASSWORD: secret}
        paths.log_file.write_text(
            f"# {datetime.now(UTC).isoformat(timespec='seconds')} {' '.join(cmd)}\n",
            encoding="utf-8",
        )
        uri = f"bolt://{DEFAULT_HOST}:{port}"
        log(f"starting Neo4j on {uri} (store {paths.home}, log {paths.log_file})")
        started = time.monotonic()
        pid = _spawn(cmd, env, paths.log_file)
        info = ServerInfo(
            pid=pid,
            port=port,
            uri=uri,
            user=user,
            password=secret,
            home=str(paths.home),
            log_file=str(paths.log_file),
            started_at=datetime.now(UTC).isoformat(timespec="seconds"),
        )
        write_state(paths.state_file, info)
        try:
            version = _wait_ready(info, timeout_s)
        except BaseException:
            if pid_alive(pid):
                _terminate(pid, timeout_s=10.0)
            remove_state(paths.state_file)
            remove_connection_file(paths)
            raise
        info = replace(info, neo4j_version=version, ready=True)
        write_state(paths.state_file, info)
        write_connection_file(paths.connection_file, uri, user, paths.password_file)
        log(f"Neo4j {version} ready on {uri} in {time.monotonic() - started:.1f} s (pid {pid})")
        return info


def stop(
    cache_dir: str | os.PathLike[str] | None = None,
    timeout_s: float = 30.0,
    *,
    log: Log = _stderr,
) -> ServerInfo | None:
    """Stops the server started from ``cache_dir`` (SIGTERM, SIGKILL after ``timeout_s``).

    Returns:
        The server that was stopped, or ``None`` if none was running (a stale state file is
        removed all the same).
    """
    paths = ServerPaths.for_cache(cache_dir)
    with _locked(paths):
        info = read_state(paths.state_file)
        if info is None:
            return None
        if is_launcher(info.pid):
            started = time.monotonic()
            clean = _terminate(info.pid, timeout_s)
            how = "stopped" if clean else f"killed (no clean shutdown within {timeout_s:.0f} s)"
            log(f"Neo4j (pid {info.pid}) {how} in {time.monotonic() - started:.1f} s")
        else:
            log(f"removing a stale state file: pid {info.pid} is no longer running")
            info = None
        remove_state(paths.state_file)
        remove_connection_file(paths)
        return info


def status(cache_dir: str | os.PathLike[str] | None = None) -> ServerInfo | None:
    """Returns the running server, with ``ready`` telling whether Bolt answers now.

    Returns:
        ``None`` if no server runs from ``cache_dir`` (a stale state file is removed).
    """
    paths = ServerPaths.for_cache(cache_dir)
    info = read_state(paths.state_file)
    if info is None:
        return None
    if not is_launcher(info.pid):
        remove_state(paths.state_file)
        remove_connection_file(paths)
        return None
    try:
        check_bolt(info.uri, info.user, info.password, timeout_s=3.0)
        ready = True
    except (BoltUnavailableError, BoltAuthError):
        ready = False
    return replace(info, ready=ready)
