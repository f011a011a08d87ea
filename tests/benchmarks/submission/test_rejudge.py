"""The validator re-judges: forged episodes fail, each one named; physics is re-simulated."""

from __future__ import annotations

import copy
import json
import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from agents.registry import make_agent
from benchmarks.cli import app
from benchmarks.common.stats import aggregate
from benchmarks.skill_transfer.symbolic import run_symbolic
from benchmarks.submission import check_submission, make_submission, validate_submission
from benchmarks.submission.checks import episode_accuracies

ROOT = Path(__file__).resolve().parents[3]
SHA = "0123456789abcdef0123456789abcdef01234567"
MACHINE = {"platform": "Linux", "python": "3.11.7", "processor": "x86_64", "cpus": 2}
runner = CliRunner()


def submit(report: dict, agent: str) -> dict:
    return make_submission(report, agent, commit=SHA, command="pytest", machine=MACHINE)


def restate(submission: dict) -> dict:
    """Make the stated metrics agree with the (edited) episodes, as a forger would."""
    physics = submission["execution"] == "physics"
    sequence, execution = episode_accuracies(submission["episodes"], submission["seeds"], physics)
    submission["metrics"]["sequence_accuracy"] = aggregate(sequence)
    if physics:
        submission["metrics"]["execution_accuracy"] = aggregate(execution)
    return submission


@pytest.fixture(scope="module")
def reference() -> dict:
    """The committed physics submission of pattern matching (27 templates x 5 trials x 3)."""
    return json.loads((ROOT / "results/submissions/skill_transfer__pattern.json").read_text())


def test_the_committed_submission_is_judged_right(reference: dict) -> None:
    verdict = check_submission(reference)
    assert verdict.problems == []
    assert verdict.rejudged == len(reference["episodes"]) == 405


def test_every_sequence_correct_flipped_to_true_fails_naming_each_episode(
    reference: dict,
) -> None:
    forged = copy.deepcopy(reference)
    wrong = [i for i, e in enumerate(forged["episodes"]) if not e["sequence_correct"]]
    assert wrong  # pattern matching gets some templates wrong
    for episode in forged["episodes"]:
        episode["sequence_correct"] = True
    restate(forged)
    assert forged["metrics"]["sequence_accuracy"]["mean"] == 1.0
    assert validate_submission(forged, rejudge=False) == []  # the arithmetic alone is fooled
    problems = validate_submission(forged)
    assert len(problems) == len(wrong)
    for index, problem in zip(wrong, problems, strict=True):
        episode = forged["episodes"][index]
        assert problem.startswith(
            f"episodes[{index}] (seed {episode['seed']}, template {episode['template']!r}, "
            f"trial {episode['trial']}, reset_seed {episode['reset_seed']}): sequence_correct "
            f"is true, but transferring {episode['chosen']!r} to {episode['template']!r} gives "
            "a different sequence"
        ), problem


def test_the_cli_rejects_the_forged_file(reference: dict, tmp_path: Path) -> None:
    forged = copy.deepcopy(reference)
    for episode in forged["episodes"]:
        episode["sequence_correct"] = True
    path = tmp_path / "forged.json"
    path.write_text(json.dumps(restate(forged)))
    result = runner.invoke(app, ["validate", str(path)])
    assert result.exit_code == 1
    named = re.findall(r"episodes\[(\d+)\] \(seed", result.output)
    assert len(named) == sum(not e["sequence_correct"] for e in reference["episodes"])
    assert "1 of 1 submission(s) invalid" in result.output


@pytest.fixture(scope="module")
def symbolic() -> dict:
    report = run_symbolic(lambda name, seed: make_agent(name, seed=seed), ["pattern"], 1,
                          progress=lambda _: None)  # fmt: skip
    return submit(report, "pattern")


def test_a_real_symbolic_run_validates_and_a_changed_choice_does_not(symbolic: dict) -> None:
    assert validate_submission(symbolic) == []
    forged = copy.deepcopy(symbolic)
    index, episode = next((i, e) for i, e in enumerate(forged["episodes"]) if e["sequence_correct"])
    right = episode["chosen"]
    episode["chosen"] = "Make_Coffee_a.t" if "Make_Coffee_a" not in right else "Pour_Soda_a.t"
    (problem,) = validate_submission(forged)
    assert problem.startswith(f"episodes[{index}] (seed 0, template {episode['template']!r}")
    assert "sequence_correct is true, but transferring" in problem


