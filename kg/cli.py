"""The ``skillkg kb`` commands: statistics and a look at one entity.

Each reads SkillKG (``--data``), our make-drink knowledge (``--make-drink``), or a store at an
address (``--kb sqlite:///kb.sqlite``, ``--kb bolt://127.0.0.1:7687?namespace=NS``: anything
``kg.store.open`` takes, e.g. a file the environments logged instances into). Errors print one
line on stderr and exit with code 2. The top-level ``skillkg`` command (in ``benchmarks``)
mounts :data:`kb_app`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from kg.errors import KGError
from kg.store import KnowledgeBase
from kg.summary import make_drink_summary, skillkg_summary
from kg.update.fuse_cli import fuse_command

kb_app = typer.Typer(help="Inspect a knowledge base (SkillKG or our make-drink knowledge).")
kb_app.command("fuse")(fuse_command)

DataOption = Annotated[
    Path | None,
    typer.Option(
        "--data",
        help="SkillKG data: a layout directory or the dataset root (default: $SKILLKG_DATA).",
    ),
]
VariantOption = Annotated[
    str, typer.Option("--variant", help="Which layout to read from a dataset root: split|meta.")
]
MakeDrinkOption = Annotated[
    bool, typer.Option("--make-drink", help="Use our make-drink knowledge instead of SkillKG.")
]
CatalogueOption = Annotated[
    Path | None,
    typer.Option("--catalogue", help="A make-drink catalogue TOML (default: the packaged one)."),
]
FormatOption = Annotated[str, typer.Option("--format", help="Output format: table|json.")]
KbOption = Annotated[
    str | None,
    typer.Option(
        "--kb", help="Read the store at this address instead (sqlite:///..., bolt://...)."
    ),
]
FuseOption = Annotated[
    bool,
    typer.Option(
        "--fuse", help="With --make-drink: fuse our knowledge into SkillKG-meta (--data)."
    ),
]


def _fail(error: Exception) -> typer.Exit:
    typer.secho(f"error: {error}", err=True, fg=typer.colors.RED)
    return typer.Exit(code=2)


def _check_format(fmt: str) -> None:
    if fmt not in ("table", "json"):
        raise typer.BadParameter(
            f"unknown format {fmt!r}; use table or json", param_hint="--format"
        )


@kb_app.command("stats")
def stats(
    data: DataOption = None,
    variant: VariantOption = "meta",
    make_drink: MakeDrinkOption = False,
    catalogue: CatalogueOption = None,
    fuse: FuseOption = False,
    fmt: FormatOption = "table",
    kb_address: KbOption = None,
) -> None:
    """Print counts per layer, knowledge type and relation."""
    _check_format(fmt)
    try:
        if kb_address is not None:
            from kg.store import open as open_store
            from kg.summary import kb_counts

            with open_store(kb_address) as kb:
                summary = {"store": kb_address, **kb_counts(kb)}
        elif make_drink:
            summary = make_drink_summary(catalogue, fuse_with=data if fuse else None, fuse=fuse)
        else:
            summary = skillkg_summary(data, variant)
    except KGError as error:
        raise _fail(error) from error
    if fmt == "json":
        typer.echo(json.dumps(summary, indent=2, sort_keys=False))
        return
    _print_table(summary)


def _print_table(summary: dict[str, object]) -> None:
    for key, value in summary.items():
        if isinstance(value, dict):
            typer.echo(f"{key}:")
            for inner, count in value.items():
                typer.echo(f"  {inner:<28} {count}")
        else:
            typer.echo(f"{key:<30} {value}")


@kb_app.command("show")
def show(
    entity: Annotated[str, typer.Argument(help="Entity name, e.g. Make_Coffee_a.t")],
    depth: Annotated[int, typer.Option("--depth", min=0, help="Hops to show.")] = 1,
    data: DataOption = None,
    variant: VariantOption = "meta",
    make_drink: MakeDrinkOption = False,
    catalogue: CatalogueOption = None,
    fuse: FuseOption = False,
    limit: Annotated[int, typer.Option("--limit", min=1, help="Most triples to list.")] = 50,
    instances: Annotated[
        bool, typer.Option("--instances/--no-instances", help="Walk the instance layer too.")
    ] = True,
    kb_address: KbOption = None,
) -> None:
    """Show an entity, its properties and its k-hop neighbourhood."""
    try:
        with _open(data, variant, make_drink, catalogue, fuse, kb_address) as kb:
            found = kb.get_entity(entity)
            subgraph = kb.k_hop(entity, depth, instances=instances)
    except KGError as error:
        raise _fail(error) from error
    typer.echo(f"{found.name}  [{found.layer.value} / {found.ktype.value}]")
    if found.description:
        typer.echo(f"  {found.description}")
    for key, value in found.properties.items():
        typer.echo(f"  {key} = {value}")
    typer.echo(
        f"{len(subgraph.hops)} entities and {len(subgraph.triples)} triples within {depth} hops"
    )
    for triple in subgraph.triples[:limit]:
        typer.echo(f"  {triple.head} --{triple.relation}--> {triple.tail}")
    if len(subgraph.triples) > limit:
        typer.echo(f"  ... {len(subgraph.triples) - limit} more (use --limit)")


def _open(
    data: Path | None,
    variant: str,
    make_drink: bool,
    catalogue: Path | None,
    fuse: bool,
    address: str | None = None,
) -> KnowledgeBase:
    if address is not None:
        from kg.store import open as open_store

        return open_store(address)
    if make_drink:
        from kg.summary import make_drink_kb

        return make_drink_kb(catalogue, fuse_with=data if fuse else None, fuse=fuse)
    from kg.datasets import load_skillkg

    return load_skillkg(data, variant=variant).to_knowledge_base()
