from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from benchmarks.cli import app
from benchmarks.speed import env as env_speed

runner = CliRunner()


def test_every_registered_id_is_timed(tmp_path: Path) -> None:
    out = tmp_path / "env_speed.json"
    args = ["bench", "env-speed", "--episodes", "20", "--no-physics", "--out", str(out)]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    report = json.loads(out.read_text())
    assert set(report["symbolic"]) == set(env_speed.registered_ids())
    assert {"SkillKG/AllTasks-v0", "SkillKG/MakeDrinkPrimitives-v0"} <= set(report["symbolic"])
    for env_id, row in report["symbolic"].items():
        assert row["episodes"] == (1 if "Primitives" in env_id else 20)  # primitives: /20
        assert row["steps"] >= row["episodes"]
        assert row["episodes_per_s"] == row["episodes"] / row["seconds"]
    assert report["physics"] == "skipped (--no-physics)"
    assert "| SkillKG/AllTasks-v0 | symbolic |" in out.with_suffix(".md").read_text()
    assert f"wrote {out}" in result.output


def test_a_physics_episode_is_timed_through_gym_make() -> None:
    row = env_speed.time_physics_episode("SkillKG/Stir-v0")
    assert row["task"] == "Stir_Coffee_e"
    assert row["execution_success"] is True, row["failure_reason"]
    assert row["sim_time_s"] > 1.0 and row["wall_time_s"] > 0
