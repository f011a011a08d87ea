"""Command line of the SPARQL development server (``python -m kg.sparql_server``).

``start`` writes messages to stderr and one ``export`` line to stdout, so that
``eval "$(python -m kg.sparql_server start)"`` sets ``SKILLKG_SPARQL_ENDPOINT``. Exit codes:
0 success; 1 failure (message on stderr); ``status``: 1 when the server runs but does not
answer, 3 when none runs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from kg.sparql_server import server
from kg.sparql_server.paths import DEFAULT_PORT, ENV_ENDPOINT, ServerPaths

sparql_app = typer.Typer(
    name="sparql",
    help="The SPARQL development server (Oxigraph on 127.0.0.1) standing in for DBpedia.",
    no_args_is_help=True,
    add_completion=False,
)

CacheDir = Annotated[
    Path | None,
    typer.Option(
        "--cache-dir", help="Cache root (default $SKILLKG_CACHE or ~/.cache/skillkg-gym)."
    ),
]


def _fail(error: Exception) -> typer.Exit:
    typer.echo(f"error: {error}", err=True)
    return typer.Exit(1)


@sparql_app.command()
def start(
    port: Annotated[int, typer.Option(help="Port on 127.0.0.1.")] = DEFAULT_PORT,
    data: Annotated[
        Path | None,
        typer.Option(help="SkillKG dataset root or its construction/ (default $SKILLKG_DATA)."),
    ] = None,
    wordnet: Annotated[
        Path | None, typer.Option(help="WordNet dict directory (default /usr/share/wordnet).")
    ] = None,
    timeout: Annotated[float, typer.Option(help="Seconds to wait for the first answer.")] = 30.0,
    with_wordnet: Annotated[
        bool, typer.Option(help="Serve the WordNet graph too (off: a quicker build).")
    ] = True,
    cache_dir: CacheDir = None,
) -> None:
    """Build the store if needed, start the server, print the export line of its endpoint."""
    try:
        info = server.start(port, data, wordnet, cache_dir, timeout, include_wordnet=with_wordnet)
    except server.SparqlServerError as e:
        raise _fail(e) from e
    except OSError as e:  # missing data or WordNet files
        raise _fail(e) from e
    typer.echo(f"export {ENV_ENDPOINT}={info.endpoint}")


@sparql_app.command()
def stop(
    timeout: Annotated[float, typer.Option(help="Seconds before SIGKILL.")] = 10.0,
    cache_dir: CacheDir = None,
) -> None:
    """Stop the server (SIGTERM, then SIGKILL after the timeout)."""
    try:
        info = server.stop(cache_dir, timeout)
    except server.SparqlServerError as e:
        raise _fail(e) from e
    if info is None:
        typer.echo("no SPARQL server was running", err=True)


@sparql_app.command()
def status(cache_dir: CacheDir = None) -> None:
    """Tell whether the server runs and answers (exit 0; 1 not answering; 3 not running)."""
    try:
        info = server.status(cache_dir)
    except server.SparqlServerError as e:
        raise _fail(e) from e
    if info is None:
        typer.echo(f"no SPARQL server running (state {ServerPaths.for_cache(cache_dir).root})")
        raise typer.Exit(3)
    answer = "answers" if info.ready else "does NOT answer"
    typer.echo(
        f"SPARQL endpoint {info.endpoint} {answer} (pid {info.pid}, started {info.started_at}, "
        f"store {info.store}, {info.contents})"
    )
    if not info.ready:
        raise typer.Exit(1)


@sparql_app.command()
def env(cache_dir: CacheDir = None) -> None:
    """Print the export line of the running server's endpoint (for eval)."""
    url = server.endpoint_url(cache_dir)
    if url is None:
        typer.echo(
            "no SPARQL server running; start one with `python -m kg.sparql_server start`", err=True
        )
        raise typer.Exit(3)
    typer.echo(f"export {ENV_ENDPOINT}={url}")
