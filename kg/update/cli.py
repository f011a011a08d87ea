"""``skillkg kb update --howto FILE``: a how-to text becomes a template in a knowledge base.

The knowledge base (``--kb``):

* ``make-drink`` (default) or ``skillkg``: the embedded store filled with the make-drink
  knowledge or SkillKG-meta (``$SKILLKG_DATA``). It lives in this process only: the command
  shows what the update writes (use it to try a text out);
* ``bolt://host:port?namespace=NS``: a Neo4j namespace (fill it first with
  ``skillkg kb import``); connection settings as for ``skillkg kb import``;
* a Turtle file (``*.ttl``): read into the RDF store, updated, written back (to a temporary
  file first, then renamed over the old one).

Exit codes: 0 written; 2 nothing written (a rejected step or triple, a malformed file, an LLM
server that is down or answers nonsense, a store that refuses), with the reasons on stderr.
"""

from __future__ import annotations

import json
import os
import tempfile
import time
from pathlib import Path
from typing import Annotated
from urllib.parse import parse_qs, urlsplit, urlunsplit

import typer

from kg.errors import KGError
from kg.schema import Layer
from kg.store import KnowledgeBase
from kg.update.candidates import UpdateRejectedError
from kg.update.extract import EXTRACTORS, make_extractor

KB_KINDS: tuple[str, ...] = ("make-drink", "skillkg")


def register(kb_app: typer.Typer) -> None:
    """Add ``update`` to a Typer app (``skillkg kb``)."""
    kb_app.command("update")(update_command)


def _fail(message: str) -> typer.Exit:
    typer.secho(f"error: {message}", err=True, fg=typer.colors.RED)
    return typer.Exit(code=2)


def open_target(address: str) -> tuple[KnowledgeBase, str, Path | None]:
    """Open the knowledge base an update goes to: ``(store, description, file to save)``.

    Raises:
        KGError: If the address is not one of the forms above, or the store cannot be opened.
    """
    if address == "make-drink":
        from kg.makedrink import build_make_drink_kb

        return build_make_drink_kb(), "the embedded make-drink knowledge base", None
    if address == "skillkg":
        from kg.datasets import load_skillkg

        kb = load_skillkg(None, variant="meta").to_knowledge_base()
        return kb, "the embedded SkillKG-meta knowledge base", None
    scheme = urlsplit(address).scheme
    if scheme.startswith(("bolt", "neo4j")):
        from kg.store.neo4j import Neo4jStore

        parts = urlsplit(address)
        namespace = parse_qs(parts.query).get("namespace", ["default"])[0]
        uri = urlunsplit((parts.scheme, parts.netloc, parts.path, "", ""))
        store = Neo4jStore(uri=uri, namespace=namespace)
        return store, f"Neo4j {uri} (namespace {namespace!r})", None
    path = Path(address)
    if path.suffix in (".ttl", ".turtle"):
        from kg.store.rdf import RdfStore

        if not path.is_file():
            raise KGError(f"no RDF file at {path}; write one with RdfStore.serialize first")
        store = RdfStore()
        store.graph.parse(path, format="turtle")
        return store, f"the RDF file {path}", path
    raise KGError(
        f"--kb {address!r}: use make-drink, skillkg, a Neo4j URI "
        "(bolt://127.0.0.1:7687?namespace=NS) or a Turtle file (*.ttl)"
    )


def _save_rdf(store: KnowledgeBase, path: Path) -> None:
    handle, temporary = tempfile.mkstemp(suffix=".ttl", dir=path.parent)
    os.close(handle)
    try:
        store.serialize(temporary)  # type: ignore[attr-defined]
        os.replace(temporary, path)
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)


