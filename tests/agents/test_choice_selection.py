"""Leave-one-out selection of the embedding agents' choice weights, on a toy knowledge base."""

import pytest
import torch

from agents.choice_selection import (
    DEFAULT_WEIGHTS,
    ChoiceWeights,
    candidate_priors,
    choice_grid,
    family,
    held_out_edges,
    leave_one_out,
    prior_templates,
)
from agents.embedding import EmbeddingAgent
from kg.store import MemoryStore
from kg.store.base import Entity, Triple

OBJECTS = ("a.o", "b.o", "c.o", "d.o", "can.o", "jar.o", "cup.o", "ur5.i")
TASKS = ("Pour.t", "Scoop.t", "Pour_A.t", "Pour_B.t", "Pour_C.t", "Pour_D.t")
ACTIONS = ("pour_1.a", "pour_2.a", "scoop_3.a", "scoop_4.a")
CONCEPTS = ("pour.a", "scoop.a", "Pour_From.s")


@pytest.fixture
def toy_kb():
    """Four one-step priors, all of task type Pour; a and b are canned, c and d jarred.

    a and b are poured, c and d scooped: the packaging (one hop from the object) tells the
    right prior, the task type does not. Pour_A also demonstrates the skill Pour_From.s.
    """
    store = MemoryStore()
    store.add(
        [Entity.from_name(n) for n in OBJECTS + TASKS + ACTIONS + CONCEPTS],
        [
            *(Triple(f"{o}.o", "packaging", "can.o") for o in "ab"),
            *(Triple(f"{o}.o", "packaging", "jar.o") for o in "cd"),
            *(Triple(f"Pour_{o.upper()}.t", "instanceof", "Pour.t") for o in "abcd"),
            *(Triple(f"Pour_{o.upper()}.t", "object", f"{o}.o") for o in "abcd"),
            Triple("Pour_A.t", "instanceof", "Pour_From.s"),
        ],
    )
    for task, action, obj in (("Pour_A.t", "pour_1.a", "a.o"), ("Pour_B.t", "pour_2.a", "b.o"),
                              ("Pour_C.t", "scoop_3.a", "c.o"),
                              ("Pour_D.t", "scoop_4.a", "d.o")):  # fmt: skip
        concept = action.split("_")[0] + ".a"
        store.add_triples(
            [
                Triple(task, "contain", action),
                Triple(task, "start", action),
                Triple(task, "end", action),
                Triple(action, "instanceof", concept),
                Triple(action, "subject", "ur5.i"),
                Triple(action, "object", obj),
                Triple(action, "into", "cup.o"),
            ]
        )
    return store


def agent_with(kb, **weights):
    """An embedding agent whose 'learned' embeddings are one-hot (fit skipped)."""
    names = [e.name for e in kb.entities()]
    agent = EmbeddingAgent("transe", **weights)
    agent.names = tuple(names)
    agent._ids = {n: i for i, n in enumerate(names)}
    agent._vectors = torch.eye(len(names))
    agent._unit = agent._vectors.clone()
    return agent


def test_grid_starts_with_the_default_and_is_distinct():
    grid = choice_grid()
    assert grid[0] == DEFAULT_WEIGHTS == ChoiceWeights(1.0, 1.0, 2, 0.0)
    assert len(set(grid)) == len(grid)
    assert all(w.node_weight == 0.0 for w in grid)
    assert [w.complexity() for w in grid[1:]] == sorted(w.complexity() for w in grid[1:])


def test_priors_family_and_held_out_view(toy_kb):
    assert prior_templates(toy_kb) == ["Pour_A.t", "Pour_B.t", "Pour_C.t", "Pour_D.t"]
    assert candidate_priors(toy_kb) == prior_templates(toy_kb)  # no composite templates
    assert family(toy_kb, "Pour_A.t") == {"Pour_A.t"}
    # the held-out prior is seen as a new task: type and objects, no actions, no skill
    assert held_out_edges(toy_kb, "Pour_A.t") == [("instanceof", "Pour.t"), ("object", "a.o")]


def test_selected_weights_have_the_best_leave_one_out_accuracy(toy_kb):
    agent = agent_with(toy_kb)
    selection = agent.select_choice_weights(toy_kb)
    by_weights = {row.weights: row for row in selection.rows}
    best = max(row.correct for row in selection.rows)
    assert by_weights[selection.selected].correct == best == selection.reachable == 4
    # objects alone (hops 0) cannot tell the canned from the jarred: every other object is
    # equally far, so the first candidate is taken
    assert by_weights[ChoiceWeights(0.0, 1.0, 0)].correct < best
    # ties go to the earliest setting of the grid: here the default reaches the best too
    assert selection.selected == DEFAULT_WEIGHTS
    assert agent.choice_weights == DEFAULT_WEIGHTS and agent.weights_source == "selected"
    assert selection.rows[0].choices == {
        "Pour_A.t": "Pour_B.t",
        "Pour_B.t": "Pour_A.t",
        "Pour_C.t": "Pour_D.t",
        "Pour_D.t": "Pour_C.t",
    }
    report = selection.as_dict()
    assert report["selected"] == DEFAULT_WEIGHTS.as_dict() and len(report["table"]) == 13


def test_held_out_prior_is_never_its_own_candidate(toy_kb):
    seen = []

    def scorer(held_out, candidates, weights):
        seen.append((held_out, tuple(candidates)))
        return [0.0] * len(candidates)

    leave_one_out(toy_kb, scorer, grid=[DEFAULT_WEIGHTS])
    assert seen and all(held_out not in candidates for held_out, candidates in seen)


def test_selection_prefers_a_strictly_better_setting_and_breaks_ties_by_order(toy_kb):
    good, bad = ChoiceWeights(0.0, 1.0, 1), ChoiceWeights(0.0, 1.0, 0)
    agent = agent_with(toy_kb)
    selection = agent.select_choice_weights(toy_kb, grid=[bad, good])
    assert selection.selected == good and agent.object_hops == 1 and agent.type_weight == 0.0
    # equal accuracy: the first wins, whatever its weights
    tie = agent.select_choice_weights(toy_kb, grid=[good, ChoiceWeights(1.0, 1.0, 1)])
    assert tie.selected == good
    again = agent_with(toy_kb).select_choice_weights(toy_kb, grid=[bad, good])
    assert again == selection  # deterministic


def test_explicit_weights_skip_selection(toy_kb, monkeypatch):
    import agents.embedding as embedding

    calls = []
    monkeypatch.setattr(embedding, "leave_one_out", lambda *a, **k: calls.append(a))
    monkeypatch.setattr(embedding, "train_kge", lambda *a, **k: (_Model(a[2]), None))
    given = EmbeddingAgent("transe", object_hops=0)
    given.fit(toy_kb)
    assert not calls and given.choice_selection is None and given.weights_source == "given"
    assert given.choice_weights == ChoiceWeights(1.0, 1.0, 0, 0.0)
    auto = EmbeddingAgent("transe")
    assert auto.select_weights and auto.weights_source == "default"
    assert auto.choice_weights == DEFAULT_WEIGHTS


class _Model(torch.nn.Module):
    """A stand-in for a trained model (every entity vector is the same)."""

    def __init__(self, n: int) -> None:
        super().__init__()
        self.n = n

    def entity_vectors(self) -> torch.Tensor:
        return torch.ones(self.n, 4)
