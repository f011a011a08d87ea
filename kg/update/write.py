"""One all-or-nothing write of a validated update, with its provenance kept in the store.

Provenance is stored as an entity property, so the embedded store, Neo4j and RDF all keep it
unchanged (a list of strings is a property type of each): every entity the update creates,
enriches or writes a triple from carries the list property :data:`PROVENANCE_KEY`, one JSON
text per update and source location::

    {"update": "u7Hq2c", "time": "2025-...", "source": "howto:tea.md", "locator": "step 2",
     "extractor": "rules", "evidence": "Pour the hot water ...", "created": true,
     "triples": [["pour", ...]]}

``triples`` lists the ``[relation, tail]`` of the triples this update wrote with the entity as
head (a triple's provenance sits on its head). A later update appends its entries; the earlier
ones stay. :func:`provenance_of` and :func:`triple_provenance` read them back.
"""

from __future__ import annotations

import json
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

from kg.errors import StoreError
from kg.schema import Layer
from kg.store.base import Entity, KnowledgeBase, Triple, utc_now
from kg.transfer import hashed_identifier
from kg.update.candidates import (
    Candidate,
    EntityCandidate,
    Provenance,
    Rejection,
    UpdateError,
    UpdateRejectedError,
)
from kg.update.validate import Validation, validate

#: The entity property holding the provenance entries (a list of JSON texts).
PROVENANCE_KEY = "provenance"
#: Longest evidence text kept in an entry, characters.
MAX_EVIDENCE = 300


@dataclass(frozen=True)
class UpdateResult:
    """What one update wrote.

    Attributes:
        update_id: The update's identifier (6 characters, from its content: the same
            candidates give the same id).
        timestamp: When it was written (ISO-8601, UTC).
        created: Entities the write created, sorted.
        enriched: Stored entities it added properties, a description or provenance to, sorted.
        triples: Triples it wrote, in candidate order.
        present: Candidate triples the store already held.
        rejected: Candidates refused (written around only with ``partial=True``).
        seconds: Wall time of validation and write, s.
    """

    update_id: str
    timestamp: str
    created: tuple[str, ...]
    enriched: tuple[str, ...]
    triples: tuple[Triple, ...]
    present: tuple[Triple, ...] = ()
    rejected: tuple[Rejection, ...] = ()
    seconds: float = 0.0

    def as_dict(self) -> dict[str, Any]:
        """A JSON-serialisable summary."""
        return {
            "update_id": self.update_id,
            "timestamp": self.timestamp,
            "created": list(self.created),
            "enriched": list(self.enriched),
            "triples": [[t.head, t.relation, t.tail] for t in self.triples],
            "present": [[t.head, t.relation, t.tail] for t in self.present],
            "rejected": [r.as_dict() for r in self.rejected],
            "seconds": self.seconds,
        }


@dataclass(frozen=True)
class ProvenanceRecord:
    """One provenance entry read back from an entity (see the module docstring)."""

    update: str
    time: str
    provenance: Provenance
    created: bool
    triples: tuple[tuple[str, str], ...] = field(default_factory=tuple)


def update_identifier(validation: Validation) -> str:
    """A 6-character identifier from what an update writes (deterministic)."""
    parts: list[object] = []
    for c in validation.entities:
        parts += [c.entity.name, c.provenance.source, c.provenance.locator]
    for c in validation.accepted:
        t = c.triple
        parts += [t.head, t.relation, t.tail, c.provenance.source, c.provenance.locator]
    return hashed_identifier("update", *parts)


def _entry(
    update_id: str, timestamp: str, provenance: Provenance, created: bool, triples: list
) -> str:
    record = {
        "update": update_id,
        "time": timestamp,
        **provenance.as_dict(),
        "created": created,
        "triples": triples,
    }
    record["evidence"] = record["evidence"][:MAX_EVIDENCE]
    return json.dumps(record, ensure_ascii=False, sort_keys=True)


def plan_write(
    kb: KnowledgeBase, validation: Validation, update_id: str, timestamp: str
) -> tuple[list[Entity], list[Triple]]:
    """The entities (with provenance properties) and triples one write sends to the store."""
    known = {e.name: e for e in kb.entities()} if validation.accepted or validation.entities else {}
    # (entity, provenance) -> triples headed there, in order
    groups: dict[tuple[str, Provenance], list[list[str]]] = {}
    described: dict[str, Entity] = {}
    for candidate in validation.entities:
        described[candidate.entity.name] = candidate.entity
        groups.setdefault((candidate.entity.name, candidate.provenance), [])
    for candidate in validation.accepted:
        t = candidate.triple
        groups.setdefault((t.head, candidate.provenance), []).append([t.relation, t.tail])
    entries: dict[str, list[str]] = {}
    for (name, provenance), triples in groups.items():
        created = name in validation.created
        entries.setdefault(name, []).append(
            _entry(update_id, timestamp, provenance, created, triples)
        )
    entities = []
    for name, new_entries in entries.items():
        base = described.get(name) or known.get(name)
        if base is None:  # a head created from its name without an entity candidate
            base = Entity.from_name(name)
        previous = known.get(name)
        old = list(previous.properties.get(PROVENANCE_KEY, [])) if previous else []
        if not isinstance(old, list):
            old = [str(old)]
        properties = dict(base.properties) if name in described else {}
        properties[PROVENANCE_KEY] = [str(x) for x in old] + new_entries
        description = base.description if name in described else ""
        entities.append(Entity(name, base.layer, base.ktype, description, properties))
    # Tails created from their names carry no triple; they still need to exist.
    for name in sorted(validation.created - set(entries)):
        entities.append(Entity.from_name(name))
    return entities, [c.triple for c in validation.accepted]


