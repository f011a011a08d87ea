"""Long runs on the published SkillKG split (``-m slow``): the link-prediction goals.

Each model trains with its default config (its selected epoch budget, early stopping on the
validation MRR) on the split's lines as published, and is ranked by the one evaluator:
filtered, realistic, both sides, test filtered with train+valid+test, model selection on
valid only. Every test is self-contained: a model is trained the first time a test asks for
it and reused by the later ones of the session (the ``trained`` fixture).
"""

import functools
import os

import pytest
import torch

from agents.kge import LineBFSConfig, fit_line_bfs, train_kge
from kg.datasets import load_named_split
from kg.evaluation.ranking import RankingEvaluator, evaluate

pytestmark = [pytest.mark.slow, pytest.mark.skillkg_data, pytest.mark.usefixtures("one_thread")]

#: Lowest test MRR accepted per model (the paper's Table 2: 0.4129, 0.3433, 0.7384).
GOALS = {"transe": 0.55, "distmult": 0.50, "rgcn": 0.50, "line-bfs": 0.7384}


def _ids(frame):
    return torch.tensor(
        list(zip(*(frame[c].cat.codes for c in ("head", "relation", "tail")), strict=True))
    )


@pytest.fixture(scope="module")
def paper(skillkg_root):
    split = load_named_split("paper", skillkg_root)
    num_entities = len(split.train["head"].cat.categories)
    num_relations = len(split.train["relation"].cat.categories)
    return (*map(_ids, split), num_entities, num_relations)


@pytest.fixture(scope="module")
def trained(paper):
    """``trained(name) -> (test MRR, history)`` of the model trained with its defaults."""
    train, valid, test, num_entities, num_relations = paper
    known = torch.cat([train, valid])
    validation = RankingEvaluator(valid, num_entities, known)

    @functools.cache
    def run(name):
        model, history = train_kge(name, train, num_entities, num_relations,
                                   validate=validation.mrr)  # fmt: skip
        result = evaluate(model, test, num_entities, filter_triples=torch.cat([known, test]))
        return result.metrics()["mrr"], history

    return run


@pytest.mark.parametrize("name", list(GOALS))
def test_default_config_reaches_the_goal_on_the_paper_split(name, trained):
    mrr, history = trained(name)
    assert history.stopped != "time"  # the epoch budget or early stopping ended it
    assert mrr >= GOALS[name]


def test_best_model_reaches_080(trained):
    assert max(trained(name)[0] for name in GOALS) >= 0.80


def test_line_bfs_throughput(paper):
    """At least 0.5 M edge samples per second on the paper graph (one thread)."""
    train = paper[0]
    _, stats = fit_line_bfs(train[:, [0, 2]].T, paper[3], LineBFSConfig(samples=4_000_000))
    rate, load = stats["samples_per_s"], os.getloadavg()[0]
    if rate < 500_000 and load > (os.cpu_count() or 1):
        pytest.skip(f"{rate:.0f} samples/s on a busy machine (load {load:.1f}); not a measurement")
    assert rate >= 500_000
