import numpy as np
import pytest
import torch

from agents.embedding import EmbeddingAgent, kb_triples
from agents.kge import CONFIGS, LineBFSConfig, split_validation
from agents.registry import AGENTS, make_agent
from kg.evaluation.ranking import evaluate
from kg.makedrink import build_make_drink_kb
from kg.schema import RELATIONS
from kg.store import MemoryStore

pytestmark = pytest.mark.usefixtures("one_thread")

PRIORS = ["Pour_Soda_a.t", "Pour_Coffee_a.t", "Pour_Tea_a.t", "Pour_Milk_a.t"]


def quick(name):
    extra = {"line": LineBFSConfig(samples=50_000, batch_size=4096)} if name == "line-bfs" else {}
    return CONFIGS[name](dim=16, epochs=40, batch_size=256, lr=0.02, eval_every=10, **extra)


@pytest.fixture(scope="module")
def kb():
    return build_make_drink_kb()


@pytest.fixture(scope="module")
def fitted(kb):
    return EmbeddingAgent("distmult", quick("distmult"), seed=0).fit(kb)


def _unit_distance(agent, a, b):
    unit = torch.nn.functional.normalize(torch.stack([agent.embedding(a), agent.embedding(b)]))
    return float((unit[0] - unit[1]).norm())


def _view(agent, **weights):
    """The fitted agent scoring with other choice weights (no refit)."""
    other = EmbeddingAgent.__new__(EmbeddingAgent)
    other.__dict__.update(agent.__dict__, **weights)
    return other


@pytest.mark.parametrize("name", ["transe", "distmult", "rgcn", "line-bfs"])
def test_every_embedding_agent_fits_and_chooses(name, kb):
    agent = make_agent(name, config=quick(name)).fit(kb)
    assert agent.name == name and agent.weights_source == "selected"
    assert len(agent.choice_selection.rows) == 13
    # task type alone: the prior of the new task's own type is at distance 0, the others not
    by_type = _view(agent, type_weight=1.0, object_weight=0.0, node_weight=0.0)
    stir = ["Pour_Tea_a.t", "Pour_Soda_a.t", "Stir_Tea_a.t"]
    assert by_type.choose(kb, "Stir_Tea_e.t", stir) == "Stir_Tea_a.t"
    assert (
        by_type.scores(kb, "Stir_Tea_e.t", stir)[2]
        == 0.0
        > max(by_type.scores(kb, "Stir_Tea_e.t", stir)[:2])
    )
    assert by_type.choose(kb, "Pour_Coffee_e.t", ["Stir_Milk_a.t", "Pour_Coffee_a.t"]) == (
        "Pour_Coffee_a.t"
    )
    # node distance alone: the scores order the priors as the embeddings say
    by_node = _view(agent, type_weight=0.0, object_weight=0.0, node_weight=1.0)
    task = "Pour_Coffee_e.t"
    expected = [-_unit_distance(agent, task, prior) for prior in PRIORS]
    assert by_node.scores(kb, task, PRIORS) == pytest.approx(expected, abs=1e-6)
    assert by_node.choose(kb, task, PRIORS) == PRIORS[int(np.argmax(expected))]


@pytest.mark.parametrize("name", ["transe", "rgcn"])
def test_early_stopping_mrr_is_the_evaluators(name, kb):
    """The agent stops on the benchmark's protocol: filtered (every KB triple), both sides."""
    agent = EmbeddingAgent(name, quick(name), seed=2, valid_fraction=0.1).fit(kb)
    triples, names = kb_triples(kb)
    assert names == agent.names
    _, valid = split_validation(triples, 0.1, seed=2)
    result = evaluate(agent.model, valid, len(names), triples, num_relations=len(RELATIONS))
    assert agent.history.best_valid_mrr == pytest.approx(result.metrics()["mrr"], abs=1e-12)
    assert agent.history.best_valid_mrr == max(r.valid_mrr for r in agent.history.records)


def test_every_term_adds_a_distance(fitted, kb):
    task, prior = "Pour_Coffee_e.t", "Pour_Coffee_a.t"
    node = _view(fitted, object_weight=0.0, type_weight=0.0, node_weight=1.0)
    assert node.scores(kb, task, [prior]) == [pytest.approx(-_unit_distance(fitted, task, prior))]
    every = _view(fitted, object_weight=1.0, type_weight=1.0, node_weight=1.0)
    assert every.scores(kb, task, [prior])[0] < node.scores(kb, task, [prior])[0]  # objects differ
    assert fitted.scores(kb, task, ["Stir_Milk_a.t"])[0] < 0.0  # another type, other objects


def test_same_seed_same_choice_scores(kb, fitted):
    again = EmbeddingAgent("distmult", quick("distmult"), seed=0).fit(kb)
    assert again.scores(kb, "Stir_Tea_e.t", PRIORS) == fitted.scores(kb, "Stir_Tea_e.t", PRIORS)


def test_task_outside_the_kb_is_placed_by_its_objects(fitted, kb):
    assert not kb.has_entity("Shake_Coffee_e.t")
    assert len(fitted.scores(kb, "Shake_Coffee_e.t", PRIORS)) == len(PRIORS)
    with pytest.raises(ValueError, match="no embedding and no objects"):
        fitted.scores(kb, "Shake_Nothing_Known.t", PRIORS)


def test_save_and_load_give_identical_scores(fitted, kb, tmp_path):
    path = fitted.save(tmp_path / "agent.pt")
    loaded = EmbeddingAgent.load(path, **fitted.choice_weights.as_dict())  # selected weights
    assert loaded.name == "distmult" and loaded.names == fitted.names
    assert loaded.scores(kb, "Pour_Coffee_e.t", PRIORS) == fitted.scores(kb, "Pour_Coffee_e.t",
                                                                          PRIORS)  # fmt: skip


def test_clear_errors(fitted, kb):
    with pytest.raises(ValueError, match=r"'Pour_Nowhere\.t' was not in the knowledge base"):
        fitted.scores(kb, "Pour_Coffee_e.t", ["Pour_Nowhere.t"])
    with pytest.raises(ValueError, match="call fit"):
        EmbeddingAgent("transe").scores(kb, "Pour_Coffee_e.t", PRIORS)
    with pytest.raises(ValueError, match="no triples"):
        EmbeddingAgent("transe").fit(MemoryStore())
    with pytest.raises(ValueError, match="unknown embedding model 'conve'"):
        EmbeddingAgent("conve")
    with pytest.raises(ValueError, match="no prior templates"):
        fitted.choose(kb, "Pour_Coffee_e.t", [])
    with pytest.raises(ValueError, match="type_weight must be finite and >= 0"):
        EmbeddingAgent("transe", type_weight=-1.0)
    with pytest.raises(ValueError, match="object_hops must be >= 0"):
        EmbeddingAgent("transe", object_hops=-1)


def test_registry_names_and_unknown_agent():
    assert {"transe", "distmult", "line-bfs", "rgcn"} <= set(AGENTS)
    known = r"unknown agent 'nope'; known agents: .*distmult.*line-bfs.*rgcn.*transe"
    with pytest.raises(ValueError, match=known):
        make_agent("nope")
