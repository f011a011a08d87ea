"""Tests of the rank-based link-prediction evaluator (kg.evaluation.ranking)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import torch

from kg.evaluation.metrics import METRICS, METRICS_BY_KEY, compute_metrics
from kg.evaluation.ranking import FilterIndex, RankingEvaluator, evaluate
from kg.evaluation.scorers import ElementwiseScorer, LinkScorer, PrecomputedScorer

FIXTURE = Path(__file__).parent / "data" / "pykeen_reference.npz"

# Tiny hand-computed example: 5 entities, 2 relations, one test triple (0, 0, 2).
TEST = torch.tensor([[0, 0, 2]])
KNOWN = torch.tensor([[0, 0, 1], [0, 0, 4], [3, 0, 2], [0, 1, 0], [1, 1, 2]])
TAIL_ROW = torch.tensor([[3.0, 5.0, 3.0, 1.0, 3.0]])  # (0, 0, ?): true tail 2 scores 3
HEAD_ROW = torch.tensor([[0.5, 0.9, 0.1, 0.9, 0.2]])  # (?, 0, 2): true head 0 scores 0.5


def tiny(filter_triples: torch.Tensor | None = KNOWN):
    scorer = PrecomputedScorer(TEST, tail_scores=TAIL_ROW, head_scores=HEAD_ROW)
    return evaluate(scorer, TEST, num_entities=5, filter_triples=filter_triples)


def test_hand_computed_ties_raw():
    res = tiny()
    # Tail: one strictly better (entity 1) -> optimistic 2; >= 3: entities 0, 1, 2, 4 -> 4.
    assert res.get_ranks("tail", "optimistic", "raw").tolist() == [2.0]
    assert res.get_ranks("tail", "pessimistic", "raw").tolist() == [4.0]
    assert res.get_ranks("tail", "realistic", "raw").tolist() == [3.0]
    # Head: entities 1 and 3 (0.9) beat 0.5, no tie -> 3 for every rank type.
    for rank_type in ("optimistic", "pessimistic", "realistic"):
        assert res.get_ranks("head", rank_type, "raw").tolist() == [3.0]


def test_hand_computed_filtered():
    res = tiny()
    # Tail: known tails 1 and 4 of (0, 0, ?) leave the competition; 0 still ties with 2.
    assert res.get_ranks("tail", "optimistic", "filtered").tolist() == [1.0]
    assert res.get_ranks("tail", "pessimistic", "filtered").tolist() == [2.0]
    assert res.get_ranks("tail", "realistic", "filtered").tolist() == [1.5]
    # Head: known head 3 of (?, 0, 2) leaves; head 1 (same score 0.9) is not known.
    assert res.get_ranks("head", "realistic", "filtered").tolist() == [2.0]
    m = res.metrics("both", "realistic", "filtered")
    assert m["mrr"] == pytest.approx((1 / 2 + 1 / 1.5) / 2)
    assert m["mr"] == pytest.approx(1.75)
    assert m["hits_at_1"] == 0.0
    assert m["hits_at_3"] == 1.0
    assert m["count"] == 2


def test_filter_is_per_relation_and_keeps_own_target():
    # (0, 1, 0) and (1, 1, 2) are true for relation 1 only: without the relation-0 triples
    # nothing is filtered, although the test triple itself is in the filter.
    res = tiny(filter_triples=torch.tensor([[0, 1, 1], [0, 1, 4], [3, 1, 2], [0, 0, 2]]))
    for side in ("head", "tail"):
        for rank_type in ("optimistic", "pessimistic", "realistic"):
            assert torch.equal(
                res.get_ranks(side, rank_type, "filtered"), res.get_ranks(side, rank_type, "raw")
            )


def test_no_filter_means_raw_only():
    res = tiny(filter_triples=None)
    assert res.settings == ("raw",)
    with pytest.raises(ValueError, match="without filter_triples"):
        res.get_ranks(setting="filtered")
    assert list(res.to_dict()["metrics"]) == ["raw"]


def test_empty_filter_adds_test_triples_only():
    res = tiny(filter_triples=torch.zeros(0, 3, dtype=torch.long))
    assert res.settings == ("filtered", "raw")
    assert torch.equal(res.get_ranks(setting="filtered"), res.get_ranks(setting="raw"))


def test_perfect_model_mrr_one_and_ranks_one_based():
    gen = torch.Generator().manual_seed(1)
    num_e, num_r = 30, 3
    flat = torch.randperm(num_e * num_r * num_e, generator=gen)[:200]
    triples = torch.stack([flat // (num_r * num_e), (flat // num_e) % num_r, flat % num_e], 1)
    truth = torch.zeros(num_e, num_r, num_e)
    truth[triples[:, 0], triples[:, 1], triples[:, 2]] = 1.0
    res = evaluate(
        lambda h, r: truth[h, r],
        triples,
        num_e,
        filter_triples=triples,
        score_heads=lambda r, t: truth[:, r, t].T,
    )
    for rank_type in ("optimistic", "pessimistic", "realistic"):
        assert torch.all(res.get_ranks("both", rank_type, "filtered") == 1.0)
    assert res.metrics()["mrr"] == 1.0
    assert res.metrics()["mr"] == 1.0
    assert res.metrics()["hits_at_1"] == 1.0
    raw = res.get_ranks("both", "realistic", "raw")
    assert raw.min() >= 1.0 and raw.max() > 1.0  # shared queries tie with other true answers


def brute_force(tail_table, head_table, triples, known, num_e):
    """Per-query Python reference: {(setting, side): [(optimistic, pessimistic), ...]}."""
    true_set = {tuple(x) for x in known.tolist()} | {tuple(x) for x in triples.tolist()}
    out = {}
    for setting in ("raw", "filtered"):
        for side in ("head", "tail"):
            ranks = []
            for h, r, t in triples.tolist():
                row = tail_table[h, r] if side == "tail" else head_table[r, t]
                target = t if side == "tail" else h
                better = equal = 0
                for e in range(num_e):
                    cand = (h, r, e) if side == "tail" else (e, r, t)
                    if e != target and setting == "filtered" and cand in true_set:
                        continue
                    better += float(row[e]) > float(row[target])
                    equal += float(row[e]) == float(row[target])
                ranks.append((1 + better, better + equal))
            out[(setting, side)] = ranks
    return out


@pytest.mark.parametrize("batch_size", [1, 7, 1000])
def test_matches_brute_force_reference(batch_size):
    gen = torch.Generator().manual_seed(3)
    num_e, num_r = 25, 3
    tail_table = torch.randint(0, 4, (num_e, num_r, num_e), generator=gen).float()
    head_table = torch.randint(0, 4, (num_r, num_e, num_e), generator=gen).float()
    flat = torch.randperm(6 * num_r * num_e, generator=gen)[:150]  # heads < 6: shared queries
    all_triples = torch.stack([flat // (num_r * num_e), (flat // num_e) % num_r, flat % num_e], 1)
    test, known = all_triples[:40], all_triples[40:]
    res = evaluate(
        lambda h, r: tail_table[h, r],
        test,
        num_e,
        filter_triples=known,
        batch_size=batch_size,
        score_heads=lambda r, t: head_table[r, t],
    )
    ref = brute_force(tail_table, head_table, test, known, num_e)
    for (setting, side), ranks in ref.items():
        opt, pes = torch.tensor(ranks, dtype=torch.float64).T
        assert torch.equal(res.get_ranks(side, "optimistic", setting), opt)
        assert torch.equal(res.get_ranks(side, "pessimistic", setting), pes)
        assert torch.equal(res.get_ranks(side, "realistic", setting), (opt + pes) / 2)


def load_pykeen_fixture():
    data = np.load(FIXTURE)
    reference = dict(
        zip(data["metric_names"].tolist(), data["metric_values"].tolist(), strict=True)
    )
    return data, reference


@pytest.mark.parametrize("case", ["ties", "continuous"])
def test_agrees_with_pykeen_rank_based_evaluator(case):
    data, reference = load_pykeen_fixture()
    tail_table = torch.as_tensor(data[f"{case}/tail_table"].astype(np.float32))
    head_table = torch.as_tensor(data[f"{case}/head_table"].astype(np.float32))
    res = evaluate(
        lambda h, r: tail_table[h, r],
        torch.as_tensor(data["test_triples"]),
        int(data["num_entities"]),
        filter_triples=torch.as_tensor(data["filter_triples"]),
        batch_size=13,
        score_heads=lambda r, t: head_table[r, t],
    )
    checked = 0
    for name, expected in reference.items():
        ref_case, setting, side, rank_type, key = name.split("/")
        if ref_case != case:
            continue
        # PyKEEN accumulates in float32: its MR (~20) carries ~1e-6 absolute rounding.
        ours = res.metrics(side, rank_type, setting)[key]
        assert ours == pytest.approx(expected, rel=1e-6, abs=1e-6), name
        checked += 1
    assert checked == 2 * 3 * 3 * len(METRICS)


def test_per_relation_breakdown():
    triples = torch.tensor([[0, 0, 1], [1, 0, 2], [2, 1, 0]])
    # Tail scores: query i's true tail gets rank 1, 2, 3 (no ties); heads always rank 1.
    tail = torch.tensor([[0.0, 9.0, 1.0], [5.0, 0.0, 4.0], [1.0, 2.0, 3.0]])
    head = torch.tensor([[9.0, 0.0, 0.0], [0.0, 9.0, 0.0], [0.0, 0.0, 9.0]])
    res = evaluate(PrecomputedScorer(triples, tail, head), triples, 3, num_relations=4)
    per_tail = res.per_relation("tail", setting="raw")
    assert sorted(per_tail) == [0, 1]  # relations 2 and 3 have no test triple
    assert per_tail[0]["count"] == 2
    assert per_tail[0]["mrr"] == pytest.approx((1 + 1 / 2) / 2)
    assert per_tail[0]["mr"] == pytest.approx(1.5)
    assert per_tail[1]["mr"] == pytest.approx(3.0)
    per_both = res.per_relation("both", setting="raw")
    assert per_both[1]["count"] == 2
    assert per_both[1]["mr"] == pytest.approx(2.0)
    assert per_both[0]["hits_at_1"] == pytest.approx(3 / 4)


def test_to_dict_json_and_summary():
    res = tiny()
    d = res.to_dict()
    text = json.dumps(d, allow_nan=False)
    assert json.loads(text)["metrics"]["filtered"]["both"]["realistic"]["mrr"] == pytest.approx(
        (1 / 2 + 1 / 1.5) / 2
    )
    assert d["per_relation"]["filtered"]["0"]["tail"]["mr"] == 1.5
    assert d["rank_base"] == 1
    specs = {s["key"]: s for s in d["metric_specs"]}
    assert specs["mrr"]["higher_is_better"] is True and specs["mr"]["higher_is_better"] is False
    assert specs["mr"]["upper"] == "inf"
    summary = res.summary()
    for word in ("MRR", "Hits@10", "filtered", "raw", "both", "realistic"):
        assert word in summary


def test_metric_declarations():
    assert [m.key for m in METRICS] == ["mrr", "hits_at_1", "hits_at_3", "hits_at_10", "mr"]
    assert METRICS_BY_KEY["hits_at_3"].k == 3
    for spec in METRICS:
        assert spec.lower < spec.upper
        assert spec.higher_is_better == (spec.key != "mr")
    m = compute_metrics(torch.tensor([1.0, 2.5, 12.0]))
    assert m["hits_at_3"] == pytest.approx(2 / 3)
    assert m["hits_at_1"] == pytest.approx(1 / 3)
    assert math.isnan(compute_metrics(torch.zeros(0))["mrr"])


def distmult(num_e=20, num_r=3, dim=8):
    gen = torch.Generator().manual_seed(5)
    ent, rel = torch.randn(num_e, dim, generator=gen), torch.randn(num_r, dim, generator=gen)
    return ent, rel


def test_elementwise_scorer_adapter_matches_dense():
    ent, rel = distmult()

    def score_hrt(h, r, t):
        return (ent[h] * rel[r] * ent[t]).sum(-1)

    adapter = ElementwiseScorer(score_hrt, num_entities=20, max_pairs=50)  # forces chunks
    assert isinstance(adapter, LinkScorer)
    h, r, t = torch.tensor([0, 5, 7]), torch.tensor([0, 2, 1]), torch.tensor([3, 3, 19])
    torch.testing.assert_close(adapter.score_tails(h, r), (ent[h] * rel[r]) @ ent.T)
    torch.testing.assert_close(adapter.score_heads(r, t), (ent[t] * rel[r]) @ ent.T)


def test_precomputed_scorer_checks():
    triples = torch.tensor([[0, 0, 1], [0, 0, 2]])  # one tail query, two head queries
    rows = torch.tensor([[1.0, 2.0, 3.0], [1.0, 2.0, 0.0]])
    with pytest.raises(ValueError, match="tail_scores differ between rows of the same tail query"):
        PrecomputedScorer(triples, tail_scores=rows, head_scores=rows)
    with pytest.raises(ValueError, match=r"tail_scores must have shape \[len\(triples\)"):
        PrecomputedScorer(triples, tail_scores=rows[:1], head_scores=rows[:1])
    with pytest.raises(ValueError, match="head_scores must be a tensor of shape"):
        PrecomputedScorer(triples, tail_scores=rows, head_scores=rows[:, :2])
    with pytest.raises(ValueError, match=r"triples\[0\] has tail id 4 out of range \[0, 3\)"):
        PrecomputedScorer(torch.tensor([[0, 0, 4]]), rows[:1], rows[:1])
    with pytest.raises(ValueError, match="triples is empty"):
        PrecomputedScorer(torch.zeros(0, 3, dtype=torch.long), rows[:0], rows[:0])
    scorer = PrecomputedScorer(triples, tail_scores=rows[[0, 0]], head_scores=rows)
    with pytest.raises(ValueError, match="a tail query has no precomputed scores"):
        scorer.score_tails(torch.tensor([1]), torch.tensor([0]))


@pytest.mark.parametrize(
    ("triples", "message"),
    [
        (torch.tensor([[0, 0, 5]]), r"triples\[0\] has tail id 5 out of range \[0, 5\)"),
        (torch.tensor([[-1, 0, 2]]), r"triples\[0\] has head id -1 out of range"),
        (torch.tensor([[0, -2, 2]]), r"triples\[0\] has relation id -2: relation ids must be >= 0"),
        (torch.zeros(0, 3, dtype=torch.long), "triples is empty"),
        (torch.tensor([[0, 0]]), r"must have shape \[n, 3\] \(h, r, t\), got \(1, 2\)"),
        (torch.tensor([0, 0, 2]), r"must have shape \[n, 3\]"),
        (torch.tensor([[0.0, 0.0, 2.0]]), "must hold integer ids, got dtype torch.float32"),
    ],
)
def test_bad_triples(triples, message):
    scorer = PrecomputedScorer(TEST, TAIL_ROW, HEAD_ROW)
    with pytest.raises(ValueError, match=message):
        evaluate(scorer, triples, 5)


def test_bad_arguments():
    scorer = PrecomputedScorer(TEST, TAIL_ROW, HEAD_ROW)
    with pytest.raises(ValueError, match=r"filter_triples\[1\] has tail id 9 out of range"):
        evaluate(scorer, TEST, 5, filter_triples=torch.tensor([[0, 0, 1], [0, 0, 9]]))
    with pytest.raises(ValueError, match="num_entities must be a positive int"):
        evaluate(scorer, TEST, 0)
    with pytest.raises(ValueError, match="batch_size must be a positive int"):
        evaluate(scorer, TEST, 5, batch_size=0)
    with pytest.raises(
        ValueError, match=r"filter_triples\[3\] has relation id 1 out of range \[0, 1\)"
    ):
        evaluate(scorer, TEST, 5, filter_triples=KNOWN, num_relations=1)
    with pytest.raises(ValueError, match="pass score_heads"):
        evaluate(lambda h, r: TAIL_ROW, TEST, 5)
    with pytest.raises(ValueError, match="must be a LinkScorer or a callable"):
        evaluate(42, TEST, 5)


@pytest.mark.parametrize(
    ("tail_fn", "message"),
    [
        (lambda h, r: torch.zeros(1, 4), r"tail scorer returned shape \(1, 4\), expected"),
        (lambda h, r: torch.zeros(1, 5, dtype=torch.long), "must return floating scores"),
        (lambda h, r: torch.tensor([[0.0, math.nan, 0.0, 0.0, 0.0]]), "returned NaN scores"),
        (lambda h, r: [[0.0] * 5], "must return a torch.Tensor"),
    ],
)
def test_bad_scores(tail_fn, message):
    with pytest.raises(ValueError, match=message):
        evaluate(tail_fn, TEST, 5, score_heads=lambda r, t: HEAD_ROW)


def test_device_argument_and_num_relations_check():
    seen = []

    def tails(h, r):
        seen.append(h.device.type)
        return TAIL_ROW

    res = evaluate(tails, TEST, 5, KNOWN, score_heads=lambda r, t: HEAD_ROW, device="cpu")
    assert seen == ["cpu"] and res.get_ranks("tail", "realistic").tolist() == [1.5]
    with pytest.raises(ValueError, match="num_relations must be a positive int"):
        evaluate(tails, TEST, 5, score_heads=lambda r, t: HEAD_ROW, num_relations=0)


def test_infinite_scores_are_ranked_not_rejected():
    row = torch.tensor([[math.inf, -math.inf, 0.0, math.inf, -math.inf]])
    res = evaluate(lambda h, r: row, TEST, 5, score_heads=lambda r, t: row)
    assert res.get_ranks("tail", "realistic", "raw").tolist() == [3.0]
    assert res.get_ranks("head", "realistic", "raw").tolist() == [1.5]


def test_filter_index_lookup():
    index = FilterIndex(torch.tensor([[0, 0, 1], [0, 0, 1], [0, 0, 3], [2, 1, 0]]), 2, "tail")
    assert index.keys.tolist() == [0, 5]
    assert index.offsets.tolist() == [0, 2, 3]
    rows, cols = index.lookup(torch.tensor([0, 5, 1]), torch.tensor([3, 2, 0]))
    assert rows.tolist() == [0, 1] and cols.tolist() == [1, 0]


def test_prepared_evaluator_ranks_like_evaluate_for_every_scorer():
    ent, rel = distmult(num_e=20, num_r=3)
    gen = torch.Generator().manual_seed(2)
    triples = torch.stack([torch.randint(20, (40,), generator=gen),
                           torch.randint(3, (40,), generator=gen),
                           torch.randint(20, (40,), generator=gen)], 1)  # fmt: skip
    evaluation, known = triples[:15], triples[15:]
    evaluator = RankingEvaluator(evaluation, 20, known, batch_size=4)
    for scale in (1.0, -1.0, 0.0):  # three scorers, the last one all ties

        def tails(h, r, s=scale):
            return s * (ent[h] * rel[r]) @ ent.T

        def heads(r, t, s=scale):
            return s * (ent[t] * rel[r]) @ ent.T

        expected = evaluate(tails, evaluation, 20, known, score_heads=heads)
        got = evaluator.evaluate(tails, score_heads=heads)
        for key, ranks in expected.ranks.items():
            assert torch.equal(got.ranks[key], ranks), key
        adapter = ElementwiseScorer(
            lambda h, r, t, s=scale: s * (ent[h] * rel[r] * ent[t]).sum(-1), 20
        )
        assert evaluator.mrr(adapter) == pytest.approx(expected.metrics()["mrr"], abs=1e-12)
    all_ties = evaluator.evaluate(lambda h, r: torch.zeros(h.numel(), 20),
                                  score_heads=lambda r, t: torch.zeros(t.numel(), 20))  # fmt: skip
    assert bool((all_ties.get_ranks() > 1).all())  # a tie is never counted as a win
    raw_only = RankingEvaluator(evaluation, 20)
    assert raw_only.mrr(adapter) == pytest.approx(
        evaluate(adapter, evaluation, 20).metrics(setting="raw")["mrr"]
    )
