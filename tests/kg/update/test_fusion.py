"""Fusion: string matching, alignment for the misses, one all-or-nothing write with provenance."""

from __future__ import annotations

import pytest

from kg.store import MemoryStore, Triple
from kg.update import UpdateRejectedError, triple_provenance
from kg.update.external import EndpointUnavailableError, LocalEndpoint
from kg.update.fusion import Aligner, fuse, plan_fusion

pytestmark = pytest.mark.skillkg_data
FUSED = ("hypernym", "ingredient", "typeof")


@pytest.fixture(scope="module")
def local(skillkg_root):
    from kg.sparql_server.dataset import build_store

    return LocalEndpoint(build_store(skillkg_root, wordnet=False)[0])


@pytest.fixture(scope="module")
def meta(skillkg_root):
    from kg.datasets import load_skillkg

    return load_skillkg(skillkg_root, "meta").to_knowledge_base()


@pytest.fixture
def stripped(meta):
    """SkillKG-meta without its external facts (what fusion should bring back)."""
    kb = MemoryStore()
    kb.add(meta.entities(), [t for t in meta.triples() if t.relation not in FUSED])
    return kb


def test_string_matching_restores_the_authors_facts(stripped, meta, local):
    plan, result = fuse(stripped, local)
    assert plan.summary()["missed"] == 122 and not plan.aligned
    restored = set(result.triples) & set(meta.triples(relation="hypernym"))
    assert Triple("salt.o", "hypernym", "mineral.o") in restored
    assert Triple("soy_sauce.o", "ingredient", "soybean.o") in set(stripped.triples())
    records = triple_provenance(stripped, Triple("salt.o", "hypernym", "mineral.o"))
    assert records and records[0].provenance.extractor == "fusion.string"
    assert records[0].provenance.locator == "dbr:Salt"
    assert "gold/hypernym" in records[0].provenance.evidence
    assert not result.rejected


def test_alignment_brings_facts_to_the_names_string_matching_missed(stripped, local):
    aligner = Aligner(method="string", threshold=0.7)
    plan, _ = fuse(stripped, local, aligner)
    aligned = {q: c for q, c, _, ok in plan.aligned if ok}
    assert aligned["bottled_soy_sauce.o"] == "soy_sauce.o"
    assert all(s >= 0.7 for _, _, s, ok in plan.aligned if ok)
    triple = Triple("bottled_soy_sauce.o", "ingredient", "soybean.o")
    assert triple in set(stripped.triples())
    record = triple_provenance(stripped, triple)[0].provenance
    assert record.extractor == "fusion.alignment.string"
    assert "aligned to soy_sauce.o" in record.evidence


def test_knowledge_aligner_reads_wordnet_and_descriptions(stripped, local, wordnet):
    from kg.update.fusion import default_knowledge_model

    model = default_knowledge_model()
    assert not model.uses_line_bfs or "line-bfs" in model.features
    aligner = Aligner()  # the default: knowledge, at its model's threshold
    assert aligner.method == "knowledge" and aligner.decision_threshold == model.threshold
    assert Aligner(method="string").decision_threshold == 0.5
    assert Aligner(method="knowledge", threshold=0.9).decision_threshold == 0.9
    plan = plan_fusion(stripped, local, aligner)
    aligned = {q: c for q, c, _, ok in plan.aligned if ok}
    assert aligned["bottled_soy_sauce.o"] == "soy_sauce.o"
    assert all(0.0 <= s <= 1.0 for _, _, s, _ in plan.aligned)
    assert all(s >= model.threshold for _, _, s, ok in plan.aligned if ok)
    assert len(aligned) > len(plan.aligned) // 3
    fused = [c for c in plan.candidates if c.provenance.extractor == "fusion.alignment.knowledge"]
    assert fused and all(c.triple.head in aligned for c in fused)


def test_nothing_is_written_when_a_candidate_is_rejected(stripped, local):
    before = sorted(stripped.triples())
    with pytest.raises(UpdateRejectedError, match="rejected"):
        # an action named like a resource: its hypernym fact breaks the relation's layers
        fuse(stripped, local, names=["salt.o", "salt.a"])
    assert sorted(stripped.triples()) == before


def test_nothing_is_written_when_the_endpoint_fails(stripped, local):
    class Failing:
        source = "sparql:broken"
        calls = 0

        def select(self, query):
            self.calls += 1
            if self.calls > 1:
                raise EndpointUnavailableError("gone")
            return local.select(query)

    before = sorted(stripped.triples())
    with pytest.raises(EndpointUnavailableError):
        fuse(stripped, Failing())
    assert sorted(stripped.triples()) == before


def test_plan_without_write(stripped, local):
    before = len(stripped.triples())
    plan = plan_fusion(stripped, local, names=["salt.o", "bagged_salt.o"])
    assert plan.matched == {"salt.o": "http://dbpedia.org/resource/Salt"}
    assert plan.missed == ["bagged_salt.o"]
    assert len(stripped.triples()) == before
