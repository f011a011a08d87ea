"""The leaderboard's knowledge-update stages write their reports and summarise them."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from benchmarks.leaderboard import update_stages
from benchmarks.leaderboard.stages import STAGES, Options


def test_extraction_stage_writes_its_report(tmp_path: Path) -> None:
    result = STAGES["extraction"](Options(out=tmp_path, data=None, quick=True))
    assert result.status == "done"
    report = json.loads((tmp_path / "extraction" / "leaderboard.json").read_text())
    assert report["make_drink"]["rules"]["exact"] == 36
    assert (tmp_path / "extraction" / "leaderboard.md").is_file()
    assert "physics" not in report  # --quick leaves physics out
    assert "make-drink 36/36 exact" in result.summary
    assert f"pairs F1 {report['pairs']['f1']:.3f}" in result.summary
    assert result.markdown.startswith("## Knowledge update: how-to text")


def test_extraction_stage_says_when_the_corpus_is_missing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(update_stages, "WIKIHOW_FG", (tmp_path / "nowhere",))
    result = STAGES["extraction"](Options(out=tmp_path, data=None, quick=True))
    assert result.status == "done" and "wikiHow-FG not found" in result.summary
    assert "pairs" not in json.loads((tmp_path / "extraction" / "leaderboard.json").read_text())


def test_alignment_line_names_goals_met_or_not() -> None:
    goals = {
        "synthetic_hits_at_1_margin": {"line-bfs": {"mean": 0.171}, "combined": {"mean": -0.05}},
        "gold_f1": {"goal": 0.8, "best_method": "combined", "f1": {"mean": 0.4}, "met": False},
    }
    line = update_stages._alignment_line(goals)
    assert "line-bfs +17.1 pts" in line and "combined -5.0 pts" in line
    assert "gold F1 0.400 (combined; goal 0.8 not met)" in line
