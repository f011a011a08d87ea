"""The synthetic two-view benchmark: overlap, renaming, splits, determinism."""

from __future__ import annotations

import pytest

from kg.schema import parse_name
from kg.update.alignment import AlignmentError
from kg.update.alignment.synthetic import SyntheticConfig, two_views

pytestmark = pytest.mark.skillkg_data


@pytest.fixture(scope="module")
def triples(skillkg_root):
    from kg.datasets import load_skillkg

    kb = load_skillkg(skillkg_root, "meta").to_knowledge_base()
    return [(t.head, t.relation, t.tail) for t in kb.triples()]


@pytest.fixture(scope="module")
def views(triples):
    return two_views(triples, seed=0)


def test_views_overlap_and_have_unmatched_entities(views):
    s = views.stats
    assert s["entities"] == 3064
    assert s["counterpart_pairs"] < min(s["view_a_entities"], s["view_b_entities"])
    assert s["test_unmatched"] > 0 and s["valid_unmatched"] > 0
    assert s["seeds"] + s["valid_pairs"] + s["test_pairs"] == s["counterpart_pairs"]
    assert 0.5 < views.renamed < 1.0


def test_tasks_are_disjoint_and_candidates_exclude_seeds(views):
    valid, test = views.valid, views.test
    assert not set(valid.queries) & set(test.queries)
    assert valid.candidates == test.candidates
    assert all(c.startswith("B:") for c in test.candidates)
    assert any(t is None for t in test.targets)
    graph_nodes = {n for h, _, t in test.triples for n in (h, t)}
    assert set(test.queries) <= graph_nodes and set(test.candidates) <= graph_nodes
    assert any(n.startswith("S:") for n in graph_nodes)  # seeds merged


def test_renamed_actions_get_new_hashes(views):
    pairs = [(q, t) for q, t in zip(views.test.queries, views.test.targets, strict=True) if t]
    actions = [(q, t) for q, t in pairs if parse_name(q[2:]).identifier is not None]
    assert len(actions) > 100
    assert all(parse_name(t[2:]).identifier is not None for _, t in actions)
    assert sum(q[-8:] != t[-8:] for q, t in actions) == len(actions)  # new hashes


def test_same_seed_same_views(triples, views):
    again = two_views(triples, seed=0)
    assert again.test.queries == views.test.queries and again.test.labels == views.test.labels
    other = two_views(triples, seed=1)
    assert other.test.queries != views.test.queries


def test_config_is_checked():
    with pytest.raises(AlignmentError, match="overlap"):
        SyntheticConfig(overlap=1.5)
    with pytest.raises(AlignmentError, match="test pairs"):
        SyntheticConfig(seeds=0.6, valid=0.4)
