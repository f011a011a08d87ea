"""The write path of the Neo4j backend: validate, stage in batches, check counts, one transaction.

:func:`write_batches` runs inside a transaction the caller opens and commits; every check
happens before the commit, so a failure (or an interruption) rolls the whole write back.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from kg.errors import StoreError
from kg.store import neo4j_cypher as cypher
from kg.store.base import Entity, Triple, validate_batch


@dataclass(frozen=True)
class ImportSummary:
    """What one all-or-nothing write did.

    Attributes:
        entities_created: Nodes created (entities that were new to the namespace).
        triples_created: Relationships created (triples that were new).
        entities: Entities in the namespace after the write.
        triples: Triples in the namespace after the write.
        batches: ``UNWIND`` batches sent inside the transaction.
    """

    entities_created: int
    triples_created: int
    entities: int
    triples: int
    batches: int


class _Known:
    """The stored entities a batch touches, with the two look-ups :func:`validate_batch` uses."""

    def __init__(self, found: Mapping[str, Entity]) -> None:
        self._found = found

    def has_entity(self, name: str) -> bool:
        return name in self._found

    def get_entity(self, name: str) -> Entity:
        return self._found[name]


def write_batches(
    tx: Any,
    namespace: str,
    entities: Sequence[Entity],
    triples: Sequence[Triple],
    batch_size: int,
    replace: bool = False,
    progress: Callable[[int], None] | None = None,
) -> ImportSummary:
    """Validate and write a batch inside the open transaction ``tx`` (not committed here).

    The stored entities the batch names are fetched first, so that
    :func:`kg.store.base.validate_batch` sees the same store the embedded backend would; the
    rows are then sent in ``UNWIND`` batches of ``batch_size``; each batch must write all its
    rows, and the namespace's counts afterwards must equal the counts before plus what was
    created.

    Raises:
        StoreError: If the batch is invalid or a count check fails.
    """
    triples = list(dict.fromkeys(triples))
    names = {e.name for e in entities if isinstance(e, Entity)}
    names |= {n for t in triples if isinstance(t, Triple) for n in (t.head, t.tail)}
    if replace:
        tx.run(cypher.CLEAR, ns=namespace).consume()
    known = _fetch(tx, namespace, sorted(names), 10 * batch_size)
    validate_batch(_Known(known), entities, triples)  # type: ignore[arg-type]
    before = _counts(tx, namespace)
    new = {e.name for e in entities} - set(known)
    created, batches = [0, 0], 0
    for query, params, rows in cypher.write_plan(entities, triples):
        for chunk in cypher.chunks(rows, batch_size):
            result = tx.run(query, params, rows=chunk, ns=namespace)
            written = result.single(strict=True)["written"]
            counters = result.consume().counters
            if written != len(chunk):
                raise StoreError(
                    f"import check failed: a batch of {len(chunk)} rows wrote {written}; "
                    "nothing was written"
                )
            created[0] += counters.nodes_created
            created[1] += counters.relationships_created
            batches += 1
            if progress is not None:
                progress(len(chunk))
    after = _counts(tx, namespace)
    expected = (before[0] + len(new), before[1] + created[1])
    if after != expected or created[0] != len(new):
        raise StoreError(
            f"import check failed in namespace {namespace!r}: expected {expected[0]} entities "
            f"and {expected[1]} triples, found {after[0]} and {after[1]} ({created[0]} nodes "
            f"created for {len(new)} new entities); nothing was written"
        )
    return ImportSummary(created[0], created[1], after[0], after[1], batches)


def _fetch(tx: Any, namespace: str, names: Sequence[str], chunk_size: int) -> dict[str, Entity]:
    found: dict[str, Entity] = {}
    for chunk in cypher.chunks(names, chunk_size):
        for record in tx.run(cypher.FETCH, names=list(chunk), ns=namespace):
            found[record["name"]] = cypher.entity_from_node(record["props"])
    return found


def _counts(tx: Any, namespace: str) -> tuple[int, int]:
    entities = tx.run(cypher.COUNT_ENTITIES, ns=namespace).single(strict=True)
    triples = tx.run(cypher.COUNT_TRIPLES, ns=namespace).single(strict=True)
    return int(entities["count"]), int(triples["count"] or 0)
