from __future__ import annotations

import pytest

from agents.registry import make_agent
from benchmarks.skill_transfer.symbolic import run_symbolic
from benchmarks.submission import make_submission, validate_submission
from tests.agents.external_agent import CategoryAgent, DuckAgent

CATEGORY = "tests.agents.external_agent:CategoryAgent"
DUCK = "tests.agents.external_agent:DuckAgent"


def test_import_path_makes_the_class_with_kwargs() -> None:
    agent = make_agent(CATEGORY, seed=3)
    assert isinstance(agent, CategoryAgent)
    assert agent.seed == 3
    assert isinstance(make_agent(DUCK), DuckAgent)


def test_registered_names_still_work() -> None:
    assert make_agent("pattern").name == "pattern"
    with pytest.raises(ValueError, match=r"unknown agent 'nope'.*package\.module:ClassName"):
        make_agent("nope")


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("tests.agents.no_such_module:Agent", r"cannot import module 'tests\.agents\.no_such_"),
        ("tests.agents.external_agent:Missing", r"has no attribute 'Missing'"),
        ("tests.agents.external_agent:not_a_class", r"'not_a_class' is a int, not a class"),
        ("tests.agents.external_agent:NoChoose", r"not an agents\.base\.Agent subclass.*choose"),
        (":Agent", r"'package\.module:ClassName'"),
        ("tests.agents.external_agent:", r"'package\.module:ClassName'"),
    ],
)
def test_bad_import_paths_name_the_problem(name: str, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        make_agent(name)


def test_constructor_that_rejects_the_kwargs() -> None:
    with pytest.raises(ValueError, match=r"NoSeed'.*does not accept \['seed'\]"):
        make_agent("tests.agents.external_agent:NoSeed", seed=0)


def test_external_agents_run_the_skill_transfer_benchmark() -> None:
    report = run_symbolic(
        lambda name, seed: make_agent(name, seed=seed),
        [CATEGORY, DUCK],
        seeds=2,
        progress=lambda line: None,
    )
    tests = report["tests"]
    for name in (CATEGORY, DUCK):
        entry = report["agents"][name]
        assert len(entry["choices"]) == 2 * len(tests)
        submission = make_submission(report, name, commit="0" * 40)
        assert validate_submission(submission) == []
    category = report["agents"][CATEGORY]["sequence_accuracy"]["mean"]
    duck = report["agents"][DUCK]["sequence_accuracy"]["mean"]
    assert category >= duck  # choosing within the category is never worse than a fixed prior
    assert make_submission(report, CATEGORY, commit="0" * 40)["version"] == "1.2.3"
