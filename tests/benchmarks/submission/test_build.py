from __future__ import annotations

import copy
import json
import re
import tomllib
from pathlib import Path

import jsonschema
import pytest
import typer
from typer.testing import CliRunner

from benchmarks.skill_transfer.symbolic import Choice, summarise
from benchmarks.submission import (
    export,
    load_schema,
    make_submission,
    submission_filename,
    validate_submission,
)
from benchmarks.submission.cli import validate_command

ROOT = Path(__file__).resolve().parents[3]
SHA = "0123456789abcdef0123456789abcdef01234567"
MACHINE = {"platform": "Linux", "python": "3.11.7", "processor": "x86_64", "cpus": 2}
TEMPLATES = ["Pour_Tea_e", "Stir_Milk_d", "Make_Coffee_c"]
#: For each test template, the one prior whose transfer is its ground truth, and a wrong one
#: (the validator judges every episode again, so the toy choices must be the real verdicts).
RIGHT = {"Pour_Tea_e": "Pour_Soda_a", "Stir_Milk_d": "Stir_Milk_a", "Make_Coffee_c": "Make_Tea_a"}
WRONG = {"Pour_Tea_e": "Pour_Tea_a", "Stir_Milk_d": "Stir_Tea_a", "Make_Coffee_c": "Make_Coffee_a"}
TYPES = {"Pour_Tea_e": "Pour_Drink", "Stir_Milk_d": "Stir_Drink", "Make_Coffee_c": "Make_Drink"}


def choice(template: str, correct: bool) -> str:
    return (RIGHT if correct else WRONG)[template]


def symbolic_report(seeds: int = 2) -> dict:
    """A skill-transfer report shaped like run_symbolic's, without running the agents."""
    choices = [
        Choice("toy", seed, t, TYPES[t], choice(t, (seed + i) % 2 == 0), (seed + i) % 2 == 0)
        for seed in range(seeds)
        for i, t in enumerate(TEMPLATES)
    ]
    return {
        "benchmark": "skill_transfer",
        "execution": "none",
        "tests": TEMPLATES,
        "agents": {"toy": summarise(choices, seeds)},
    }


def physics_report(trials: int = 3) -> dict:
    episodes = [
        {
            "seed": seed,
            "template": template,
            "trial": trial,
            "chosen": choice(template, i == 0),
            "sequence_correct": i == 0,
            "execution_success": (i + trial + seed) % 3 == 0,
            "failure_reason": None if (i + trial + seed) % 3 == 0 else "grasp: slipped",
        }
        for seed in range(2)
        for i, template in enumerate(TEMPLATES)
        for trial in range(trials)
    ]
    return {"benchmark": "skill_transfer", "execution": "physics", "tests": TEMPLATES,
            "agents": {"toy": {"episodes": episodes}}}  # fmt: skip


def submit(report: dict, agent: str = "toy") -> dict:
    return make_submission(report, agent, commit=SHA, command="skillkg bench", machine=MACHINE)


@pytest.fixture(scope="module")
def lp_report() -> dict:
    return json.loads((ROOT / "results/link_prediction/clean.json").read_text())


def test_schema_is_valid_and_packaged() -> None:
    jsonschema.Draft202012Validator.check_schema(load_schema())
    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "schemas/*.json" in pyproject["tool"]["setuptools"]["package-data"]["benchmarks"]


def test_committed_link_prediction_results_validate(lp_report: dict) -> None:
    for agent in lp_report["agents"]:
        submission = submit(lp_report, agent)
        assert validate_submission(submission) == [], agent
        assert submission["seeds"] == [0, 1, 2]
        assert submission["split"] == "clean"
        assert set(submission["metrics"]) == {"mrr", "hits_at_1", "hits_at_3", "hits_at_10",
                                              "mr", "raw"}  # fmt: skip


