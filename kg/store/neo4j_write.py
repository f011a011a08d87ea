"""The write path of the Neo4j backend: validate, stage in batches, verify, one transaction.

:func:`write_batches` runs inside a transaction the caller opens and commits; every check
happens before the commit, so a failure (or an interruption) rolls the whole write back.

The checks are about *this* write only, never the namespace's totals, so that other writers
(vector environments logging instances into the same namespace) cannot trip them: every
``UNWIND`` batch must write all its rows (a triple whose end is missing matches nothing and
writes no row), and the transaction must have created exactly the entities that were missing
when it read them (a name another writer took meanwhile makes it fail, not merge).
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass
from typing import Any

from kg.errors import StoreError
from kg.store import neo4j_cypher as cypher
from kg.store.base import Entity, Triple, merged
from kg.store.validate import KnownEntities, batch_names, validate_batch


@dataclass(frozen=True)
class ImportSummary:
    """What one all-or-nothing write did.

    Attributes:
        entities_created: Nodes created (entities that were new to the namespace).
        triples_created: Relationships created (triples that were new).
        entities: Distinct entities the write sent (created or updated).
        triples: Distinct triples the write sent (created, or found already there).
        batches: ``UNWIND`` batches sent inside the transaction.
    """

    entities_created: int
    triples_created: int
    entities: int
    triples: int
    batches: int


def write_batches(
    tx: Any,
    namespace: str,
    entities: Sequence[Entity],
    triples: Sequence[Triple],
    batch_size: int,
    replace: bool = False,
    progress: Callable[[int], None] | None = None,
    new: Collection[str] = (),
) -> ImportSummary:
    """Validate, write and check a batch inside the open transaction ``tx`` (not committed).

    The stored entities the batch names are fetched first, so that
    :func:`kg.store.validate.validate_batch` sees the same store the embedded backend would;
    the rows are then sent in ``UNWIND`` batches of ``batch_size`` (entities of ``new`` with
    ``CREATE``, which the uniqueness constraint refuses for a taken name; the others with
    ``MERGE``) and checked as the module docstring says.

    Raises:
        StoreError: If the batch is invalid or a check fails.
    """
    if replace:
        tx.run(cypher.CLEAR, ns=namespace).consume()
    known = _fetch(tx, namespace, sorted(batch_names(entities, triples)), 10 * batch_size)
    validate_batch(KnownEntities(known), entities, triples, new=new)
    final: dict[str, Entity] = {}
    for entity in entities:  # repeats merge in batch order, as the embedded store does
        final[entity.name] = merged(final.get(entity.name), entity)
    triples = list(dict.fromkeys(triples))
    missing = set(final) - set(known)
    created, batches = [0, 0], 0
    for query, params, rows in cypher.write_plan(list(final.values()), triples, new):
        for chunk in cypher.chunks(rows, batch_size):
            result = tx.run(query, params, rows=chunk, ns=namespace)
            written = result.single(strict=True)["written"]
            counters = result.consume().counters
            if written != len(chunk):
                raise StoreError(
                    f"import check failed in namespace {namespace!r}: a batch of {len(chunk)} "
                    f"rows wrote {written}; nothing was written"
                )
            created[0] += counters.nodes_created
            created[1] += counters.relationships_created
            batches += 1
            if progress is not None:
                progress(len(chunk))
    if created[0] != len(missing):
        raise StoreError(
            f"import check failed in namespace {namespace!r}: {created[0]} nodes created for "
            f"{len(missing)} new entities (another writer added some meanwhile?); nothing "
            "was written"
        )
    return ImportSummary(created[0], created[1], len(final), len(triples), batches)


def _fetch(tx: Any, namespace: str, names: Sequence[str], chunk_size: int) -> dict[str, Entity]:
    found: dict[str, Entity] = {}
    for chunk in cypher.chunks(names, chunk_size):
        for record in tx.run(cypher.FETCH, names=list(chunk), ns=namespace):
            found[record["name"]] = cypher.entity_from_node(record["props"])
    return found
