"""The ``skillkg kb import`` and ``skillkg kb query`` commands (a knowledge base in Neo4j).

``import`` loads SkillKG (``--data``) or our make-drink knowledge (``--make-drink``) into a
namespace of a Neo4j database in one transaction (batches staged inside it, with a progress
bar; committed at the end, so an interrupted import leaves nothing), then checks the counts
in Neo4j against the source. ``query`` runs Cypher, read-only unless ``--write``.

Connection settings: the options, else ``SKILLKG_NEO4J_URI`` / ``_USER`` / ``_PASSWORD``, else
the running dev server (``skillkg kb neo4j start``). Exit codes: 0 success; 1 the counts after
an import disagree with the source; 2 any other error (message on stderr).

The top-level command mounts them with :func:`register` (``register(kb_app)``).
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Annotated, Any

import typer
from tqdm import tqdm

from kg.errors import KGError
from kg.store import KnowledgeBase

UriOption = Annotated[
    str | None,
    typer.Option("--uri", help="Bolt URI (default $SKILLKG_NEO4J_URI, else dev server)."),
]
UserOption = Annotated[
    str | None, typer.Option("--user", help="User (default $SKILLKG_NEO4J_USER, else neo4j).")
]
PasswordOption = Annotated[
    str | None,
    typer.Option("--password", help="Password (default $SKILLKG_NEO4J_PASSWORD, else dev server)."),
]
DatabaseOption = Annotated[
    str | None, typer.Option("--database", help="Database (default: the server's home one).")
]
NamespaceOption = Annotated[
    str, typer.Option("--namespace", help="Store namespace inside the database.")
]


def register(kb_app: typer.Typer) -> None:
    """Add the ``import`` and ``query`` commands to a Typer app (``skillkg kb``)."""
    kb_app.command("import")(import_command)
    kb_app.command("query")(query_command)


def _fail(error: Exception) -> typer.Exit:
    typer.secho(f"error: {error}", err=True, fg=typer.colors.RED)
    return typer.Exit(code=2)


def _source(
    data: Path | None, variant: str, make_drink: bool, catalogue: Path | None, fuse: bool
) -> tuple[str, KnowledgeBase]:
    if variant not in ("meta", "split"):
        raise typer.BadParameter(
            f"unknown variant {variant!r}; use meta or split", param_hint="--variant"
        )
    if make_drink:
        from kg.summary import make_drink_kb

        label = "make-drink" + (" fused into SkillKG-meta" if fuse else "")
        return label, make_drink_kb(catalogue, fuse_with=data if fuse else None, fuse=fuse)
    if catalogue is not None or fuse:
        raise typer.BadParameter("--catalogue and --fuse need --make-drink")
    from kg.datasets import load_skillkg

    loaded = load_skillkg(data, variant=variant)
    return f"SkillKG ({loaded.layout}, {loaded.path})", loaded.to_knowledge_base()


def import_command(
    data: Annotated[
        Path | None,
        typer.Option("--data", help="SkillKG layout directory or dataset root ($SKILLKG_DATA)."),
    ] = None,
    variant: Annotated[
        str, typer.Option("--variant", help="Layout to read from a dataset root: meta|split.")
    ] = "meta",
    make_drink: Annotated[
        bool, typer.Option("--make-drink", help="Import our make-drink knowledge instead.")
    ] = False,
    catalogue: Annotated[
        Path | None, typer.Option("--catalogue", help="Make-drink catalogue TOML.")
    ] = None,
    fuse: Annotated[
        bool, typer.Option("--fuse", help="With --make-drink: fuse into SkillKG-meta (--data).")
    ] = False,
    namespace: NamespaceOption = "default",
    replace: Annotated[
        bool, typer.Option("--replace", help="Empty the namespace first (same transaction).")
    ] = False,
    batch_size: Annotated[int, typer.Option("--batch-size", min=1, help="Rows per batch.")] = 2000,
    uri: UriOption = None,
    user: UserOption = None,
    password: PasswordOption = None,
    database: DatabaseOption = None,
) -> None:
    """Import a knowledge base into Neo4j (all-or-nothing), then check the counts."""
    from kg.store.neo4j import Neo4jStore

    try:
        label, source = _source(data, variant, make_drink, catalogue, fuse)
        entities, triples = source.entities(), source.triples()
        with Neo4jStore(uri, user, password, database, namespace, batch_size=batch_size) as kb:
            typer.echo(f"importing {label} into {kb.uri} (namespace {namespace!r})", err=True)
            begin = time.perf_counter()
            with tqdm(
                total=len(entities) + len(triples), unit="row", desc="staging", leave=False
            ) as bar:
                summary = kb.import_batches(entities, triples, replace=replace, progress=bar.update)
            seconds = time.perf_counter() - begin
            found = kb.stats()
    except KGError as error:
        raise _fail(error) from error
    expected = source.stats()
    typer.echo(
        f"committed {summary.batches} batches in {seconds:.2f} s: created "
        f"{summary.entities_created} entities and {summary.triples_created} triples"
    )
    rows = [("entities", expected.entities, found.entities)]
    rows.append(("triples", expected.triples, found.triples))
    relations = sorted(set(expected.by_relation) | set(found.by_relation))
    rows += [
        (f"  {r}", expected.by_relation.get(r, 0), found.by_relation.get(r, 0)) for r in relations
    ]
    typer.echo(f"{'count':<22} {'source':>8} {'neo4j':>8}")
    for name, want, got in rows:
        mark = "" if want == got else "  MISMATCH"
        typer.echo(f"{name:<22} {want:>8} {got:>8}{mark}")
    if any(want != got for _, want, got in rows):
        typer.secho(
            f"error: the namespace {namespace!r} does not hold exactly the source (it may hold "
            "earlier data: import with --replace)",
            err=True,
            fg=typer.colors.RED,
        )
        raise typer.Exit(code=1)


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
    fmt: Annotated[str, typer.Option("--format", help="Output format: table|json.")] = "table",
    write: Annotated[
        bool, typer.Option("--write", help="Allow writes (default: read-only session).")
    ] = False,
    uri: UriOption = None,
    user: UserOption = None,
    password: PasswordOption = None,
    database: DatabaseOption = None,
) -> None:
    """Run a Cypher query (read-only unless --write) and print the records."""
    from kg.store.neo4j import Neo4jStore, ReadOnlyError

    if fmt not in ("table", "json"):
        raise typer.BadParameter(
            f"unknown format {fmt!r}; use table or json", param_hint="--format"
        )
    parameters = dict(parse_param(p) for p in param or [])
    try:
        with Neo4jStore(uri, user, password, database, create_schema=False) as kb:
            keys, records = kb.run_cypher(cypher, parameters, write=write)
    except ReadOnlyError as error:
        raise _fail(KGError(f"{error}; pass --write to allow writes")) from error
    except KGError as error:
        raise _fail(error) from error
    rows = [{key: plain(record[key]) for key in keys} for record in records]
    if fmt == "json":
        typer.echo(json.dumps(rows, indent=2, ensure_ascii=False, default=str))
        return
    _print_table(keys, rows)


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


def _print_table(keys: list[str], rows: list[dict[str, Any]]) -> None:
    def cell(value: Any) -> str:
        return value if isinstance(value, str) else json.dumps(value, ensure_ascii=False)

    cells = [[cell(row[key]) for key in keys] for row in rows]
    widths = [max([len(key)] + [len(r[i]) for r in cells]) for i, key in enumerate(keys)]
    typer.echo(" | ".join(key.ljust(w) for key, w in zip(keys, widths, strict=True)))
    typer.echo("-+-".join("-" * w for w in widths))
    for r in cells:
        typer.echo(" | ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)))
    typer.echo(f"({len(rows)} row{'s' if len(rows) != 1 else ''})")
