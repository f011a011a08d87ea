from __future__ import annotations

import pytest

from agents.pattern import PatternMatchingAgent
from kg.makedrink import build_make_drink_kb, load_catalogue
from kg.store import Entity, MemoryStore


@pytest.fixture(scope="module")
def kb() -> MemoryStore:
    return build_make_drink_kb(load_catalogue())


def test_nearest_prior_by_shortest_path(kb: MemoryStore) -> None:
    agent = PatternMatchingAgent().fit(kb)
    priors = ["Make_Coffee_a.t", "Pour_Soda_a.t", "Stir_Milk_a.t"]
    scores = agent.scores(kb, "Pour_Coffee_e.t", priors)
    assert scores[1] == -2.0  # both instanceof Pour_Drink.t
    assert scores[1] > max(scores[0], scores[2])
    assert agent.choose(kb, "Pour_Coffee_e.t", priors) == "Pour_Soda_a.t"


def test_ties_go_to_the_first_prior(kb: MemoryStore) -> None:
    agent = PatternMatchingAgent()
    pour = ["Pour_Soda_a.t", "Pour_Coffee_a.t", "Pour_Tea_a.t"]
    assert agent.choose(kb, "Pour_Tea_d.t", pour) == "Pour_Soda_a.t"
    assert agent.choose(kb, "Pour_Tea_d.t", pour[::-1]) == "Pour_Tea_a.t"


def test_unreachable_and_empty() -> None:
    kb = MemoryStore()
    kb.add([Entity.from_name("A_x.t"), Entity.from_name("B_y.t")])
    agent = PatternMatchingAgent()
    assert agent.scores(kb, "A_x.t", ["B_y.t"]) == [float("-inf")]
    with pytest.raises(ValueError, match="no prior templates"):
        agent.choose(kb, "A_x.t", [])
