"""``skillkg kb update --howto FILE``: a how-to text becomes a template in a knowledge base.

The knowledge base (``--kb``):

* ``make-drink`` (default) or ``skillkg``: the embedded store filled with the make-drink
  knowledge or SkillKG-meta (``$SKILLKG_DATA``). It lives in this process only: the command
  shows what the update writes (use it to try a text out);
* any address :func:`kg.store.open` understands: ``bolt://host:port?namespace=NS`` (a Neo4j
  namespace; fill it first with ``skillkg kb import``), ``sqlite:///PATH`` or ``PATH.sqlite``
  (the embedded store in a file, created when missing), ``memory:``;
* an RDF file (``*.ttl``, ``*.nt``, ``*.owl``, ...): read into the RDF store, updated, written
  back in its format (to a temporary file first, then renamed over the old one).

Exit codes: 0 written; 2 nothing written (a rejected step or triple, a malformed file, an LLM
server that is down or answers nonsense, a store that refuses), with the reasons on stderr.
"""

from __future__ import annotations

import json
import os
import tempfile
import time
from pathlib import Path
from typing import Annotated, NamedTuple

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


class Target(NamedTuple):
    """A knowledge base an update goes to (:func:`open_target`).

    Attributes:
        store: The open store (close it when done).
        description: What it is, for messages.
        save_to: The RDF file to write the updated graph back to (``None``: none).
        persistent: Whether the update outlives this process (a file, a server, ``save_to``).
    """

    store: KnowledgeBase
    description: str
    save_to: Path | None
    persistent: bool


def open_target(address: str) -> Target:
    """Open the knowledge base an update goes to.

    ``make-drink``, ``skillkg`` or any address :func:`kg.store.open` understands (an RDF file
    is read here and written back by the caller with :func:`save_rdf`).

    Raises:
        KGError: If the address names no backend (the message lists the accepted ones) or the
            store cannot be opened.
    """
    if address == "make-drink":
        from kg.makedrink import build_make_drink_kb

        return Target(build_make_drink_kb(), "the embedded make-drink knowledge base", None, False)
    if address == "skillkg":
        from kg.datasets import load_skillkg

        kb = load_skillkg(None, variant="meta").to_knowledge_base()
        return Target(kb, "the embedded SkillKG-meta knowledge base", None, False)
    import kg.store
    from kg.store.address import parse_address

    parsed = parse_address(address)
    if parsed.kind == "rdf" and parsed.path is not None and not parsed.path.is_file():
        raise KGError(f"no RDF file at {parsed.path}; write one with RdfStore.serialize first")
    store = kg.store.open(address)
    if parsed.kind == "neo4j":
        where = f"Neo4j {parsed.uri} (namespace {parsed.namespace or 'default'!r})"
        return Target(store, where, None, True)
    if parsed.kind == "file":
        return Target(store, f"the SQLite file {parsed.path}", None, True)
    if parsed.kind == "rdf" and parsed.path is not None:
        return Target(store, f"the RDF file {parsed.path}", parsed.path, True)
    return Target(store, f"an empty {parsed.kind} store", None, False)


def save_rdf(store: KnowledgeBase, path: Path) -> None:
    """Writes an RDF store's graph over ``path`` (its format from the suffix), atomically."""
    from rdflib.util import guess_format

    handle, temporary = tempfile.mkstemp(suffix=path.suffix, dir=path.parent)
    os.close(handle)
    try:
        store.serialize(temporary, guess_format(str(path)) or "turtle")  # type: ignore[attr-defined]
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
            "--kb",
            help="make-drink (default), skillkg, or an address: bolt://...?namespace=NS, "
            "PATH.sqlite, FILE.ttl.",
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
        store, where, rdf_file, persistent = open_target(kb)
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
            save_rdf(store, rdf_file)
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
    if not persistent:
        typer.echo("(embedded store: the update lives in this process only; pass --kb to keep it)")
