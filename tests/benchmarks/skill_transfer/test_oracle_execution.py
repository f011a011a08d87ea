"""The scripted oracle: a template's ground truth executed in physics, one trial."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from benchmarks.cli import app

runner = CliRunner()


def test_one_template_one_trial(tmp_path: Path) -> None:
    out = tmp_path / "oracle.json"
    args = ["--templates", "Stir_Milk_a", "--trials", "1", "--seed", "3", "--out", str(out)]
    result = runner.invoke(app, ["bench", "oracle", *args])
    assert result.exit_code == 0, result.output
    report = json.loads(out.read_text())
    (row,) = report["rows"]
    assert (row["template"], row["seed"]) == ("Stir_Milk_a", 3)
    assert row["success"] is True, row["failure_reason"]  # the ground truth stirs the milk
    assert row["sim_time_s"] > 1.0 and row["failure_kind"] is None
    assert report["per_template"]["Stir_Milk_a"] == {
        "task_type": "Stir_Drink", "trials": 1, "successes": 1, "success_rate": 1.0,
        "failures": {},
    }  # fmt: skip
    assert report["overall_success"] == 1.0 and report["goal_met"] is True
    assert report["per_task_type"] == {"Stir_Drink": 1.0}
    assert "| Stir_Milk_a | Stir_Drink | 1/1 | - |" in out.with_suffix(".md").read_text()


def test_an_unknown_template_is_refused_before_any_simulation() -> None:
    result = runner.invoke(app, ["bench", "oracle", "--templates", "Stir_Milk_a,Nope"])
    assert result.exit_code == 2
    assert "unknown template(s) Nope" in result.output
