"""Entity alignment: scorers, OpenEA-style metrics, the gold set, the synthetic two views."""

from __future__ import annotations

import math

import pytest
import torch

from kg.embedding.line_bfs import LineBFSConfig
from kg.update.alignment import (
    AlignmentError,
    AlignmentTask,
    combine,
    decide,
    line_bfs_scores,
    rank_metrics,
    select_threshold,
    string_scores,
    threshold_curve,
)
from kg.update.alignment.evaluate import realistic_ranks
from kg.update.alignment.gold import GROUPS, gold_task, load_gold
from kg.update.alignment.scorers import normalise_name, string_similarity

TINY = LineBFSConfig(dim=16, samples=60_000, batch_size=2048, share=64, depth=1)


def _two_stars() -> AlignmentTask:
    """Two hubs with the same 6 leaves (seeds) and a third hub with other leaves."""
    triples = [(f"x{k}.o", "with", f"leaf{k}.o") for k in range(6)]
    triples += [(f"y{k}.o", "with", f"leaf{k}.o") for k in range(6)]
    triples += [(f"z{k}.o", "with", f"other{k}.o") for k in range(6)]
    return AlignmentTask(
        "stars",
        tuple(triples),
        queries=tuple(f"x{k}.o" for k in range(6)),
        candidates=tuple(f"y{k}.o" for k in range(6)) + tuple(f"z{k}.o" for k in range(6)),
        targets=tuple(f"y{k}.o" for k in range(6)),
    )


def test_string_similarity():
    assert normalise_name("Bottled_Soy-Sauce.o") == "bottled soy sauce"
    sim = string_similarity(
        ["bottled_soy_sauce.o"], ["soy_sauce.o", "kettle.o", "bottled_soy_sauce.o"]
    )
    assert sim[0, 2] == pytest.approx(1.0)
    assert sim[0, 0] > 0.6 > sim[0, 1]


def test_a_query_is_never_aligned_to_itself():
    task = AlignmentTask("self", (("a.o", "with", "b.o"),), ("a.o",), ("a.o", "b.o"), ("b.o",))
    scores = string_scores(task)
    assert math.isinf(scores.similarity[0, 0]) and scores.similarity[0, 0] < 0
    assert decide(scores.similarity, task.target_index(), 0.0).true_positives == 1


def test_realistic_ranks_count_ties_half():
    sim = torch.tensor([[0.9, 0.5, 0.5, 0.5], [0.2, 0.8, 0.1, 0.0]], dtype=torch.float64)
    ranks = realistic_ranks(sim, torch.tensor([1, 1]))
    assert ranks.tolist() == [3.0, 1.0]  # 1 better + 2 tied (3 equal: 2, 3, 4 -> mean 3)
    metrics = rank_metrics(sim, torch.tensor([1, -1]))
    assert metrics["count"] == 1 and metrics["hits_at_1"] == 0.0 and metrics["mrr"] == 1 / 3


def test_decision_counts_unmatched_queries_as_false_positives():
    sim = torch.tensor([[0.9, 0.1], [0.2, 0.8], [0.7, 0.1]], dtype=torch.float64)
    targets = torch.tensor([0, 0, -1])  # 2nd aligned wrongly; 3rd has no counterpart
    d = decide(sim, targets, 0.5)
    assert (d.aligned, d.true_positives, d.with_counterpart) == (3, 1, 2)
    assert d.precision == pytest.approx(1 / 3) and d.recall == pytest.approx(0.5)
    strict = decide(sim, targets, 0.85)
    assert (strict.aligned, strict.precision, strict.recall) == (1, 1.0, 0.5)
    best = select_threshold(threshold_curve(sim, targets))
    assert best.f1 == pytest.approx(max(d.f1 for d in threshold_curve(sim, targets)))