def test_skill_transfer_submissions_validate() -> None:
    symbolic = submit(symbolic_report())
    assert validate_submission(symbolic) == []
    assert symbolic["metrics"]["execution_accuracy"] is None
    assert symbolic["metrics"]["sequence_accuracy"]["per_seed"] == [2 / 3, 1 / 3]
    physics = submit(physics_report())
    assert validate_submission(physics) == []
    assert physics["metrics"]["sequence_accuracy"]["per_seed"] == [1 / 3, 1 / 3]
    assert len(physics["metrics"]["execution_accuracy"]["per_seed"]) == 2
    one_seed = submit(symbolic_report(seeds=1))
    assert one_seed["metrics"]["sequence_accuracy"]["std"] == 0.0
    assert validate_submission(one_seed) == []


@pytest.mark.parametrize(
    ("path", "message"),
    [
        (["commit"], r"^commit: required field is missing$"),
        (["seeds"], r"^seeds: required field is missing$"),
        (["metrics", "sequence_accuracy"], r"^metrics\.sequence_accuracy: required field"),
        (["metrics", "sequence_accuracy", "std"], r"^metrics\.sequence_accuracy\.std: required"),
        (["episodes", 0, "chosen"], r"^episodes\[0\]\.chosen: required field is missing$"),
        (["execution"], r"^execution: required field is missing$"),
    ],
)
def test_missing_fields_are_named(path: list, message: str) -> None:
    submission = submit(symbolic_report())
    parent = submission
    for key in path[:-1]:
        parent = parent[key]
    del parent[path[-1]]
    problems = validate_submission(submission)
    assert any(re.search(message, p) for p in problems), problems


def test_link_prediction_needs_its_split_and_metrics(lp_report: dict) -> None:
    submission = submit(lp_report, "transe")
    del submission["split"], submission["metrics"]["mrr"]
    assert validate_submission(submission) == [
        "metrics.mrr: required field is missing",
        "split: required field is missing",
    ]


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("seeds", ["0"], r"^seeds\[0\]: '0' is not of type 'integer'$"),
        ("seeds", [], r"^seeds: \[\] should be non-empty$"),
        ("commit", "HEAD", r"^commit: 'HEAD' does not match"),
        ("benchmark", "speed", r"^benchmark: 'speed' is not one of"),
        ("agent", 3, r"^agent: 3 is not of type 'string'$"),
        ("execution", "maybe", r"^execution: 'maybe' is not one of \['none', 'physics'\]$"),
        ("metric", {}, r"^submission: Additional properties are not allowed \('metric'"),
    ],
)
def test_wrong_types_are_named(field: str, value: object, message: str) -> None:
    submission = submit(symbolic_report())
    submission[field] = value
    problems = validate_submission(submission)
    assert any(re.search(message, p) for p in problems), problems


def test_wrong_metric_types_are_named(lp_report: dict) -> None:
    submission = submit(lp_report, "transe")
    submission["metrics"]["mrr"]["mean"] = "high"
    submission["metrics"]["mr"]["per_seed"][1] = 0.5
    assert validate_submission(submission) == [
        "metrics.mr.per_seed[1]: 0.5 is less than the minimum of 1",
        "metrics.mrr.mean: 'high' is not of type 'number'",
    ]
    assert validate_submission([1, 2]) == ["submission: expected a JSON object, got list"]


def test_link_prediction_figures_must_match_per_seed(lp_report: dict) -> None:
    submission = submit(lp_report, "transe")
    submission["metrics"]["mrr"]["mean"] += 0.01
    submission["metrics"]["hits_at_3"]["std"] = 0.0
    submission["metrics"]["raw"]["mr"]["per_seed"].pop()
    problems = validate_submission(submission)
    assert len(problems) == 3, problems
    assert problems[0].startswith("metrics.mrr.mean: stated ")
    assert problems[1].startswith("metrics.hits_at_3.std: stated 0.0 but the sample std")
    assert problems[2] == "metrics.raw.mr.per_seed: 2 values for 3 seeds [0, 1, 2]"


