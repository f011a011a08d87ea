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


WRONG_TEA = (
    "pick(ur5.i, tea_a.o, from material_area_1.l); pour(ur5.i, tea_a.o, into cup.o); "
    "place(ur5.i, tea_a.o, on material_area_1.l)"
)


def test_run_exactly_the_given_steps():
    result = runner.invoke(
        sim_app, ["run", "--task", "Pour_Tea_a", "--steps", WRONG_TEA, "--format", "json"]
    )
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert report["sequence"] == [s.strip() for s in WRONG_TEA.split(";")]
    assert report["source"] == "given steps"
    assert not report["success"]
    assert "tea_a.o is not in the cup" in report["failure_reason"]
    assert report["decided_by"] == ["measured"]
    assert {c["name"]: c["kind"] for c in report["checks"]} == {
        "served": "measured",
        "tidy": "measured",
    }


def test_run_steps_from_a_file_one_a_line(tmp_path):
    path = tmp_path / "steps.txt"
    path.write_text("# a can's sequence on a tea bag\n" + WRONG_TEA.replace("; ", "\n") + "\n")
    result = runner.invoke(sim_app, ["run", "--task", "Pour_Tea_a", "--steps-file", str(path)])
    assert result.exit_code == 0, result.output
    assert "sequence from given steps" in result.output
    assert "served (measured) NOT met" in result.output
    assert "decided by measured" in result.output


def test_bad_steps_are_exit_code_2_before_anything_runs(tmp_path):
    cases = [
        ("pick(ur5.i, tea_a.o, from material_area_1.l", "does not parse"),
        ("pick(ur5.i, teapot.o, from material_area_1.l)", "'teapot.o' is not an entity"),
        ("fly(ur5.i, tea_a.o)", "unknown action 'fly'"),
        ("pick(ur5.i, tea_a.o, onto material_area_1.l)", "not 'onto'"),
    ]
    for steps, message in cases:
        result = runner.invoke(sim_app, ["run", "--task", "Pour_Tea_a", "--steps", steps])
        assert result.exit_code == 2, (steps, result.output)
        assert message in result.output, result.output
        assert "Traceback" not in result.output
    missing = runner.invoke(
        sim_app, ["run", "--task", "Pour_Tea_a", "--steps-file", str(tmp_path / "none.txt")]
    )
    assert missing.exit_code == 2 and "cannot read --steps-file" in missing.output
    both = runner.invoke(
        sim_app,
        ["run", "--task", "Pour_Tea_a", "--steps", WRONG_TEA, "--template", "Pour_Soda_a"],
    )
    assert both.exit_code == 2 and "at most one of" in both.output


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
