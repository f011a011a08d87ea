from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from benchmarks.cli import app
from benchmarks.submission import validate_file

runner = CliRunner()


def test_help_lists_commands() -> None:
    result = runner.invoke(app, ["--help"])
    assert result.exit_code == 0
    for command in ("kb", "data", "leaderboard"):
        assert command in result.output


def test_quick_leaderboard(skillkg_root: Path, tmp_path: Path) -> None:
    out = tmp_path / "results"
    result = runner.invoke(
        app, ["leaderboard", "--quick", "--out", str(out), "--data", str(skillkg_root)]
    )
    assert result.exit_code == 0, result.output
    page = (out / "LEADERBOARD.md").read_text()
    assert "| make-drink knowledge | done |" in page
    assert "| SkillKG statistics | done |" in page
    assert "| link prediction | done |" in page
    assert "| environment speed | done |" in page
    assert "| skill transfer (physics) | done |" in page
    assert "| RL baselines | done |" in page
    assert "Make_Coffee_a" in page and "100.00%" in page
    stages = {s["name"]: s for s in json.loads((out / "leaderboard.json").read_text())["stages"]}
    assert stages["make-drink knowledge"]["data"]["templates"] == 36
    assert stages["make-drink knowledge"]["data"]["oracle_sequence_accuracy"] == 1.0
    assert stages["SkillKG statistics"]["data"]["split"]["test_in_train"] == 304
    physics = json.loads((out / "skill_transfer" / "physics.json").read_text())
    assert set(physics["agents"]) == {"pattern", "transe", "ppo"}
    for name, entry in physics["agents"].items():  # figures recomputed from the episodes
        records = entry["records"]
        assert len(records) == 3  # the quick run: 3 test templates, 1 trial, 1 seed
        assert all(r["sim_time_s"] > 0 for r in records)  # each one ran in MuJoCo
        accuracy = sum(r["execution_success"] for r in records) / len(records)
        assert entry["execution_accuracy"]["mean"] == pytest.approx(accuracy), name
        assert stages["skill transfer (physics)"]["data"][name]["execution_accuracy"][
            "mean"
        ] == pytest.approx(accuracy)
    submissions = sorted((out / "submissions").glob("*.json"))
    assert len(submissions) >= 3
    for path in submissions:
        assert validate_file(path) == [], path
    validated = runner.invoke(app, ["validate", str(out / "submissions")])
    assert validated.exit_code == 0, validated.output
    for suffix in (".md", ".csv", ".png"):
        assert (out / "skill_transfer" / "physics").with_suffix(suffix).exists()
    assert (out / "leaderboard.csv").exists()


def test_leaderboard_without_skillkg_skips_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("SKILLKG_DATA", raising=False)
    monkeypatch.setenv("SKILLKG_CACHE", str(tmp_path / "cache"))
    out = tmp_path / "results"
    stages = "make-drink,skillkg,kb-query"
    result = runner.invoke(app, ["leaderboard", "--quick", "--out", str(out), "--stages", stages])
    assert result.exit_code == 0, result.output
    page = (out / "LEADERBOARD.md").read_text()
    assert "| SkillKG statistics | skipped | SkillKG data not found" in page
    assert "KB query speed (make-drink) | done" in page


def test_unknown_stage_is_refused(tmp_path: Path) -> None:
    result = runner.invoke(app, ["leaderboard", "--out", str(tmp_path), "--stages", "nope"])
    assert result.exit_code == 2
    assert "unknown stage" in result.output and "skill-transfer" in result.output