def test_accuracies_must_match_the_episodes() -> None:
    submission = submit(symbolic_report())
    submission["episodes"][0]["sequence_correct"] = False  # seed 0 drops to 1 of 3
    problems = validate_submission(submission)
    assert problems[0].startswith(
        "metrics.sequence_accuracy.per_seed[0]: stated 0.6666666666666666 but the episodes "
        "give 0.3333333333333333 (seed 0)"
    )
    submission = submit(symbolic_report())
    submission["metrics"]["sequence_accuracy"]["mean"] = 0.6
    assert validate_submission(submission) == [
        "metrics.sequence_accuracy.mean: stated 0.6 but the mean of per_seed is 0.5"
    ]
    submission["metrics"]["sequence_accuracy"]["mean"] = 0.5 + 1e-12  # within tolerance
    assert validate_submission(submission) == []


def test_execution_accuracy_must_match_the_trials() -> None:
    submission = submit(physics_report())
    episode = next(e for e in submission["episodes"] if e["execution_success"] is False)
    episode["execution_success"], episode["failure_reason"] = True, None
    problems = validate_submission(submission)
    assert len(problems) == 1
    assert problems[0].startswith(f"metrics.execution_accuracy.per_seed[{episode['seed']}]")
    submission = submit(physics_report())
    submission["metrics"]["execution_accuracy"] = None
    assert validate_submission(submission) == [
        "metrics.execution_accuracy: null, but execution is 'physics'"
    ]


def _drop_pour_tea_seed_1(s: dict) -> None:
    s["episodes"] = [e for e in s["episodes"] if (e["seed"], e["template"]) != (1, "Pour_Tea_e")]


def _reason_on_success(s: dict) -> None:
    next(e for e in s["episodes"] if e["execution_success"])["failure_reason"] = "x"


def test_episode_consistency() -> None:
    base = submit(physics_report())
    cases = {
        "seed": (lambda s: s["episodes"][0].update(seed=7), r"episodes\[0\]\.seed: 7 is not one"),
        "duplicate": (
            lambda s: s["episodes"].append(copy.deepcopy(s["episodes"][0])),
            r"duplicate record for seed 0, template 'Pour_Tea_e', trial 0",
        ),
        "trials": (
            lambda s: s["episodes"].pop(1),
            r"seed 0, template 'Pour_Tea_e' has trials \[0, 2\], but seed 0, template "
            r"'Make_Coffee_c' has \[0, 1, 2\]",
        ),
        "coverage": (
            _drop_pour_tea_seed_1,
            r"seed 1 covers other templates than templates \(missing \['Pour_Tea_e'\]",
        ),
        "reason": (_reason_on_success, r"failure_reason: set, but execution_success is true"),
        "no seed": (lambda s: s.update(seeds=[0, 1, 2]), r"episodes: no records for seed 2"),
    }
    for name, (change, message) in cases.items():
        submission = copy.deepcopy(base)
        change(submission)
        problems = validate_submission(submission)
        assert any(re.search(message, p) for p in problems), (name, problems)
    symbolic = submit(symbolic_report())
    symbolic["episodes"][0]["execution_success"] = True
    symbolic["metrics"]["execution_accuracy"] = {"mean": 1.0, "std": 0.0, "per_seed": [1, 1]}
    assert validate_submission(symbolic) == [
        "episodes[0].execution_success: must be null when execution is 'none'"
    ]