def test_unknown_templates_priors_and_task_types_are_named(symbolic: dict) -> None:
    forged = copy.deepcopy(symbolic)
    forged["episodes"][0]["chosen"] = "Pour_Coffee_e"  # a test template, not a prior
    forged["episodes"][1]["task_type"] = "Stir_Drink"
    forged["episodes"][2]["template"] = "Pour_Soda_a"  # a prior, not a test template
    problems = validate_submission(forged)
    assert any(re.match(r"episodes\[0\] .*chose 'Pour_Coffee_e', which is not a prior", p)
               for p in problems), problems  # fmt: skip
    assert any(re.match(r"episodes\[1\] .*task_type 'Stir_Drink', but", p) for p in problems)
    assert any(re.match(r"episodes\[2\] .*'Pour_Soda_a' is not a test template", p)
               for p in problems), problems  # fmt: skip


@pytest.fixture(scope="module")
def physics(physics_report: dict) -> dict:
    return submit(physics_report, "pattern")


def test_physics_episodes_are_simulated_again(physics: dict) -> None:
    assert physics["env_id"] == "SkillKG/AllTasks-v0"
    verdict = check_submission(physics, resimulate=10)
    assert verdict.problems == [] and verdict.notes == []
    assert verdict.resimulated == 2  # one seed x two trials, each its own simulation


def test_a_flipped_execution_is_caught_by_the_simulation(physics: dict) -> None:
    forged = copy.deepcopy(physics)
    episode = forged["episodes"][1]
    episode["execution_success"] = not episode["execution_success"]
    episode["failure_reason"] = None if episode["execution_success"] else "dropped: made up"
    restate(forged)
    assert validate_submission(forged) == []  # judging the sequence cannot see it
    problems = validate_submission(forged, resimulate=2)
    stated = "true" if episode["execution_success"] else "false"
    assert any(
        p.startswith(f"episodes[1] (seed 0, template 'Stir_Milk_d', trial 1, reset_seed "
                     f"{episode['reset_seed']}): execution_success is {stated} in the submission")
        for p in problems
    ), problems  # fmt: skip


def test_another_failure_reason_is_a_note_not_a_problem(reference: dict) -> None:
    # One committed episode that fails by a wide margin (a can's pour where a spoonful is due),
    # so the re-simulation fails its goal too on any machine, whatever its detail.
    (episode,) = [
        e for e in reference["episodes"]
        if (e["seed"], e["template"], e["trial"]) == (0, "Pour_Tea_d", 0)
    ]  # fmt: skip
    assert episode["failure_reason"].startswith("goal_not_met: ")
    one = {**copy.deepcopy(reference), "seeds": [0], "templates": ["Pour_Tea_d"]}
    one["episodes"] = [{**episode, "failure_reason": "timeout: elsewhere"}]
    verdict = check_submission(restate(one), resimulate=1)
    assert verdict.problems == [] and verdict.resimulated == 1
    (note,) = verdict.notes
    assert note.startswith("episodes[0] (seed 0, template 'Pour_Tea_d', trial 0, reset_seed 6): "
                           "failure_reason is 'timeout: elsewhere' in the submission, but "
                           "re-simulating it gives 'goal_not_met: ")  # fmt: skip


def test_a_sample_needs_reset_seeds(physics: dict) -> None:
    forged = copy.deepcopy(physics)
    for episode in forged["episodes"]:
        del episode["reset_seed"]
    assert validate_submission(forged, resimulate=1) == [
        "episodes: no episode has a reset_seed, so none can be re-simulated"
    ]


def test_validate_options(tmp_path: Path) -> None:
    path = ROOT / "results/submissions/skill_transfer__pattern.json"
    result = runner.invoke(app, ["validate", "--resimulate", "-1", str(path)])
    assert result.exit_code == 2 and "--resimulate" in result.output
    result = runner.invoke(app, ["validate", "--catalogue", str(tmp_path / "no.toml"), str(path)])
    assert result.exit_code == 2 and "is not a file" in result.output
