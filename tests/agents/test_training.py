import time

import pytest
import torch

from agents.kge import (
    CONFIGS,
    DistMultConfig,
    LineBFSConfig,
    LineBFSTransEConfig,
    RGCNConfig,
    TransEConfig,
    config_from_dict,
    load_checkpoint,
    save_checkpoint,
    split_validation,
    train_kge,
)
from kg.evaluation.ranking import RankingEvaluator, evaluate

from .conftest import toy_triples

pytestmark = pytest.mark.usefixtures("one_thread")

N, R = 30, 3


def quick(name, **over):
    """A config that overfits the toy graph in a few seconds."""
    base = dict(dim=32, epochs=200, batch_size=64, lr=0.02, label_smoothing=0.0,
                eval_every=10, patience=100)  # fmt: skip
    if name == "line-bfs":
        base["line"] = LineBFSConfig(samples=100_000, batch_size=4096)
    if name == "rgcn":
        base.update(dropout=0.0, lr=0.01)
    base.update(over)
    return CONFIGS[name](**base)


@pytest.mark.parametrize("name", ["transe", "distmult", "rgcn", "line-bfs"])
def test_tiny_overfit_reaches_high_filtered_mrr(name, toy):
    start = time.perf_counter()
    epochs = 300 if name == "transe" else 150
    model, history = train_kge(name, toy, N, R, quick(name, epochs=epochs), seed=0)
    assert time.perf_counter() - start < 15
    assert RankingEvaluator(toy, N, toy).mrr(model) > 0.9
    assert history.stopped == "epochs" and history.records[-1].epoch == epochs
    assert all(r.valid_mrr is None for r in history.records)


def test_margin_objective_trains(toy):
    config = quick("transe", objective="margin", epochs=100, lr=0.01)
    _, history = train_kge("transe", toy, N, R, config, seed=0)
    assert history.records[-1].loss < history.records[0].loss
    with pytest.raises(ValueError, match="1-n"):
        train_kge("rgcn", toy, N, R, quick("rgcn", objective="margin", epochs=1))


@pytest.mark.parametrize("name", ["transe", "rgcn", "line-bfs"])
def test_same_seed_same_model_other_seed_other_model(name, toy):
    config = quick(name, epochs=5)
    h, r = toy[:4, 0], toy[:4, 1]
    a = train_kge(name, toy, N, R, config, seed=3)[0].score_tails(h, r)
    b = train_kge(name, toy, N, R, config, seed=3)[0].score_tails(h, r)
    c = train_kge(name, toy, N, R, config, seed=4)[0].score_tails(h, r)
    assert torch.equal(a, b)
    assert not torch.allclose(a, c)


def test_early_stopping_restores_the_best_state(toy):
    calls = []

    def validate(model):  # improves twice, then gets worse
        calls.append(len(calls))
        return [0.1, 0.5, 0.9, 0.2, 0.3, 0.1, 0.0][min(len(calls) - 1, 6)]

    model, history = train_kge("distmult", toy, N, R, quick("distmult", eval_every=2, patience=3),
                               validate=validate)  # fmt: skip
    assert history.stopped == "patience"
    assert history.best_epoch == 6 and history.best_valid_mrr == 0.9
    assert [r.epoch for r in history.records] == [2, 4, 6, 8, 10, 12]
    assert not model.training


@pytest.mark.parametrize("name", ["transe", "rgcn"])
def test_early_stopping_mrr_is_the_evaluators_and_its_state_is_returned(name, toy):
    train, valid = split_validation(toy, 0.25, seed=0)
    evaluator = RankingEvaluator(valid, N, toy)
    seen = []

    def validate(model):
        seen.append(evaluator.mrr(model))
        return seen[-1]

    model, history = train_kge(name, train, N, R, quick(name, epochs=60), validate=validate)
    reported = evaluate(model, valid, N, filter_triples=toy).metrics()  # the benchmark's numbers
    assert history.best_valid_mrr == pytest.approx(reported["mrr"], abs=1e-12)
    assert history.best_valid_mrr == max(seen) == max(r.valid_mrr for r in history.records)
    assert len(set(seen)) > 1  # training moved the validation MRR


def test_same_seed_same_history_and_mrr(toy):
    """The budget is in epochs: two runs of one seed agree on every figure but the seconds."""
    train, valid = split_validation(toy, 0.25, seed=0)
    evaluator = RankingEvaluator(valid, N, toy)
    config = quick("line-bfs", epochs=40, eval_every=5, patience=2)

    def run(seed):
        model, history = train_kge("line-bfs", train, N, R, config, evaluator.mrr, seed=seed)
        records = [(r.epoch, r.loss, r.valid_mrr) for r in history.records]
        pretrain = {k: history.pretrain[k] for k in ("pairs", "samples")}  # not the seconds
        figures = (records, history.best_epoch, history.best_valid_mrr, history.stopped, pretrain)
        return figures, evaluator.mrr(model)

    first, again, other = run(1), run(1), run(2)
    assert first == again
    assert first[0][0] != other[0][0]
    assert first[0][3] in ("patience", "epochs")