def test_trial_dependent_choices_and_physics_report_records() -> None:
    """Shaped like skill_transfer_physics: ``records``, accuracies over template x trial."""
    from benchmarks.common.stats import aggregate

    report = physics_report()
    records = report["agents"]["toy"].pop("episodes")
    for record in records:  # an RL-like agent: the choice depends on the trial
        record["sequence_correct"] = (record["trial"] + record["seed"]) % 2 == 0
        record["chosen"] = choice(record["template"], record["sequence_correct"])
        record["reset_seed"] = 1000 * record["trial"]
    per_seed = [[r for r in records if r["seed"] == s] for s in range(2)]
    report["agents"]["toy"] = {
        "sequence_accuracy": aggregate(
            [sum(r["sequence_correct"] for r in rows) / len(rows) for rows in per_seed]
        ),
        "execution_accuracy": aggregate(
            [sum(r["execution_success"] for r in rows) / len(rows) for rows in per_seed]
        ),
        "records": records,
    }
    submission = submit(report)
    assert validate_submission(submission) == []
    assert submission["episodes"][0]["reset_seed"] == 0
    assert submission["metrics"]["sequence_accuracy"]["per_seed"] == [2 / 3, 1 / 3]


def test_export_writes_one_file_per_agent(tmp_path: Path, lp_report: dict) -> None:
    paths = export(lp_report, tmp_path / "subs", commit=SHA, command="skillkg leaderboard")
    assert [p.name for p in paths] == [
        f"link_prediction__clean__{agent}.json" for agent in lp_report["agents"]
    ]
    for path in paths:
        assert validate_submission(json.loads(path.read_text())) == []
    paths = export(symbolic_report(), tmp_path / "subs", agents=["toy"], commit=SHA)
    assert [p.name for p in paths] == ["skill_transfer__toy.json"]
    name = submission_filename({"benchmark": "skill_transfer", "agent": "pkg.mod:Cls"})
    assert name == "skill_transfer__pkg.mod-Cls.json"


def test_export_refuses_an_inconsistent_report(tmp_path: Path) -> None:
    report = symbolic_report()
    report["agents"]["toy"]["sequence_accuracy"]["mean"] = 0.9
    with pytest.raises(ValueError, match=r"'toy' is invalid: metrics\.sequence_accuracy\.mean"):
        export(report, tmp_path / "out", commit=SHA)
    assert not (tmp_path / "out").exists()
    with pytest.raises(ValueError, match=r"no agent 'nope' in the report; it has: toy"):
        make_submission(report, "nope", commit=SHA)
    with pytest.raises(ValueError, match=r"report benchmark 'kb_query' is not one of"):
        make_submission({"benchmark": "kb_query"}, "toy", commit=SHA)


def test_make_submission_reads_the_git_commit() -> None:
    submission = make_submission(symbolic_report(), "toy")
    assert len(submission["commit"]) == 40
    assert isinstance(submission["dirty"], bool)
    assert validate_submission(submission) == []


@pytest.fixture
def cli() -> typer.Typer:
    app = typer.Typer()
    app.command()(validate_command)
    return app


def test_validate_command_exit_codes(cli: typer.Typer, tmp_path: Path) -> None:
    good = tmp_path / "good.json"
    good.write_text(json.dumps(submit(symbolic_report())))
    bad_submission = submit(symbolic_report())
    del bad_submission["commit"]
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(bad_submission))
    broken = tmp_path / "broken.json"
    broken.write_text("{not json")
    runner = CliRunner()
    result = runner.invoke(cli, [str(good)])
    assert result.exit_code == 0, result.output
    assert f"ok {good}" in result.output
    result = runner.invoke(cli, [str(good), str(bad), str(broken), str(tmp_path / "none.json")])
    assert result.exit_code == 1
    assert f"{bad}: commit: required field is missing" in result.output
    assert f"{broken}: not valid JSON" in result.output
    assert f"{tmp_path / 'none.json'}: file not found" in result.output
    assert "3 of 4 submission(s) invalid" in result.output
    result = runner.invoke(cli, [str(tmp_path)])  # a directory: its *.json files
    assert result.exit_code == 1
    assert f"ok {good}" in result.output
    empty = tmp_path / "empty"
    empty.mkdir()
    result = runner.invoke(cli, [str(empty)])
    assert result.exit_code == 1
    assert "no *.json submission files" in result.output
    assert runner.invoke(cli, []).exit_code == 2  # usage error: no paths
