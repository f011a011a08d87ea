"""The simulation's speed figures, on a small real workload (one task, one IK world)."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from benchmarks.cli import app
from benchmarks.speed import physics

runner = CliRunner()


def test_quick_run_measures_every_figure(tmp_path: Path) -> None:
    out = tmp_path / "physics_speed.json"
    result = runner.invoke(app, ["bench", "physics-speed", "--quick", "--out", str(out)])
    assert result.exit_code == 0, result.output
    report = json.loads(out.read_text())
    assert report["workload"] == {"tasks": {"Make_Drink": "Make_Coffee_a"}, "ik_seeds": [0],
                                  "steps": 500}  # fmt: skip
    (make,) = report["executions"].values()
    assert make["task"] == "Make_Coffee_a"
    assert make["success"] is True, make["failure_reason"]  # the ground truth makes the drink
    assert make["sim_time_s"] > 1.0 and make["cpu_time_s"] > 0
    assert make["steps_per_s_in_execution"] > 0
    stepping = report["stepping"]
    assert stepping["raw_asleep_steps_per_s"] > 0 and stepping["raw_awake_steps_per_s"] > 0
    planning = report["ik_and_planning"]
    assert planning["ik_ms"]["n"] >= 3  # one grasp of each object of the world
    assert 0 < planning["ik_solved_rate"] <= 1 and planning["planning_ms"]["n"] >= 1
    met = report["goals_met"]
    assert met["make_drink_cpu"] == (make["cpu_time_s"] <= physics.GOAL_MAKE_S)
    assert met["planning_median"] == (planning["planning_ms"]["median"] <= physics.GOAL_PLAN_MS)
    table = out.with_suffix(".md").read_text()
    assert "| Make_Drink | Make_Coffee_a | True |" in table
    assert "mj_step, world at rest (asleep)" in table


def test_goals_of_an_unmeasured_task_type_say_so() -> None:
    report = {
        "stepping": {"raw_asleep_steps_per_s": 1, "raw_awake_steps_per_s": 1},
        "ik_and_planning": {
            "ik_ms": {"median": 1, "p90": 2}, "ik_solved_rate": 1.0,
            "planning_ms": {"median": 1, "p90": 2}, "planning_solved_rate": 1.0,
        },
        "executions": {},
        "goals_met": {"raw_steps_per_s_at_rest": False, "planning_median": True,
                      "steps_per_s_in_execution": False, "make_drink_cpu": None,
                      "make_drink_wall": None},
    }  # fmt: skip
    assert "CPU not measured, wall not measured" in physics.format_report(report)
