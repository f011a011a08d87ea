"""How long a SkillKG-scale knowledge update takes: embedded store and Neo4j.

The update replays SkillKG-meta's 317 task templates (their tasks, 2,080 hashed actions and
every triple they head: ``contain``, ``start``, ``end``, ``next``, ``instanceof``,
``subject``, ``object`` and the complements) as candidates with provenance into a store that
holds the rest of SkillKG-meta, through the update core (validation against schema and store,
one all-or-nothing write with provenance). Timed: validation plus write.
"""

from __future__ import annotations

import time
import uuid
from typing import Any

from kg.schema import KnowledgeType
from kg.store import KnowledgeBase, MemoryStore
from kg.update import Candidate, EntityCandidate, Provenance, update


def split_templates(kb: KnowledgeBase) -> tuple[KnowledgeBase, list[Candidate], list]:
    """The store without its templates, and the templates as candidates and entities."""
    templates = {e.name for e in kb.entities(ktype=KnowledgeType.TEMPLATE)}
    rest = MemoryStore()
    rest.add(
        [e for e in kb.entities() if e.name not in templates],
        [t for t in kb.triples() if t.head not in templates and t.tail not in templates],
    )
    candidates, entities = [], []
    for entity in kb.entities(ktype=KnowledgeType.TEMPLATE):
        where = Provenance("replay:SkillKG-meta", "replay", entity.name)
        entities.append(EntityCandidate(entity, where))
    for triple in kb.triples():
        if triple.head in templates:
            where = Provenance("replay:SkillKG-meta", "replay", triple.head)
            candidates.append(Candidate(triple, where))
    return rest, candidates, entities


def time_update(target: KnowledgeBase, candidates: list, entities: list) -> dict[str, Any]:
    """Time one update; returns seconds and counts."""
    begin = time.perf_counter()
    result = update(target, candidates, entities, timestamp="1970-01-01T00:00:00+00:00")
    seconds = time.perf_counter() - begin
    return {
        "seconds": round(seconds, 3),
        "triples_written": len(result.triples),
        "entities_created": len(result.created),
        "entities_after": target.stats().entities,
        "triples_after": target.stats().triples,
    }


def run_speed(data: Any = None, neo4j: bool = False) -> dict[str, Any]:
    """Time the SkillKG-scale update in the embedded store (and in Neo4j if asked).

    Raises:
        DataNotFoundError: Without the SkillKG files.
        StoreError: If Neo4j is asked for and does not answer.
    """
    from kg.datasets import load_skillkg

    source = load_skillkg(data, variant="meta").to_knowledge_base()
    rest, candidates, entities = split_templates(source)
    out: dict[str, Any] = {
        "candidates": len(candidates),
        "template_entities": len(entities),
        "store_before": {"entities": rest.stats().entities, "triples": rest.stats().triples},
    }
    embedded = MemoryStore()
    embedded.add(rest.entities(), rest.triples())
    out["embedded"] = time_update(embedded, candidates, entities)
    out["embedded"]["matches_source"] = set(embedded.triples()) == set(source.triples())
    if neo4j:
        from kg.store.neo4j import Neo4jStore

        store = Neo4jStore(namespace=f"bench-extraction-{uuid.uuid4().hex[:8]}")
        try:
            store.import_batches(rest.entities(), rest.triples(), replace=True)
            out["neo4j"] = time_update(store, candidates, entities)
            out["neo4j"]["matches_source"] = set(store.triples()) == set(source.triples())
        finally:
            store.clear()
            store.close()
    return out
