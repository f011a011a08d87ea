"""Command line of the Neo4j development server (mounted as ``skillkg kb neo4j``).

``start`` writes human messages to stderr and only ``export`` lines to stdout, so that
``eval "$(skillkg kb neo4j start)"`` sets ``SKILLKG_NEO4J_URI``, ``SKILLKG_NEO4J_USER`` and
``SKILLKG_NEO4J_PASSWORD`` in the calling shell. The password itself is never printed: the
export line reads it from the server's password file (mode 0600) when the shell runs it, and
the messages say where that file is. Clients need no exports at all on this machine: the
server writes a connection file that the Neo4j store reads (:mod:`kg.store.neo4j_settings`).
Exit codes: 0 success; 1 failure (message on stderr); ``status``: 1 when the server runs but
Bolt does not answer, 3 when none runs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from kg.neo4j_server import server
from kg.neo4j_server.errors import Neo4jServerError
from kg.neo4j_server.paths import DEFAULT_PORT, DEFAULT_USER, ENV_PASSWORD, ServerPaths
from kg.neo4j_server.settings import export_lines
from kg.neo4j_server.state import ServerInfo, live_server

neo4j_app = typer.Typer(
    name="neo4j",
    help="The Neo4j development server: Neo4j 5.26 community, Bolt on 127.0.0.1, with auth.",
    no_args_is_help=True,
    add_completion=False,
)

CacheDir = Annotated[
    Path | None,
    typer.Option(
        "--cache-dir",
        help="Cache root (default $SKILLKG_CACHE or ~/.cache/skillkg-gym); files go in neo4j/.",
    ),
]


def _say(message: str) -> None:
    typer.echo(message, err=True)


def _fail(error: Exception) -> typer.Exit:
    _say(f"error: {error}")
    return typer.Exit(1)


def _exports(info: ServerInfo, paths: ServerPaths) -> None:
    for line in export_lines(info.uri, info.user, paths.password_file):
        typer.echo(line)


@neo4j_app.command()
def start(
    port: Annotated[int, typer.Option(help="Bolt port on 127.0.0.1.")] = DEFAULT_PORT,
    password: Annotated[
        str | None,
        typer.Option(
            help=f"Password (default ${ENV_PASSWORD}, else the store's last, else random)."
        ),
    ] = None,
    user: Annotated[str, typer.Option(help="User name.")] = DEFAULT_USER,
    fresh: Annotated[bool, typer.Option(help="Delete the store first (empty database).")] = False,
    timeout: Annotated[float, typer.Option(help="Seconds to wait for Bolt.")] = 120.0,
    cache_dir: CacheDir = None,
) -> None:
    """Build the launcher if needed, start Neo4j, print export lines for SKILLKG_NEO4J_*."""
    try:
        info = server.start(
            port=port,
            user=user,
            password=password,
            cache_dir=cache_dir,
            timeout_s=timeout,
            fresh=fresh,
        )
    except Neo4jServerError as e:
        raise _fail(e) from e
    paths = ServerPaths.for_cache(cache_dir)
    _say(f"Neo4j {info.neo4j_version} running: {info.uri} (user {info.user}, pid {info.pid})")
    _say(f"password in {paths.password_file} (mode 0600); clients find the server through")
    _say(f'{paths.connection_file}; `eval "$(skillkg kb neo4j env)"` sets SKILLKG_NEO4J_*')
    _say(f"store {info.data_dir}; log {info.log_file}; stop with `skillkg kb neo4j stop`")
    _exports(info, paths)


@neo4j_app.command()
def stop(
    timeout: Annotated[float, typer.Option(help="Seconds before SIGKILL.")] = 30.0,
    cache_dir: CacheDir = None,
) -> None:
    """Stop the server (SIGTERM, then SIGKILL after the timeout)."""
    try:
        info = server.stop(cache_dir=cache_dir, timeout_s=timeout)
    except Neo4jServerError as e:
        raise _fail(e) from e
    if info is None:
        _say("no Neo4j server was running")


@neo4j_app.command()
def status(cache_dir: CacheDir = None) -> None:
    """Tell whether the server runs and answers Bolt (exit 0; 1 not answering; 3 not running)."""
    try:
        info = server.status(cache_dir=cache_dir)
    except Neo4jServerError as e:
        raise _fail(e) from e
    if info is None:
        typer.echo(f"no Neo4j server running (state {ServerPaths.for_cache(cache_dir).root})")
        raise typer.Exit(3)
    answer = "answers Bolt" if info.ready else "does NOT answer Bolt"
    typer.echo(
        f"Neo4j {info.neo4j_version or '?'} pid {info.pid} on {info.uri} {answer} "
        f"(user {info.user}, started {info.started_at}, store {info.data_dir}, "
        f"log {info.log_file})"
    )
    if not info.ready:
        raise typer.Exit(1)


@neo4j_app.command()
def env(cache_dir: CacheDir = None) -> None:
    """Print the export lines for the running server (for eval)."""
    paths = ServerPaths.for_cache(cache_dir)
    try:
        info = live_server(paths.state_file)
    except Neo4jServerError as e:
        raise _fail(e) from e
    if info is None:
        _say("no Neo4j server running; start one with `skillkg kb neo4j start`")
        raise typer.Exit(3)
    _exports(info, paths)