def write(
    kb: KnowledgeBase,
    validation: Validation,
    partial: bool = False,
    timestamp: str | None = None,
) -> UpdateResult:
    """Write a validated update in one all-or-nothing write.

    Args:
        kb: The store (the same one :func:`~kg.update.validate.validate` checked against).
        validation: What to write.
        partial: Write the accepted candidates even if some were rejected; by default any
            rejection refuses the whole update.
        timestamp: ISO-8601 time recorded in the provenance; now (UTC) when omitted.

    Returns:
        What was written.

    Raises:
        UpdateRejectedError: If candidates were rejected and ``partial`` is false; nothing is
            written then.
        UpdateError: If the store refuses the write; it is all-or-nothing, so the store is
            unchanged.
    """
    begin = time.perf_counter()
    if validation.rejected and not partial:
        raise UpdateRejectedError(
            validation.rejected, "fix the sources, or write the accepted part with partial=True"
        )
    timestamp = timestamp or utc_now()
    update_id = update_identifier(validation)
    entities, triples = plan_write(kb, validation, update_id, timestamp)
    if entities or triples:
        try:
            kb.add(entities, triples)
        except StoreError as error:
            raise UpdateError(f"the store refused update {update_id}: {error}") from error
    created = sorted(validation.created)
    return UpdateResult(
        update_id=update_id,
        timestamp=timestamp,
        created=tuple(created),
        enriched=tuple(sorted({e.name for e in entities} - set(created))),
        triples=tuple(triples),
        present=tuple(c.triple for c in validation.present),
        rejected=validation.rejected,
        seconds=time.perf_counter() - begin,
    )


def update(
    kb: KnowledgeBase,
    candidates: Iterable[Candidate],
    entities: Iterable[EntityCandidate] = (),
    create: Iterable[Layer] | None = None,
    partial: bool = False,
    timestamp: str | None = None,
) -> UpdateResult:
    """Validate candidates and write them in one all-or-nothing write.

    See :func:`~kg.update.validate.validate` (``create``) and :func:`write` (``partial``,
    ``timestamp``).

    Raises:
        UpdateRejectedError: If candidates were rejected and ``partial`` is false.
        UpdateError: If the store refuses the write (nothing is written).
    """
    begin = time.perf_counter()
    validation = validate(kb, candidates, entities, create=create)
    result = write(kb, validation, partial=partial, timestamp=timestamp)
    return _with_seconds(result, time.perf_counter() - begin)


def _with_seconds(result: UpdateResult, seconds: float) -> UpdateResult:
    return UpdateResult(**{**result.__dict__, "seconds": seconds})


def provenance_of(kb: KnowledgeBase, name: str) -> list[ProvenanceRecord]:
    """The provenance entries of an entity, oldest first (none for knowledge never updated).

    Raises:
        UnknownEntityError: If the entity is unknown.
        UpdateError: If an entry is not the JSON this module writes.
    """
    raw = kb.get_entity(name).properties.get(PROVENANCE_KEY, [])
    values = raw if isinstance(raw, list) else [raw]
    records = []
    for text in values:
        try:
            data = json.loads(str(text))
            records.append(
                ProvenanceRecord(
                    update=data["update"],
                    time=data["time"],
                    provenance=Provenance(
                        data["source"], data["extractor"], data["locator"], data["evidence"]
                    ),
                    created=bool(data["created"]),
                    triples=tuple((r, t) for r, t in data["triples"]),
                )
            )
        except (ValueError, KeyError, TypeError) as error:
            raise UpdateError(
                f"{name}: provenance entry is not an update record ({error}): {text!r}"
            ) from None
    return records


def triple_provenance(kb: KnowledgeBase, triple: Triple) -> list[ProvenanceRecord]:
    """The provenance entries that wrote ``triple`` (empty if no update wrote it)."""
    pair = (triple.relation, triple.tail)
    return [r for r in provenance_of(kb, triple.head) if pair in r.triples]


def rejected_summary(rejections: Sequence[Rejection]) -> dict[str, int]:
    """Rejections counted by code, sorted by code."""
    counts: dict[str, int] = {}
    for rejection in rejections:
        counts[rejection.code] = counts.get(rejection.code, 0) + 1
    return dict(sorted(counts.items()))
