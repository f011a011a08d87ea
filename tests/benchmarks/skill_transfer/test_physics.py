"""The physical skill-transfer benchmark: episodes through gym.make, figures from the records."""

from __future__ import annotations

import json
import statistics
from pathlib import Path

import pytest

from benchmarks.skill_transfer.physics import (
    ORACLE,
    PhysicsConfig,
    goals,
    run_physics,
    summarise_agent,
    trial_seed,
)
from benchmarks.skill_transfer.report import markdown_table, write_report


@pytest.fixture(scope="module")
def report(physics_report: dict) -> dict:
    return physics_report


def test_every_agent_trial_is_a_physics_episode(report: dict) -> None:
    records = report["agents"]["pattern"]["records"]
    assert [r["trial"] for r in records] == [0, 1]
    assert [r["reset_seed"] for r in records] == [trial_seed(0, 0, 0), trial_seed(0, 0, 1)]
    for r in records:
        assert r["template"] == "Stir_Milk_d" and r["task_type"] == "Stir_Drink"
        assert r["sim_time_s"] > 1.0  # MuJoCo ran
    # 2 trials for the agent, 2 for the oracle, 2 scripted ground truths; an episode the agent
    # and the oracle share (same task, action and reset seed) is played once
    oracle = report["oracle"]["records"]
    shared = {(r["action"], r["reset_seed"]) for r in records + oracle}
    assert report["timing"]["episodes"] == 6
    assert report["timing"]["distinct_episodes"] == len(shared) + 2
    assert report["oracle"]["sequence_accuracy"]["mean"] == 1.0
    assert report["scripted_ground_truth"]["records"][0]["sim_time_s"] > 1.0


def test_accuracies_recompute_from_the_records(report: dict) -> None:
    for entry in [*report["agents"].values(), report["oracle"]]:
        records = entry["records"]
        assert entry["sequence_accuracy"]["mean"] == statistics.fmean(
            r["sequence_correct"] for r in records
        )
        assert entry["execution_accuracy"]["mean"] == statistics.fmean(
            r["execution_success"] for r in records
        )
        failures = sum(entry["failure_reasons"].values())
        assert failures == sum(not r["execution_success"] for r in records)


def test_report_files(report: dict, tmp_path: Path) -> None:
    paths = write_report(report, tmp_path / "physics.json")
    assert [p.suffix for p in paths] == [".json", ".md", ".csv", ".png"]
    assert json.loads(paths[0].read_text())["execution"] == "physics"
    table = markdown_table(report)
    assert "| pattern |" in table and "oracle bound" in table and "51.85" in table


def test_summary_over_seeds_is_the_mean_of_per_seed_rates() -> None:
    # seed 1's failure is a declared rule only (foaming over): measured-only, it succeeds
    records = [
        {"seed": s, "task_type": "Pour_Drink", "sequence_correct": c, "execution_success": e,
         "execution_success_measured": m, "decided_by": d,
         "failure_reason": None if e else "dropped: the cup fell"}
        for s, c, e, m, d in [
            (0, True, True, True, ["measured"]), (0, False, False, False, ["step"]),
            (1, True, False, True, ["rule"]), (1, True, True, True, ["measured", "rule"]),
        ]
    ]  # fmt: skip
    summary = summarise_agent(records, seeds=2)
    assert summary["sequence_accuracy"]["per_seed"] == [0.5, 1.0]
    assert summary["execution_accuracy"]["per_seed"] == [0.5, 0.5]
    assert summary["execution_accuracy"]["std"] == 0.0
    assert summary["execution_accuracy_measured"]["per_seed"] == [0.5, 1.0]
    assert summary["decided_by"] == {"measured": 1, "measured+rule": 1, "rule": 1, "step": 1}
    assert summary["failure_reasons"] == {"dropped": 2}


def test_unknown_task_is_refused() -> None:
    with pytest.raises(ValueError, match="unknown test template"):
        run_physics(PhysicsConfig(agents=("pattern",), seeds=1, trials=1, tasks=("Nope",)))


@pytest.mark.parametrize(
    ("agents", "message"),
    [((ORACLE,), "the benchmark's bound"), (("pattern", "pattern"), "named twice")],
)
def test_the_oracle_and_repeated_names_are_refused(agents: tuple, message: str) -> None:
    with pytest.raises(ValueError, match=message):  # before any episode is chosen or played
        run_physics(PhysicsConfig(agents=agents, seeds=1, trials=1, tasks=("Stir_Milk_d",)))


def test_goals_of_the_strongest_agent() -> None:
    def entry(sequence: float, execution: float) -> dict:
        return {"sequence_accuracy": {"mean": sequence}, "execution_accuracy": {"mean": execution}}

    met = goals({"handling": entry(1.0, 0.96)})
    assert met == {
        "strongest_sequence_26_of_27": True,
        "strongest_execution_95_percent_of_sequence": True,
    }
    unmet = goals({"handling": entry(25 / 27, 0.85 * 25 / 27)})
    assert not any(unmet.values())
