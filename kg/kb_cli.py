"""The ``skillkg kb import`` and ``skillkg kb query`` commands.

``import`` loads SkillKG (``--data``) or our make-drink knowledge (``--make-drink``) into a
store in one transaction, then checks the store's counts against the source. The store is a
namespace of a Neo4j database (``--namespace``, ``--uri``...; batches staged inside one
transaction with a progress bar, committed at the end, so an interrupted import leaves
nothing), or any address ``kg.store.open`` takes (``--kb sqlite:///kb.sqlite``). Two identical
imports at once both succeed: the second waits for the first and finds the work done.
``query`` runs Cypher (:mod:`kg.kb_query_cli`).

Connection settings: the options, else ``SKILLKG_NEO4J_URI`` / ``_USER`` / ``_PASSWORD``, else
the test server's connection file (``skillkg kb neo4j start``). Exit codes: 0 success; 1 the
counts after an import disagree with the source; 2 any other error (message on stderr).

The top-level command mounts them with :func:`register` (``register(kb_app)``).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import typer
from tqdm import tqdm

from kg.datasets.skillkg import VARIANTS
from kg.errors import KGError
from kg.kb_query_cli import parse_param, query_command
from kg.store import KnowledgeBase

__all__ = ["import_command", "parse_param", "query_command", "register"]

UriOption = Annotated[
    str | None,
    typer.Option("--uri", help="Bolt URI (default $SKILLKG_NEO4J_URI, else the test server)."),
]
UserOption = Annotated[
    str | None, typer.Option("--user", help="User (default $SKILLKG_NEO4J_USER, else neo4j).")
]
PasswordOption = Annotated[
    str | None,
    typer.Option(
        "--password", help="Password (default $SKILLKG_NEO4J_PASSWORD, else the test server)."
    ),
]
DatabaseOption = Annotated[
    str | None, typer.Option("--database", help="Database (default: the server's home one).")
]
NamespaceOption = Annotated[
    str, typer.Option("--namespace", help="Store namespace inside the database.")
]
KbOption = Annotated[
    str | None,
    typer.Option(
        "--kb",
        help="Import into this store address instead (sqlite:///kb.sqlite, "
        "bolt://HOST:PORT?namespace=NS, ...).",
    ),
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
    if variant not in VARIANTS:
        raise typer.BadParameter(
            f"unknown variant {variant!r}; use one of {', '.join(VARIANTS)}",
            param_hint="--variant",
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
        str, typer.Option("--variant", help=f"Layout to read: {'|'.join(VARIANTS)}.")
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
        bool, typer.Option("--replace", help="Empty the store first (same transaction).")
    ] = False,
    batch_size: Annotated[int, typer.Option("--batch-size", min=1, help="Rows per batch.")] = 2000,
    kb_address: KbOption = None,
    uri: UriOption = None,
    user: UserOption = None,
    password: PasswordOption = None,
    database: DatabaseOption = None,
) -> None:
    """Import a knowledge base into a store (all-or-nothing), then check the counts."""
    try:
        label, source = _source(data, variant, make_drink, catalogue, fuse)
        with _target(kb_address, namespace, batch_size, uri, user, password, database) as kb:
            typer.echo(f"importing {label} into {_where(kb)}", err=True)
            begin = time.perf_counter()
            done, created = _write(kb, source, replace)
            seconds = time.perf_counter() - begin
            found = kb.stats()
    except KGError as error:
        raise _fail(error) from error
    expected = source.stats()
    typer.echo(f"{done} in {seconds:.2f} s: created {created[0]} entities and {created[1]} triples")
    rows = [("entities", expected.entities, found.entities)]
    rows.append(("triples", expected.triples, found.triples))
    relations = sorted(set(expected.by_relation) | set(found.by_relation))
    rows += [
        (f"  {r}", expected.by_relation.get(r, 0), found.by_relation.get(r, 0)) for r in relations
    ]
    typer.echo(f"{'count':<22} {'source':>8} {'store':>8}")
    for name, want, got in rows:
        mark = "" if want == got else "  MISMATCH"
        typer.echo(f"{name:<22} {want:>8} {got:>8}{mark}")
    if any(want != got for _, want, got in rows):
        typer.secho(
            "error: the store does not hold exactly the source (it may hold earlier data: "
            "import with --replace, or into a new namespace or file)",
            err=True,
            fg=typer.colors.RED,
        )
        raise typer.Exit(code=1)


def _write(kb: KnowledgeBase, source: KnowledgeBase, replace: bool) -> tuple[str, tuple[int, int]]:
    """Write the source's knowledge; return what was done and the entities/triples created."""
    from kg.store.neo4j import Neo4jStore

    entities, triples = source.entities(), source.triples()
    if isinstance(kb, Neo4jStore):
        total = len(entities) + len(triples)
        with tqdm(total=total, unit="row", desc="staging", leave=False) as bar:
            summary = kb.import_batches(entities, triples, replace=replace, progress=bar.update)
        done = f"committed {summary.batches} batches"
        return done, (summary.entities_created, summary.triples_created)
    if replace:
        raise KGError(f"--replace needs a Neo4j store; import into a new file instead of {kb!r}")
    before = kb.stats()
    kb.add(entities, triples)
    after = kb.stats()
    return "committed", (after.entities - before.entities, after.triples - before.triples)


def _where(kb: KnowledgeBase) -> str:
    namespace = getattr(kb, "namespace", None)
    uri = getattr(kb, "uri", None)
    return f"{uri} (namespace {namespace!r})" if uri and namespace else repr(kb)


def _target(
    address: str | None,
    namespace: str,
    batch_size: int,
    uri: str | None,
    user: str | None,
    password: str | None,
    database: str | None,
) -> KnowledgeBase:
    """The store an import writes into: ``--kb`` (any address), else Neo4j from the options."""
    from kg.store import open as open_store
    from kg.store.neo4j import Neo4jStore

    if address is None:
        return Neo4jStore(uri, user, password, database, namespace, batch_size=batch_size)
    if uri is not None:
        raise KGError("give the Neo4j server either in --kb or with --uri, not both")
    return open_store(
        address, default_namespace=namespace, user=user, password=password, database=database
    )
