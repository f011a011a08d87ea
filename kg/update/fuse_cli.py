"""``skillkg kb fuse``: fuse an external knowledge base's facts into a knowledge base.

Looks every object, agent and location up at a SPARQL endpoint as the SkillKG authors did
(capitalised name, redirects, ``hypernym`` / ``ingredient`` / ``typeof``), aligns the names
string matching missed (by default the knowledge aligner: WordNet, compound heads,
descriptions; or LINE-BFS and string similarity; threshold; :mod:`kg.update.fusion`) and
writes the facts in one all-or-nothing update with their provenance.

Endpoint: ``--endpoint``, else ``$SKILLKG_SPARQL_ENDPOINT``, else the running dev server
(``python -m kg.sparql_server start``). Knowledge base: ``--kb`` (``make-drink``, ``skillkg``
or any address ``kg.store.open`` understands: ``bolt://HOST:PORT?namespace=NS``,
``PATH.sqlite``, an RDF file written back after the update), default SkillKG-meta from
``--data`` in memory (nothing persists: a preview). Exit codes: 0 written (or nothing to
write); 2 any error (endpoint down, rejected candidates without ``--partial``, bad options),
with nothing written.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from kg.errors import KGError

if TYPE_CHECKING:
    from kg.update.cli import Target


def _fail(message: str) -> typer.Exit:
    typer.secho(f"error: {message}", err=True, fg=typer.colors.RED)
    return typer.Exit(code=2)


def open_kb(address: str | None, data: Path | None) -> Target:
    """The knowledge base to fuse into (:class:`kg.update.cli.Target`).

    ``None``: SkillKG-meta from ``data`` in memory; else ``make-drink``, ``skillkg`` or any
    address :func:`kg.store.open` understands (an RDF file is written back after the update).

    Raises:
        KGError: The address or data cannot be opened.
    """
    from kg.update.cli import Target, open_target

    if address is None:
        from kg.datasets import load_skillkg

        loaded = load_skillkg(data, variant="meta")
        where = f"SkillKG-meta ({loaded.path}) in memory"
        return Target(loaded.to_knowledge_base(), where, None, False)
    return open_target(address)


def _endpoint(url: str | None) -> str:
    if url:
        return url
    from kg.sparql_server import endpoint_url

    found = endpoint_url()
    if found is None:
        raise KGError(
            "no SPARQL endpoint: pass --endpoint URL, set SKILLKG_SPARQL_ENDPOINT, or start "
            "the local one with `python -m kg.sparql_server start`"
        )
    return found


def fuse_command(
    endpoint: Annotated[
        str | None,
        typer.Option(help="SPARQL endpoint (default $SKILLKG_SPARQL_ENDPOINT, else dev server)."),
    ] = None,
    kb: Annotated[
        str | None,
        typer.Option("--kb", help="Knowledge base address (default: SkillKG-meta in memory)."),
    ] = None,
    data: Annotated[
        Path | None, typer.Option(help="SkillKG data root for the default knowledge base.")
    ] = None,
    align: Annotated[
        bool, typer.Option(help="Align the names string matching missed (else skip them).")
    ] = True,
    method: Annotated[
        str, typer.Option(help="Alignment: knowledge, combined, line-bfs or string.")
    ] = "knowledge",
    threshold: Annotated[
        float | None, typer.Option(help="Similarity threshold (default: the selected one).")
    ] = None,
    weight: Annotated[
        float | None, typer.Option(help="String weight of combined (default: selected).")
    ] = None,
    partial: Annotated[
        bool, typer.Option(help="Write the accepted candidates even if some are rejected.")
    ] = False,
    dry_run: Annotated[bool, typer.Option(help="Retrieve and align, write nothing.")] = False,
    timeout: Annotated[float, typer.Option(help="Seconds per endpoint request.")] = 5.0,
    report: Annotated[
        Path | None, typer.Option(help="Write the plan and the result as JSON here.")
    ] = None,
) -> None:
    """Fuse DBpedia-style facts (hypernym, ingredient, typeof) into the knowledge base."""
    from kg.update.candidates import UpdateRejectedError
    from kg.update.external import HttpEndpoint

    begin = time.perf_counter()
    try:
        source = HttpEndpoint(_endpoint(endpoint), timeout_s=timeout)
        source.select("SELECT * WHERE { ?s ?p ?o } LIMIT 1")  # fails fast, before torch loads
    except (KGError, ValueError) as e:
        raise _fail(str(e)) from e
    from kg.update.cli import save_rdf
    from kg.update.fusion import DEFAULT_WEIGHT, Aligner, fuse, plan_fusion

    try:
        aligner = (
            Aligner(
                method=method,
                threshold=threshold,
                weight=DEFAULT_WEIGHT if weight is None else weight,
            )
            if align
            else None
        )
        target = open_kb(kb, data)
    except (KGError, ValueError) as e:
        raise _fail(str(e)) from e
    try:
        typer.echo(f"fusing {source.url} into {target.description}", err=True)
        if dry_run:
            plan, result = plan_fusion(target.store, source, aligner), None
        else:
            plan, result = fuse(target.store, source, aligner, partial=partial)
            if target.save_to is not None:
                save_rdf(target.store, target.save_to)
    except UpdateRejectedError as e:
        raise _fail(f"{e}\n  (use --partial to write the accepted candidates)") from e
    except (KGError, ValueError) as e:
        raise _fail(str(e)) from e
    finally:
        target.store.close()
    summary = plan.summary()
    typer.echo(
        f"{summary['names']} names: {summary['string_matched']} found by string matching, "
        f"{summary['missed']} missed, {summary['aligned']} of them aligned; "
        f"{summary['candidates']} candidate triples"
    )
    if result is not None:
        typer.echo(
            f"update {result.update_id}: wrote {len(result.triples)} triples, created "
            f"{len(result.created)} entities, {len(result.present)} already present, "
            f"{len(result.rejected)} rejected ({time.perf_counter() - begin:.1f} s)"
        )
        if not target.persistent:
            typer.echo("(in memory: nothing persists; pass --kb to write into a store)")
    if report is not None:
        out = {"plan": summary, "result": result.as_dict() if result is not None else None}
        report.parent.mkdir(parents=True, exist_ok=True)
        report.write_text(json.dumps(out, indent=2) + "\n", encoding="utf-8")
        typer.echo(f"wrote {report}")
