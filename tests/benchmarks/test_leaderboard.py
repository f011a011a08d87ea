from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from benchmarks.cli import app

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
    assert "| environment speed (symbolic) | done |" in page
    assert "Make_Coffee_a" in page and "100.00%" in page
    stages = {s["name"]: s for s in json.loads((out / "leaderboard.json").read_text())["stages"]}
    assert stages["make-drink knowledge"]["data"]["templates"] == 36
    assert stages["make-drink knowledge"]["data"]["oracle_sequence_accuracy"] == 1.0
    assert stages["SkillKG statistics"]["data"]["split"]["test_in_train"] == 304


def test_leaderboard_without_skillkg_skips_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("SKILLKG_DATA", raising=False)
    monkeypatch.setenv("SKILLKG_CACHE", str(tmp_path / "cache"))
    out = tmp_path / "results"
    result = runner.invoke(app, ["leaderboard", "--quick", "--out", str(out)])
    assert result.exit_code == 0, result.output
    page = (out / "LEADERBOARD.md").read_text()
    assert "| SkillKG statistics | skipped | SkillKG data not found" in page
    assert "KB query speed (make-drink) | done" in page
