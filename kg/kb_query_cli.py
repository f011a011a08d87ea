"""The ``skillkg kb query`` command: Cypher on a Neo4j namespace, safe and bounded.

Read-only unless ``--write`` (checked on the query's plan first: no writes, no ``LOAD CSV``),
at most ``--limit`` rows (default 1000), a server-side ``--timeout`` (default 30 s), rows
printed as they arrive. ``--format table`` sizes its columns from the header and the first
rows, each at most ``MAX_CELL`` characters (longer cells are cut with ``…``), so a table
stays readable and its size grows with the rows alone; ``json`` prints a JSON array, ``jsonl``
one object per line, both with full values. Exit codes: 0 success (a note on stderr when
``--limit`` cut the rows); 2 any error, the query refused or stopped by the timeout included.

See :mod:`kg.store.neo4j_query` for the checks.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Iterator
from typing import Annotated, Any

import typer

from kg.errors import KGError

#: Widest table cell, in characters.
MAX_CELL = 60
#: Rows that size the table's columns (later rows are cut or padded to those widths).
PREVIEW_ROWS = 50
FORMATS = ("table", "json", "jsonl")


def parse_param(text: str) -> tuple[str, Any]:
    """Parse ``key=value``: the value is JSON if it parses (``3``, ``true``), else text."""
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise typer.BadParameter(f"expected key=value, got {text!r}", param_hint="--param")
    try:
        return key, json.loads(value)
    except json.JSONDecodeError:
        return key, value


def query_command(
    cypher: Annotated[str, typer.Option("--cypher", help="The Cypher query.")],
    param: Annotated[
        list[str] | None,
        typer.Option("--param", help="Query parameter key=value (JSON value, else text)."),
    ] = None,
    fmt: Annotated[str, typer.Option("--format", help="Output: table|json|jsonl.")] = "table",
    write: Annotated[
        bool, typer.Option("--write", help="Allow writes and LOAD CSV (default: read-only).")
    ] = False,
    limit: Annotated[
        int, typer.Option("--limit", min=0, help="Most rows to print (0: all).")
    ] = 1000,
    timeout: Annotated[
        float, typer.Option("--timeout", min=0.0, help="Server-side timeout, s (0: server's).")
    ] = 30.0,
    uri: Annotated[
        str | None, typer.Option("--uri", help="Bolt URI (default $SKILLKG_NEO4J_URI).")
    ] = None,
    user: Annotated[str | None, typer.Option("--user", help="User.")] = None,
    password: Annotated[str | None, typer.Option("--password", help="Password.")] = None,
    database: Annotated[str | None, typer.Option("--database", help="Database.")] = None,
) -> None:
    """Run a Cypher query (read-only unless --write), bounded by --limit and --timeout."""
    from kg.store.neo4j import Neo4jStore
    from kg.store.neo4j_query import stream_cypher

    if fmt not in FORMATS:
        raise typer.BadParameter(
            f"unknown format {fmt!r}; use {', '.join(FORMATS)}", param_hint="--format"
        )
    parameters = dict(parse_param(p) for p in param or [])
    try:
        with (
            Neo4jStore(uri, user, password, database, create_schema=False) as kb,
            stream_cypher(
                kb,
                cypher,
                parameters,
                write=write,
                limit=limit or None,
                timeout_s=timeout or None,
            ) as rows,
        ):
            shown = (_plain_row(rows.keys, row) for row in rows)
            if fmt == "table":
                print_table(rows.keys, shown)
            else:
                _print_json(shown, lines=fmt == "jsonl")
    except KGError as error:
        typer.secho(f"error: {error}", err=True, fg=typer.colors.RED)
        raise typer.Exit(code=2) from error
    if rows.truncated:
        typer.echo(
            f"(stopped at --limit {limit} rows; the query has more: raise --limit, 0 for all)",
            err=True,
        )


def _plain_row(keys: list[str], record: dict[str, Any]) -> dict[str, Any]:
    return {key: plain(record[key]) for key in keys}


def plain(value: Any) -> Any:
    """A JSON-friendly form of a driver value (nodes, relationships, paths become dicts)."""
    from neo4j.graph import Node, Path, Relationship

    if isinstance(value, Node):
        return {"labels": sorted(value.labels), "properties": plain(dict(value))}
    if isinstance(value, Relationship):
        ends = [None if n is None else dict(n).get("name", n.element_id) for n in value.nodes]
        return {
            "type": value.type,
            "start": ends[0],
            "end": ends[1],
            "properties": plain(dict(value)),
        }
    if isinstance(value, Path):
        return {"nodes": [plain(n) for n in value.nodes], "relationships": plain(list(value))}
    if isinstance(value, dict):
        return {key: plain(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [plain(item) for item in value]
    if value is None or isinstance(value, str | int | float | bool):
        return value
    return str(value)


def _print_json(rows: Iterable[dict[str, Any]], lines: bool) -> None:
    if lines:
        for row in rows:
            typer.echo(json.dumps(row, ensure_ascii=False, default=str))
        return
    typer.echo("[")
    first = True
    for row in rows:
        text = json.dumps(row, ensure_ascii=False, default=str)
        typer.echo(("  " if first else ", ") + text)
        first = False
    typer.echo("]")


def cell(value: Any) -> str:
    """One table cell: text as is, other values as JSON, on one line, cut at ``MAX_CELL``."""
    text = value if isinstance(value, str) else json.dumps(value, ensure_ascii=False)
    text = text.replace("\r", "\\r").replace("\n", "\\n").replace("\t", " ")
    return text if len(text) <= MAX_CELL else text[: MAX_CELL - 1] + "…"


def print_table(keys: list[str], rows: Iterable[dict[str, Any]]) -> int:
    """Print rows as a table as they come; return how many were printed."""
    stream = iter(rows)
    preview = []
    for row in stream:
        preview.append([cell(row[key]) for key in keys])
        if len(preview) == PREVIEW_ROWS:
            break
    widths = [
        max([min(len(key), MAX_CELL)] + [len(r[i]) for r in preview]) for i, key in enumerate(keys)
    ]
    typer.echo(" | ".join(cell(key).ljust(w) for key, w in zip(keys, widths, strict=True)))
    typer.echo("-+-".join("-" * w for w in widths))
    count = 0
    for cells in _chain(preview, ([cell(row[k]) for k in keys] for row in stream)):
        fitted = [
            c if len(c) <= w else c[: w - 1] + "…" for c, w in zip(cells, widths, strict=True)
        ]
        typer.echo(" | ".join(c.ljust(w) for c, w in zip(fitted, widths, strict=True)).rstrip())
        count += 1
    typer.echo(f"({count} row{'s' if count != 1 else ''})")
    return count


def _chain(first: list[list[str]], rest: Iterator[list[str]]) -> Iterator[list[str]]:
    yield from first
    yield from rest
