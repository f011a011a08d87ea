"""The handling agent: preconditions, affordances and attributes read from the knowledge base."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from agents.handling import DEFAULT_WEIGHTS, HandlingAgent, HandlingWeights, weight_grid
from agents.registry import AGENTS, make_agent
from kg.makedrink import build_make_drink_kb, load_catalogue
from kg.makedrink.novel import committed_catalogues

SELECTION = Path(__file__).parents[2] / "results" / "skill_transfer" / "handling_selection.json"


@pytest.fixture(scope="module")
def packaged():
    catalogue = load_catalogue()
    kb = build_make_drink_kb(catalogue)
    return kb, [t.name for t in catalogue.priors()], HandlingAgent().fit(kb)


def test_registered_under_its_own_name() -> None:
    assert "handling" in AGENTS
    assert make_agent("handling", seed=3).name == "handling"


def test_preconditions_give_the_affordances_a_prior_needs(packaged) -> None:
    kb, _, agent = packaged
    assert agent.required_affordances(kb, "Pour_Coffee_a.t", "coffee_a.o") == ["scoopable.o"]
    assert sorted(agent.required_affordances(kb, "Pour_Soda_a.t", "soda_a.o")) == [
        "graspable.o",
        "pourable.o",
    ]
    assert "dippable.o" in agent.required_affordances(kb, "Stir_Tea_a.t", "tea_a.o")
    assert agent.required_affordances(kb, "Stir_Milk_a.t", "milk_a.o") == []  # the spoon's


def test_chooses_by_handling_not_by_category(packaged) -> None:
    kb, priors, agent = packaged
    assert agent.choose(kb, "Pour_Coffee_e.t", priors) == "Pour_Soda_a.t"  # a can is poured
    assert agent.choose(kb, "Stir_Coffee_c.t", priors) == "Stir_Tea_a.t"  # a bag is dipped
    assert agent.choose(kb, "Make_Milk_b.t", priors) == "Make_Coffee_a.t"  # a jar is scooped


def test_priors_of_another_task_type_score_minus_infinity(packaged) -> None:
    kb, priors, agent = packaged
    scores = dict(zip(priors, agent.scores(kb, "Pour_Tea_e.t", priors), strict=True))
    assert all(math.isinf(v) for k, v in scores.items() if not k.startswith("Pour_"))
    assert all(math.isfinite(v) for k, v in scores.items() if k.startswith("Pour_"))


def test_reads_an_attribute_from_the_description_when_the_graph_lacks_it() -> None:
    path = committed_catalogues("text-only")[0]
    catalogue = load_catalogue(path)
    hidden = [b for b in catalogue.beverages.values() if "packaging" in b.not_in_graph]
    assert hidden
    agent = HandlingAgent().fit(build_make_drink_kb(catalogue))
    for bev in hidden:
        for attribute in ("form", "packaging"):
            reading = agent.view.reading(bev.name, attribute)
            assert reading.source == "text", (bev.key, attribute)
            assert reading.distribution == {f"{getattr(bev, attribute)}.o": 1.0}


def test_infers_a_missing_unstated_attribute_as_a_distribution() -> None:
    catalogue = load_catalogue(committed_catalogues("partial")[0])
    agent = HandlingAgent().fit(build_make_drink_kb(catalogue))
    missing = [b for b in catalogue.beverages.values() if "packaging" in b.not_in_graph]
    assert missing
    reading = agent.view.reading(missing[0].name, "packaging")
    assert reading.source == "inferred"
    assert math.isclose(sum(reading.distribution.values()), 1.0)
    assert set(reading.distribution) <= set(agent.view.values["packaging"])


def test_the_vocabulary_comes_from_the_graph(packaged) -> None:
    _, _, agent = packaged
    assert {"tin.o", "bottle.o", "tea_bag.o"} <= set(agent.view.values["packaging"])
    assert not {"cup.o", "spoon.o", "kettle.o"} & set(agent.view.values["packaging"])
    assert {"powder.o", "sparkling_liquid.o"} <= set(agent.view.values["form"])


def test_the_default_weights_are_the_committed_selection() -> None:
    selection = json.loads(SELECTION.read_text())
    assert selection["selected"]["weights"] == DEFAULT_WEIGHTS.as_dict()
    assert selection["dev_seeds"] == [100, 101, 102, 103, 104]  # not the evaluation seeds 0-4


def test_the_grid_starts_with_the_default_and_has_no_duplicates() -> None:
    grid = weight_grid()
    assert grid[0] == DEFAULT_WEIGHTS
    assert len(set(grid)) == len(grid)


def test_unfitted_agent_refuses_to_score() -> None:
    kb = build_make_drink_kb()
    with pytest.raises(ValueError, match="call fit"):
        HandlingAgent().scores(kb, "Pour_Tea_e.t", ["Pour_Soda_a.t"])


def test_deterministic(packaged) -> None:
    kb, priors, agent = packaged
    other = HandlingAgent(seed=7, weights=HandlingWeights(**DEFAULT_WEIGHTS.as_dict())).fit(kb)
    tests = [t.name for t in load_catalogue().tests()]
    assert [agent.choose(kb, t, priors) for t in tests] == [
        other.choose(kb, t, priors) for t in tests
    ]
