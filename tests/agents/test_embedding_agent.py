import pytest
import torch

from agents.embedding import EmbeddingAgent
from agents.kge import CONFIGS, LineBFSConfig
from agents.registry import AGENTS, make_agent
from kg.makedrink import build_make_drink_kb
from kg.store import MemoryStore

pytestmark = pytest.mark.usefixtures("one_thread")

PRIORS = ["Pour_Soda_a.t", "Pour_Coffee_a.t", "Pour_Tea_a.t", "Pour_Milk_a.t"]


def quick(name):
    extra = {"line": LineBFSConfig(samples=50_000, batch_size=4096)} if name == "line-bfs" else {}
    return CONFIGS[name](dim=16, epochs=40, batch_size=256, lr=0.02, eval_every=10,
                         time_budget=5.0, **extra)  # fmt: skip


@pytest.fixture(scope="module")
def kb():
    return build_make_drink_kb()


@pytest.fixture(scope="module")
def fitted(kb):
    return EmbeddingAgent("distmult", quick("distmult"), seed=0).fit(kb)


@pytest.mark.parametrize("name", ["transe", "distmult", "rgcn", "line-bfs"])
def test_every_embedding_agent_fits_and_chooses(name, kb):
    agent = make_agent(name, config=quick(name)).fit(kb)
    assert agent.name == name
    scores = agent.scores(kb, "Pour_Coffee_e.t", PRIORS)
    assert len(scores) == len(PRIORS) and all(s <= 0 for s in scores)
    assert agent.choose(kb, "Pour_Coffee_e.t", PRIORS) in PRIORS
    assert agent.history.best_valid_mrr is not None  # early stopping on the held-out slice


def test_scores_are_negative_distances(fitted, kb):
    task, prior = "Pour_Coffee_e.t", "Pour_Coffee_a.t"
    plain = EmbeddingAgent.__new__(EmbeddingAgent)
    plain.__dict__.update(fitted.__dict__, object_weight=0.0, type_weight=0.0, node_weight=1.0)
    unit = torch.nn.functional.normalize(torch.stack([fitted.embedding(task),
                                                      fitted.embedding(prior)]), dim=1)  # fmt: skip
    expected = -float((unit[0] - unit[1]).norm())
    assert plain.scores(kb, task, [prior]) == [pytest.approx(expected, abs=1e-6)]
    # the type and object terms add distances: scores only go down
    assert fitted.scores(kb, task, [prior])[0] <= 0.0
    both = EmbeddingAgent.__new__(EmbeddingAgent)
    both.__dict__.update(fitted.__dict__, node_weight=1.0)
    assert both.scores(kb, task, [prior])[0] <= expected + 1e-6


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
