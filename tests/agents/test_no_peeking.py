"""Agents read the knowledge base only: never the catalogue, its ``[rules]``, a ground truth
or an environment.

Every registered agent is fitted and asked on knowledge bases built beforehand, while every
function that loads a catalogue, derives a rule's plan or a ground truth, or makes an
environment is replaced, in every module that holds it, by a poison that fails the test when
called. The agents must still choose a prior for every test task.
"""

from __future__ import annotations

import dataclasses
import sys

import pytest

import kg.makedrink.catalogue
import kg.makedrink.rules
from agents.kge.configs import CONFIGS
from agents.registry import AGENTS, make_agent
from kg.makedrink import build_make_drink_kb, load_catalogue
from kg.makedrink.novel import committed_catalogues

#: Functions an agent must never reach, by module.
FORBIDDEN = {
    kg.makedrink.rules: ("ground_truth", "ground_truth_for", "plan_for", "plan_template",
                         "check_sequence"),
    kg.makedrink.catalogue: ("load_catalogue", "parse_catalogue"),
}  # fmt: skip


class PeekedError(AssertionError):
    """An agent reached what only the benchmark's judge may read."""


def _poison(name: str):
    def poisoned(*args: object, **kwargs: object) -> None:
        raise PeekedError(f"an agent called {name}: agents read the knowledge base only")

    return poisoned


@pytest.fixture
def poisoned(monkeypatch: pytest.MonkeyPatch) -> None:
    """Replace every forbidden function wherever it is bound, and gymnasium.make."""
    import gymnasium

    originals = {id(getattr(m, n)): f"{m.__name__}.{n}" for m, ns in FORBIDDEN.items() for n in ns}
    for module in list(sys.modules.values()):
        for attribute, value in list(getattr(module, "__dict__", {}).items()):
            if id(value) in originals and callable(value):
                monkeypatch.setattr(module, attribute, _poison(originals[id(value)]))
    monkeypatch.setattr(gymnasium, "make", _poison("gymnasium.make"))


def _quick(name: str) -> dict[str, object]:
    """Constructor arguments: embedding agents train briefly (the test is about access)."""
    if name in CONFIGS:
        return {"config": dataclasses.replace(CONFIGS[name](), epochs=2)}
    return {}


@pytest.fixture(scope="module")
def knowledge() -> list[tuple[object, list[str], list[str]]]:
    """(kb, priors, test task nodes) of the packaged catalogue and a text-only novel one."""
    out = []
    for path in (None, committed_catalogues("text-only")[0]):
        catalogue = load_catalogue(path)
        kb = build_make_drink_kb(catalogue)
        out.append((kb, [t.name for t in catalogue.priors()], [t.name for t in catalogue.tests()]))
    return out


def test_the_poison_works(poisoned: None) -> None:
    with pytest.raises(PeekedError):
        kg.makedrink.load_catalogue()
    with pytest.raises(PeekedError):
        kg.makedrink.rules.ground_truth(None, "Pour_Tea_e")


@pytest.mark.parametrize("name", sorted(AGENTS))
def test_agents_choose_without_rules_ground_truth_or_env(
    name: str, knowledge: list, poisoned: None
) -> None:
    for kb, priors, tests in knowledge:
        agent = make_agent(name, seed=0, **_quick(name))
        agent.fit(kb)
        for test in tests:
            assert agent.choose(kb, test, priors) in priors
