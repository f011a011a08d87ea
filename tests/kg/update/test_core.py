"""The update core: candidates with provenance, validation, one all-or-nothing write."""

from __future__ import annotations

import pytest

from kg.errors import StoreError
from kg.makedrink import build_make_drink_kb
from kg.schema import RELATIONS, KnowledgeType, Layer
from kg.store import Entity, KnowledgeBase, MemoryStore, Triple
from kg.update import (
    SIGNATURES,
    Candidate,
    EntityCandidate,
    Provenance,
    UpdateError,
    UpdateRejectedError,
    provenance_of,
    triple_provenance,
    update,
    validate,
    write,
)
from kg.update.validate import check_triples

SOURCE = Provenance("howto:tea.md", "rules", "step 1", "Place 1 tea bag in your teacup.")
OTHER = Provenance("sparql:http://127.0.0.1:1/query", "fusion.string", "dbr:Tea")


def _seed(kb: KnowledgeBase) -> None:
    kb.add(
        [Entity.from_name(n) for n in ("cup.o", "tea_bag.o", "place.a", "human.i", "kitchen.l")],
        [Triple("cup.o", "on", "kitchen.l")],
    )


def _template() -> list[Candidate]:
    step1 = Provenance("howto:tea.md", "rules", "step 1", "Place 1 tea bag in your teacup.")
    step2 = Provenance("howto:tea.md", "rules", "step 2", "Pour hot water in the cup.")
    return [
        Candidate(Triple("Brew_Tea.t", "contain", "place_AbC123.a"), step1),
        Candidate(Triple("Brew_Tea.t", "start", "place_AbC123.a"), step1),
        Candidate(Triple("place_AbC123.a", "instanceof", "place.a"), step1),
        Candidate(Triple("place_AbC123.a", "subject", "human.i"), step1),
        Candidate(Triple("place_AbC123.a", "object", "tea_bag.o"), step1),
        Candidate(Triple("place_AbC123.a", "in", "cup.o"), step1),
        Candidate(Triple("Brew_Tea.t", "contain", "pour_XyZ789.a"), step2),
        Candidate(Triple("Brew_Tea.t", "end", "pour_XyZ789.a"), step2),
        Candidate(Triple("place_AbC123.a", "next", "pour_XyZ789.a"), step2),
        Candidate(Triple("pour_XyZ789.a", "instanceof", "pour.a"), step2),
        Candidate(Triple("pour_XyZ789.a", "object", "hot_water.o"), step2),
        Candidate(Triple("pour_XyZ789.a", "in", "cup.o"), step2),
    ]


def _snapshot(kb: KnowledgeBase) -> tuple:
    return (
        [(e.name, e.layer, e.ktype, e.description, dict(e.properties)) for e in kb.entities()],
        kb.triples(),
    )


def test_every_relation_has_a_signature():
    assert set(SIGNATURES) == set(RELATIONS)


def test_make_drink_knowledge_fits_the_signatures():
    kb = build_make_drink_kb(include_tests="full")
    assert check_triples(kb.triples(), kb) == []


@pytest.mark.skillkg_data
@pytest.mark.parametrize("variant", ["meta", "skillkg"])
def test_skillkg_fits_the_signatures(skillkg_root, variant):
    from kg.datasets import load_skillkg

    kb = load_skillkg(skillkg_root, variant=variant).to_knowledge_base()
    assert check_triples(kb.triples(), kb) == []


def test_template_update_writes_everything_with_provenance(any_kb):
    _seed(any_kb)
    result = update(any_kb, _template(), timestamp="2025-01-01T00:00:00+00:00")
    assert set(result.created) == {
        "Brew_Tea.t",
        "place_AbC123.a",
        "pour_XyZ789.a",
        "pour.a",
        "hot_water.o",
    }
    assert len(result.triples) == 12
    assert [s.describe() for s in any_kb.action_sequence("Brew_Tea.t")] == [
        "place(human.i, tea_bag.o, in cup.o)",
        "pour(hot_water.o, in cup.o)",
    ]
    records = provenance_of(any_kb, "place_AbC123.a")
    assert [r.provenance.locator for r in records] == ["step 1", "step 2"]  # next: from step 2
    assert records[0].provenance == Provenance(
        "howto:tea.md", "rules", "step 1", "Place 1 tea bag in your teacup."
    )
    assert records[0].created and records[0].update == result.update_id
    assert ("in", "cup.o") in records[0].triples
    task = provenance_of(any_kb, "Brew_Tea.t")
    assert [r.provenance.locator for r in task] == ["step 1", "step 2"]
    found = triple_provenance(any_kb, Triple("place_AbC123.a", "next", "pour_XyZ789.a"))
    assert [r.provenance.locator for r in found] == ["step 2"]
    assert provenance_of(any_kb, "cup.o") == []  # a tail records nothing