def test_line_bfs_aligns_by_shared_neighbourhoods(one_thread):
    task = _two_stars()
    scores = line_bfs_scores(task, TINY, seed=0)
    assert rank_metrics(scores.similarity, task.target_index())["hits_at_1"] == 1.0
    assert scores.d_max == pytest.approx(2 * math.sqrt(2))
    again = line_bfs_scores(task, TINY, seed=0)
    assert torch.equal(scores.similarity, again.similarity)  # seeded
    # string similarity cannot tell x0 from y0 and z0 (same text distance)
    text = string_scores(task)
    assert rank_metrics(text.similarity, task.target_index())["hits_at_1"] < 1.0


def test_combination_and_its_checks(one_thread):
    task = _two_stars()
    s, e = string_scores(task), line_bfs_scores(task, TINY, seed=0)
    both = combine(s, e, 0.5)
    assert torch.allclose(both.similarity, 0.5 * s.similarity + 0.5 * e.similarity)
    assert torch.equal(combine(s, e, 1.0).similarity, s.similarity)
    with pytest.raises(AlignmentError, match=r"\[0, 1\]"):
        combine(s, e, 1.5)


def test_queries_outside_the_graph():
    task = AlignmentTask("lost", (("a.o", "with", "b.o"),), ("q.o",), ("a.o", "b.o"), (None,))
    with pytest.raises(AlignmentError, match="not in the graph"):
        line_bfs_scores(task, TINY)
    scores = line_bfs_scores(task, TINY, missing="zero")
    assert scores.stats["no_embedding"] == 1 and float(scores.similarity.max()) == 0.0


def test_task_checks_targets():
    with pytest.raises(AlignmentError, match="not among the candidates"):
        AlignmentTask("bad", (), ("a.o",), ("b.o",), ("c.o",))


def test_gold_file_is_well_formed():
    pairs = load_gold()
    with_target = [p for p in pairs if p.target is not None]
    assert len(with_target) >= 150
    assert {p.group for p in pairs} == set(GROUPS)
    assert {p.split for p in pairs} == {"dev", "test"}
    assert len({p.query for p in pairs}) == len(pairs)
    by_query = {p.query: p for p in pairs}
    assert by_query["bottled_soy_sauce.o"].target == "soy_sauce.o"
    assert by_query["material_area_x.o"].target is None


@pytest.mark.skillkg_data
def test_gold_targets_are_resolvable_skillkg_entities(skillkg_root):
    from kg.datasets import load_skillkg
    from kg.sparql_server.dataset import read_names, read_triples

    kb = load_skillkg(skillkg_root, "meta").to_knowledge_base()
    triples = [(t.head, t.relation, t.tail) for t in kb.triples()]
    root = skillkg_root / "construction"
    external = read_triples(root / "first_search" / "db_triple_list.txt")[0]
    missed = set(read_names(root / "first_search" / "obj_not_in_wiki.txt"))
    task = gold_task(triples, external, missed)  # raises if a target is not a candidate
    names = {n for t in triples for n in (t[0], t[2])}
    for pair in load_gold():
        if pair.group == "missed":
            assert pair.query in missed
        if pair.group == "duplicate":
            assert pair.query in names and pair.query not in missed
    assert len(task.candidates) == len({n for n in names if n[-2:] in (".o", ".i", ".l")}) - 122


@pytest.mark.skillkg_data
def test_gold_sources_carry_descriptions_of_the_task_names(skillkg_root):
    from kg.update.alignment.gold import load_gold_sources

    sources = load_gold_sources(skillkg_root)
    assert sources.missed and sources.external_triples and sources.kb_triples
    dev = gold_task(
        sources.kb_triples,
        sources.external_triples,
        sources.missed,
        split="dev",
        descriptions=sources.descriptions,
    )
    names = {*dev.queries, *dev.candidates}
    assert set(dev.descriptions) <= names and all(dev.descriptions.values())
    assert len(dev.descriptions) > len(dev.candidates) // 2  # most names are described
    assert dev.subset([0]).descriptions == dev.descriptions