def update_command(
    howto: Annotated[
        Path, typer.Option("--howto", help="How-to file: Markdown (.md) or JSON (.json).")
    ],
    extractor: Annotated[
        str, typer.Option("--extractor", help=f"Extractor: {'|'.join(EXTRACTORS)}.")
    ] = "rules",
    kb: Annotated[
        str,
        typer.Option(
            "--kb", help="make-drink (default), skillkg, bolt://...?namespace=NS or FILE.ttl."
        ),
    ] = "make-drink",
    seed: Annotated[int, typer.Option("--seed", help="Seed of the action suffixes.")] = 0,
    partial: Annotated[
        bool, typer.Option("--partial", help="Write the readable steps even if some are not.")
    ] = False,
    new_objects: Annotated[
        bool, typer.Option("--new-objects", help="Allow objects/places the KB lacks.")
    ] = False,
    new_actions: Annotated[
        bool, typer.Option("--new-actions", help="Allow verbs that name no action concept.")
    ] = False,
    subject: Annotated[
        str | None, typer.Option("--subject", help="Performer (default: the KB's usual one).")
    ] = None,
    llm_url: Annotated[
        str | None, typer.Option("--llm-url", help="LLM API root ($SKILLKG_LLM_BASE_URL).")
    ] = None,
    llm_model: Annotated[
        str | None, typer.Option("--llm-model", help="LLM model ($SKILLKG_LLM_MODEL).")
    ] = None,
    llm_key: Annotated[
        str | None, typer.Option("--llm-key", help="LLM API key ($SKILLKG_LLM_API_KEY).")
    ] = None,
    fmt: Annotated[str, typer.Option("--format", help="Output: table|json.")] = "table",
) -> None:
    """Read a how-to, ground it in the knowledge base and write its template (all or nothing)."""
    from kg.update.howto import read_howto
    from kg.update.template import update_from_howto

    if fmt not in ("table", "json"):
        raise typer.BadParameter(
            f"unknown format {fmt!r}; use table or json", param_hint="--format"
        )
    if extractor not in EXTRACTORS:
        raise _fail(f"unknown extractor {extractor!r}; use one of {', '.join(EXTRACTORS)}")
    options = {"base_url": llm_url, "model": llm_model, "api_key": llm_key}
    begin = time.perf_counter()
    store = None
    try:
        article = read_howto(howto)
        reader = make_extractor(extractor, **(options if extractor == "llm" else {}))
        store, where, rdf_file = open_target(kb)
        layers = None if new_objects else {Layer.TASK, Layer.ACTION}
        extraction, result = update_from_howto(
            store,
            article,
            reader,
            seed=seed,
            create=layers,
            partial=partial,
            subject=subject,
            new_actions=new_actions,
        )
        if rdf_file is not None:
            _save_rdf(store, rdf_file)
    except UpdateRejectedError as error:
        raise _fail(str(error)) from error
    except (KGError, FileNotFoundError) as error:
        raise _fail(str(error)) from error
    finally:
        if store is not None:
            store.close()
    seconds = time.perf_counter() - begin
    report = {
        "knowledge_base": where,
        "task": extraction.task,
        "extractor": reader.name,
        "sequence": [f.describe() for f in extraction.frames],
        "actions": list(extraction.names),
        "notes": list(extraction.notes),
        "update": result.as_dict(),
        "seconds": round(seconds, 3),
    }
    if fmt == "json":
        typer.echo(json.dumps(report, indent=2))
        return
    typer.echo(f"{extraction.task} ({reader.name}) -> {where}")
    for name, frame in zip(extraction.names, extraction.frames, strict=True):
        typer.echo(f"  step {frame.step}: {name:<18} {frame.describe()}")
    for note in extraction.notes:
        typer.echo(f"  note: {note}")
    for rejection in result.rejected:
        typer.echo(f"  skipped: {rejection.describe()}")
    typer.echo(
        f"update {result.update_id}: {len(result.created)} entities created, "
        f"{len(result.triples)} triples written in {seconds:.2f} s"
    )
    if rdf_file is None and not kb.startswith(("bolt", "neo4j")):
        typer.echo("(embedded store: the update lives in this process only; pass --kb to keep it)")
