"""The ``skillkg sim run`` and ``skillkg demo`` commands."""

from __future__ import annotations

import json

import imageio.v2 as imageio
import typer
from typer.testing import CliRunner

from skillkg_env.sim.cli import demo_command, sim_app

runner = CliRunner()


def test_run_prints_the_outcome_as_json():
    result = runner.invoke(
        sim_app, ["run", "--task", "Pour_Tea_a", "--seed", "0", "--format", "json"]
    )
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert set(report) >= {
        "task",
        "template",
        "seed",
        "sequence",
        "success",
        "goal_satisfied",
        "failure_reason",
        "unmet_goal",
        "steps",
        "sim_time_s",
        "wall_time_s",
        "measures",
    }
    assert report["task"] == "Pour_Tea_a" and report["template"] is None
    assert report["success"] and report["goal_satisfied"]
    assert len(report["steps"]) == len(report["sequence"]) == 2
    assert set(report["steps"][0]) == {"index", "step", "success", "failure_reason", "sim_time_s"}
    assert report["sim_time_s"] > 0


def test_run_a_transferred_prior_as_a_table():
    result = runner.invoke(sim_app, ["run", "--task", "Pour_Tea_a", "--template", "Pour_Soda_a"])
    assert result.exit_code == 0, result.output
    assert "sequence from Pour_Soda_a" in result.output
    assert "goal satisfied: no" in result.output
    assert "tea_a.o is not in the cup" in result.output


def test_run_rejects_unknown_tasks_and_formats():
    result = runner.invoke(sim_app, ["run", "--task", "Pour_Nothing"])
    assert result.exit_code == 2
    assert "unknown template 'Pour_Nothing'" in result.output
    result = runner.invoke(sim_app, ["run", "--task", "Pour_Tea_a", "--format", "xml"])
    assert result.exit_code == 2


def test_demo_writes_a_video_and_its_last_frame(tmp_path):
    app = typer.Typer()
    app.command("demo")(demo_command)
    video = tmp_path / "demo.mp4"
    result = runner.invoke(
        app, ["--task", "Pour_Tea_a", "--seed", "0", "--video", str(video), "--fps", "2"]
    )
    assert result.exit_code == 0, result.output
    assert video.stat().st_size > 1000
    frame = imageio.imread(video.with_suffix(".png"))
    assert frame.shape == (480, 640, 3)
    assert "Pour_Tea_a seed 0: made" in result.output
