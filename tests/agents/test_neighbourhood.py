"""Relation-aware neighbourhood distances and the embedding agents' choice, on a toy KB."""

import pytest
import torch

from agents.embedding import EmbeddingAgent
from agents.kge.neighbourhood import chamfer, neighbourhood_distance, relation_paths
from kg.store import MemoryStore
from kg.store.base import Entity, Triple

OBJECTS = ("x.o", "p.o", "q.o", "r.o")
CONCEPTS = ("can.o", "bottle.o", "jar.o", "cat_a.o", "cat_b.o", "pourable.o", "scoopable.o")
TASKS = ("Pour.t", "Stir.t", "Pour_X.t", "Pour_P.t", "Pour_Q.t", "Stir_R.t")


@pytest.fixture
def toy_kb():
    """x (new) is packaged like p (a bottle and a can both afford pouring) and named like q.

    r is x's twin, but its prior is of another task type.
    """
    store = MemoryStore()
    store.add(
        [Entity.from_name(n) for n in OBJECTS + CONCEPTS + TASKS],
        [
            Triple("x.o", "category", "cat_a.o"),
            Triple("x.o", "packaging", "can.o"),
            Triple("p.o", "category", "cat_b.o"),
            Triple("p.o", "packaging", "bottle.o"),
            Triple("q.o", "category", "cat_a.o"),
            Triple("q.o", "packaging", "jar.o"),
            Triple("r.o", "category", "cat_a.o"),
            Triple("r.o", "packaging", "can.o"),
            Triple("can.o", "affords", "pourable.o"),
            Triple("bottle.o", "affords", "pourable.o"),
            Triple("jar.o", "affords", "scoopable.o"),
            *(Triple(f"Pour_{o}.t", "instanceof", "Pour.t") for o in "XPQ"),
            *(Triple(f"Pour_{o}.t", "object", f"{o.lower()}.o") for o in "XPQ"),
            Triple("Stir_R.t", "instanceof", "Stir.t"),
            Triple("Stir_R.t", "object", "r.o"),
        ],
    )
    return store


def one_hot(near: tuple[str, str] = ("can.o", "bottle.o")) -> dict[str, torch.Tensor]:
    """One-hot embeddings, except that the two ``near`` entities share a vector."""
    names = OBJECTS + CONCEPTS + TASKS
    vectors = {n: torch.eye(len(names))[i] for i, n in enumerate(names)}
    vectors[near[1]] = vectors[near[0]]
    return vectors


def agent_with(vectors: dict[str, torch.Tensor], **weights: float) -> EmbeddingAgent:
    """An embedding agent whose 'learned' embeddings are ``vectors``."""
    agent = EmbeddingAgent("transe", **weights)
    agent.names = tuple(vectors)
    agent._ids = {n: i for i, n in enumerate(agent.names)}
    agent._vectors = torch.stack(list(vectors.values()))
    agent._unit = torch.nn.functional.normalize(agent._vectors, dim=1)
    return agent


def test_relation_paths_follow_out_edges(toy_kb):
    assert relation_paths(toy_kb, "x.o", 0) == {(): frozenset({"x.o"})}
    paths = relation_paths(toy_kb, "x.o", 2)
    assert paths[("packaging",)] == {"can.o"}
    assert paths[("packaging", "affords")] == {"pourable.o"}
    assert ("category", "affords") not in paths  # no such edge: no such path
    with pytest.raises(ValueError, match="hops must be >= 0"):
        relation_paths(toy_kb, "x.o", -1)


def test_chamfer_is_zero_on_a_subset_and_asymmetric():
    eye = torch.eye(3)
    assert chamfer(eye[:1], eye) == 0.0
    assert chamfer(eye, eye[:1]) == pytest.approx(2 * 2**0.5 / 3)


def test_neighbourhood_distance_averages_over_shared_paths(toy_kb):
    vectors = one_hot()
    x, p, q = (relation_paths(toy_kb, n, 2) for n in ("x.o", "p.o", "q.o"))
    # x vs p: itself and category differ, packaging (can ~ bottle) and affordance agree
    assert neighbourhood_distance(x, p, vectors.get) == pytest.approx(2**0.5 / 2)
    # x vs q: only the category agrees
    assert neighbourhood_distance(x, q, vectors.get) == pytest.approx(3 * 2**0.5 / 4)
    assert neighbourhood_distance(x, p, lambda name: None) is None


def test_agent_chooses_by_object_neighbourhood_within_the_task_type(toy_kb):
    priors = ["Pour_Q.t", "Pour_P.t", "Stir_R.t"]
    agent = agent_with(one_hot())
    assert agent.choose(toy_kb, "Pour_X.t", priors) == "Pour_P.t"
    # without the task-type term, r (x's twin, of another task type) wins
    assert agent_with(one_hot(), type_weight=0.0).choose(toy_kb, "Pour_X.t", priors) == "Stir_R.t"
    # with jar ~ can instead of bottle ~ can, q is the nearer object
    assert agent_with(one_hot(("can.o", "jar.o"))).choose(toy_kb, "Pour_X.t", priors) == "Pour_Q.t"
    # objects only (hops 0): every other object is equally far; ties go to the first prior
    flat = agent_with(one_hot(), object_hops=0)
    assert flat.choose(toy_kb, "Pour_X.t", priors) == "Pour_Q.t"
    assert agent.scores(toy_kb, "Pour_X.t", priors) == agent.scores(toy_kb, "Pour_X.t", priors)