def test_epoch_budget_ends_training(toy):
    _, history = train_kge("distmult", toy, N, R, quick("distmult", epochs=7, eval_every=3))
    assert history.stopped == "epochs" and history.epochs_run == 7
    assert [r.epoch for r in history.records] == [3, 6, 7]


def test_max_seconds_is_a_safety_net_that_says_it_fired(toy):
    config = quick("distmult", epochs=100_000, max_seconds=0.5)
    start = time.perf_counter()
    _, history = train_kge("distmult", toy, N, R, config)
    assert time.perf_counter() - start < 5
    assert history.stopped == "time" and history.epochs_run < 100_000
    with pytest.raises(ValueError, match="max_seconds must be > 0 or None"):
        DistMultConfig(max_seconds=0)


def test_split_validation_keeps_every_entity_in_train():
    triples = toy_triples(per_relation=40)
    train, valid = split_validation(triples, 0.2, seed=1)
    unique = torch.unique(triples, dim=0).shape[0]
    assert valid.shape[0] > 0 and train.shape[0] + valid.shape[0] == unique
    seen = set(train[:, [0, 2]].flatten().tolist())
    assert set(valid[:, [0, 2]].flatten().tolist()) <= seen
    again = split_validation(triples, 0.2, seed=1)
    assert torch.equal(again[1], valid)
    assert not torch.equal(split_validation(triples, 0.2, seed=2)[1], valid)
    assert split_validation(triples, 0.0)[1].shape == (0, 3)
    with pytest.raises(ValueError, match="fraction"):
        split_validation(triples, 1.0)


@pytest.mark.parametrize("name", ["transe", "distmult", "rgcn", "line-bfs"])
def test_checkpoint_round_trip_gives_identical_scores(name, toy, tmp_path):
    config = quick(name, epochs=3)
    model, history = train_kge(name, toy, N, R, config)
    names = [f"e{i}.o" for i in range(N)]
    path = save_checkpoint(tmp_path / f"{name}.pt", model, name, config, names, ["a", "b", "c"],
                           history)  # fmt: skip
    loaded, info = load_checkpoint(path)
    h, r, t = toy.unbind(1)
    assert torch.equal(loaded.score_tails(h, r), model.score_tails(h, r))
    assert torch.equal(loaded.score_heads(r, t), model.score_heads(r, t))
    assert info["entity_names"] == names and info["relation_names"] == ["a", "b", "c"]
    assert info["config"] == config and info["name"] == name
    assert info["history"]["records"][-1]["epoch"] == 3


def test_bad_input_is_named(toy, tmp_path):
    with pytest.raises(ValueError, match=r"unknown model 'conve'.*transe"):
        train_kge("conve", toy, N, R)
    with pytest.raises(ValueError, match="train is empty"):
        train_kge("transe", torch.zeros(0, 3, dtype=torch.long), N, R)
    bad = toy.clone()
    bad[5, 2] = N
    with pytest.raises(ValueError, match=r"train\[5\] has tail id 30 out of range \[0, 30\)"):
        train_kge("transe", bad, N, R)
    bad = toy.clone()
    bad[2, 1] = -1
    with pytest.raises(ValueError, match=r"train\[2\] has relation id -1"):
        train_kge("distmult", bad, N, R)
    bad[2, 1] = R
    with pytest.raises(ValueError, match=r"train\[2\] has relation id 3 out of range \[0, 3\)"):
        train_kge("distmult", bad, N, R)
    with pytest.raises(ValueError, match=r"shape \[n, 3\]"):
        train_kge("transe", toy[:, :2], N, R)
    with pytest.raises(ValueError, match="integer ids"):
        train_kge("transe", toy.float(), N, R)
    with pytest.raises(ValueError, match="needs a TransEConfig"):
        train_kge("transe", toy, N, R, DistMultConfig())
    with pytest.raises(ValueError, match="dim must be >= 1"):
        TransEConfig(dim=0)
    with pytest.raises(ValueError, match="objective"):
        TransEConfig(objective="hinge")
    with pytest.raises(ValueError, match="unknown RGCNConfig field"):
        config_from_dict("rgcn", {"dim": 8, "colour": "red"})
    (tmp_path / "x.pt").write_bytes(b"")
    torch.save({"format": "other"}, tmp_path / "x.pt")
    with pytest.raises(ValueError, match="not a skillkg-kge/1 checkpoint"):
        load_checkpoint(tmp_path / "x.pt")


def test_line_bfs_config_round_trips_through_a_dict():
    from dataclasses import asdict

    config = LineBFSTransEConfig(dim=16, line=LineBFSConfig(depth=3))
    again = config_from_dict("line-bfs", asdict(config))
    assert again == config and again.line.depth == 3
    assert config_from_dict("rgcn", asdict(RGCNConfig(num_bases=2))).num_bases == 2
