import math

import pytest
import torch

from agents.kge import filtered_mrr, split_validation
from kg.evaluation.ranking import evaluate

from .conftest import toy_triples

pytestmark = pytest.mark.usefixtures("one_thread")


class RandomScorer:
    """Fixed random scores with many ties (to exercise realistic ranks)."""

    def __init__(self, num_entities: int, num_relations: int) -> None:
        gen = torch.Generator().manual_seed(0)
        self.tail = torch.randint(0, 4, (num_entities, num_relations, num_entities), generator=gen)
        self.head = torch.randint(0, 4, (num_entities, num_relations, num_entities), generator=gen)

    def score_tails(self, h, r):
        return self.tail[h, r].float()

    def score_heads(self, r, t):
        return self.head[t, r].float()


def test_filtered_mrr_agrees_with_the_benchmark_evaluator():
    triples = toy_triples()
    scorer = RandomScorer(30, 3)
    evaluation, known = triples[:25], triples[25:]
    expected = evaluate(scorer, evaluation, 30, filter_triples=known).metrics()["mrr"]
    got = filtered_mrr(scorer, evaluation, known, 30, batch_size=7)
    assert got == pytest.approx(expected, abs=1e-9)
    assert math.isnan(filtered_mrr(scorer, triples[:0], known, 30))


def test_split_validation_keeps_every_entity_in_train():
    triples = toy_triples(per_relation=40)
    train, valid = split_validation(triples, 0.2, seed=1)
    unique = torch.unique(triples, dim=0).shape[0]
    assert valid.shape[0] > 0 and train.shape[0] + valid.shape[0] == unique
    seen = set(train[:, [0, 2]].flatten().tolist())
    assert set(valid[:, [0, 2]].flatten().tolist()) <= seen
    again = split_validation(triples, 0.2, seed=1)
    assert torch.equal(again[1], valid)
    assert split_validation(triples, 0.0)[1].shape == (0, 3)
    with pytest.raises(ValueError, match="fraction"):
        split_validation(triples, 1.0)