def test_rejections_name_the_problem_and_nothing_is_written(any_kb):
    _seed(any_kb)
    before = _snapshot(any_kb)
    bad = [
        Candidate(Triple("place_AbC123.a", "inside", "cup.o"), SOURCE),
        Candidate(Triple("place_AbC123.a", "subject", "cup.o"), SOURCE),
        Candidate(Triple("place_AbC123.a", "instanceof", "pour.a"), SOURCE),
        Candidate(Triple("place_AbC123.a", "next", "place_AbC123.a"), SOURCE),
        Candidate(Triple("place_AbC123.a", "object", "teapot"), SOURCE),
        Candidate(Triple("cup.o", "next", "place_AbC123.a"), SOURCE),
    ]
    entity = EntityCandidate(Entity.from_name("cup.o", description="A cup."), SOURCE)
    conflict = EntityCandidate(Entity("human.i", Layer.AGENT, KnowledgeType.TEMPLATE), OTHER)
    validation = validate(any_kb, [*_template(), *bad], [entity, conflict])
    codes = [r.code for r in validation.rejected]
    assert codes == [
        "type_conflict",
        "unknown_relation",
        "layer_mismatch",
        "concept_mismatch",
        "self_loop",
        "bad_name",
        "layer_mismatch",
    ]
    assert "known relations" in validation.rejected[1].reason
    assert "agent" in validation.rejected[2].reason
    with pytest.raises(UpdateRejectedError, match="7 candidate"):
        write(any_kb, validation)
    assert _snapshot(any_kb) == before


def test_partial_write_keeps_the_accepted_part(any_kb):
    _seed(any_kb)
    bad = Candidate(Triple("place_AbC123.a", "inside", "cup.o"), SOURCE)
    result = update(any_kb, [*_template(), bad], partial=True)
    assert [r.code for r in result.rejected] == ["unknown_relation"]
    assert any_kb.has_entity("Brew_Tea.t")
    assert ("inside", "cup.o") not in any_kb.out_edges("place_AbC123.a")


def test_create_limits_new_entities(any_kb):
    _seed(any_kb)
    validation = validate(any_kb, _template(), create={Layer.TASK, Layer.ACTION})
    assert {r.code for r in validation.rejected} == {"new_entity_not_allowed"}
    assert [r.candidate.triple.tail for r in validation.rejected] == ["hot_water.o"]
    assert "pour.a" in validation.created  # a new action concept is allowed


def test_second_update_appends_provenance_and_skips_present_triples(any_kb):
    _seed(any_kb)
    update(any_kb, _template())
    again = Candidate(Triple("place_AbC123.a", "in", "cup.o"), OTHER)
    extra = Candidate(Triple("tea_bag.o", "typeof", "tea.o"), OTHER)
    description = EntityCandidate(Entity.from_name("tea_bag.o", description="A bag."), OTHER)
    result = update(any_kb, [again, extra], [description])
    assert result.present == (Triple("place_AbC123.a", "in", "cup.o"),)
    assert result.triples == (Triple("tea_bag.o", "typeof", "tea.o"),)
    assert result.created == ("tea.o",) and "tea_bag.o" in result.enriched
    assert any_kb.get_entity("tea_bag.o").description == "A bag."
    assert [r.provenance.source for r in provenance_of(any_kb, "tea_bag.o")] == [OTHER.source]
    assert len(provenance_of(any_kb, "place_AbC123.a")) == 2  # the present triple adds none


def test_update_id_is_deterministic():
    ids = []
    for _ in range(2):
        kb = MemoryStore()
        _seed(kb)
        ids.append(update(kb, _template()).update_id)
    assert ids[0] == ids[1] and len(ids[0]) == 6


class _RefusingStore(MemoryStore):
    refuse = False

    def add(self, entities=(), triples=()):
        if self.refuse:
            raise StoreError("disk full")
        super().add(entities, triples)


def test_a_refused_write_leaves_the_store_unchanged():
    kb = _RefusingStore()
    _seed(kb)
    kb.refuse = True
    before = _snapshot(kb)
    with pytest.raises(UpdateError, match="disk full"):
        update(kb, _template())
    assert _snapshot(kb) == before


def test_provenance_needs_a_source_and_an_extractor():
    with pytest.raises(UpdateError, match="source"):
        Provenance("", "rules")
