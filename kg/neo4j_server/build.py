"""Builds the Java launcher with Maven, once per version of its sources.

The launcher's Maven project (``launcher/``: ``pom.xml`` and ``src/``) ships inside the
package. It is built into the cache (``<cache>/neo4j/launcher/``) with a local Maven repository
there too, and rebuilt only when the SHA-256 of its sources differs from the one recorded in
``build.json``. The first build downloads Neo4j and its dependencies (about 165 MB) from Maven
Central; progress goes to ``log`` and Maven's full output to ``build.log``.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import subprocess
import time
from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

from kg.neo4j_server.errors import Neo4jServerError
from kg.neo4j_server.paths import LAUNCHER_MARKER, LAUNCHER_SOURCE, ServerPaths

#: The jar (artifactId-version of the pom); its name marks our processes in ``ps``.
JAR_NAME = f"{LAUNCHER_MARKER}-1.0.0.jar"
#: Seconds between progress lines while Maven downloads.
PROGRESS_EVERY_S = 5.0

Log = Callable[[str], None]


@dataclass(frozen=True)
class Launcher:
    """A built launcher.

    Args:
        jar: The runnable jar; its manifest names the jars in ``lib/`` beside it.
        source_hash: SHA-256 of the sources it was built from.
        built: Whether this call built it (``False``: it was up to date).
        seconds: Build time in seconds (0 when up to date).
    """

    jar: Path
    source_hash: str
    built: bool
    seconds: float


def source_hash(source: Path = LAUNCHER_SOURCE) -> str:
    """SHA-256 over the launcher's ``pom.xml`` and every file under ``src/`` (paths included)."""
    digest = hashlib.sha256()
    files = [source / "pom.xml", *sorted(p for p in (source / "src").rglob("*") if p.is_file())]
    for path in files:
        digest.update(path.relative_to(source).as_posix().encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()


def _stamp(paths: ServerPaths) -> Path:
    return paths.build_dir / "build.json"


def is_up_to_date(paths: ServerPaths, wanted_hash: str) -> bool:
    """Whether the launcher in ``paths`` was built from sources with ``wanted_hash``."""
    try:
        stamp = json.loads(_stamp(paths).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    jar = paths.build_dir / JAR_NAME
    lib = paths.build_dir / "lib"
    return stamp.get("source_hash") == wanted_hash and jar.is_file() and any(lib.glob("*.jar"))


def find_tool(name: str, hint: str) -> str:
    """Returns the path of executable ``name`` or raises with an install hint."""
    found = shutil.which(name)
    if found is None:
        raise Neo4jServerError(f"`{name}` not found on PATH; {hint}")
    return found


def ensure_launcher(
    paths: ServerPaths, log: Log, source: Path = LAUNCHER_SOURCE, offline: bool = False
) -> Launcher:
    """Builds the launcher unless the build in ``paths`` matches the sources.

    Args:
        paths: Where to build (``paths.build_dir``) and keep Maven's repository.
        log: Receives progress lines.
        source: The launcher's Maven project.
        offline: Run Maven offline (``-o``): everything must be in the local repository.

    Returns:
        The launcher.

    Raises:
        Neo4jServerError: Maven is missing or the build failed (with the end of Maven's output;
            the whole of it is in ``build.log``).
    """
    wanted = source_hash(source)
    if is_up_to_date(paths, wanted):
        return Launcher(paths.build_dir / JAR_NAME, wanted, built=False, seconds=0.0)
    mvn = find_tool("mvn", "install Maven 3.6 or newer (Debian: apt-get install maven)")
    first = not any(paths.maven_repo.glob("org/neo4j/neo4j/*/*.jar"))
    log(
        "building the Neo4j launcher with Maven"
        + (" (first build: downloads about 165 MB from Maven Central)" if first else "")
        + f"; output in {paths.build_log}"
    )
    if paths.build_dir.exists():
        shutil.rmtree(paths.build_dir)
    paths.root.mkdir(parents=True, exist_ok=True)
    cmd = [
        mvn,
        "-B",
        *(["-o"] if offline else []),
        "-f",
        str(source / "pom.xml"),
        f"-Dmaven.repo.local={paths.maven_repo}",
        f"-Dlauncher.build.dir={paths.build_dir}",
        "-Dmaven.test.skip=true",
        "package",
    ]
    started = time.monotonic()
    returncode, tail = _run_maven(cmd, paths.build_log, log, started)
    seconds = time.monotonic() - started
    jar = paths.build_dir / JAR_NAME
    if returncode != 0 or not jar.is_file():
        raise Neo4jServerError(
            f"building the Neo4j launcher failed (mvn exit code {returncode}); "
            f"full output in {paths.build_log}; last lines:\n" + "\n".join(tail)
        )
    stamp = {
        "source_hash": wanted,
        "built_at": datetime.now(UTC).isoformat(timespec="seconds"),
        "seconds": round(seconds, 1),
    }
    _stamp(paths).write_text(json.dumps(stamp, indent=2) + "\n", encoding="utf-8")
    log(f"launcher built in {seconds:.0f} s")
    return Launcher(jar, wanted, built=True, seconds=seconds)


def _run_maven(cmd: list[str], build_log: Path, log: Log, started: float) -> tuple[int, list[str]]:
    """Runs Maven, writing its output to ``build_log`` and progress lines to ``log``.

    Returns:
        Maven's exit code and its last 40 lines of output.
    """
    downloads = 0
    last_report = started
    tail: list[str] = []
    with (
        build_log.open("w", encoding="utf-8") as out,
        subprocess.Popen(
            cmd,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            text=True,
            errors="replace",
        ) as proc,
    ):
        assert proc.stdout is not None
        for line in proc.stdout:
            out.write(line)
            line = line.rstrip()
            tail = [*tail[-39:], line]
            if "Downloaded from" in line:
                downloads += 1
            elif line.startswith("[INFO] --- "):
                log("  maven: " + line.removeprefix("[INFO] --- ").removesuffix(" ---"))
            now = time.monotonic()
            if downloads and now - last_report >= PROGRESS_EVERY_S:
                log(f"  maven: {downloads} files downloaded ({now - started:.0f} s)")
                last_report = now
        returncode = proc.wait()
    return returncode, tail
