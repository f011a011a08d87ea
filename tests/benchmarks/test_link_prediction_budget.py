from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from benchmarks.cli import app
from benchmarks.link_prediction_budget import run_selection, select_epochs, select_line_samples

pytestmark = pytest.mark.usefixtures("one_thread")

ROOT = Path(__file__).resolve().parents[2]


def test_epoch_budget_rule() -> None:
    assert select_epochs([40, 100, 65], margin=1.25, step=50, cap=1000) == 150  # 125 -> 150
    assert select_epochs([40], margin=1.25, step=50, cap=1000) == 50
    assert select_epochs([200], margin=1.0, step=50, cap=1000) == 200
    assert select_epochs([900], margin=1.25, step=50, cap=1000) == 1000  # never above the cap
    with pytest.raises(ValueError, match="no selection runs"):
        select_epochs([], 1.25, 50, 1000)
    with pytest.raises(ValueError, match="margin must be >= 1"):
        select_epochs([10], 0.5, 50, 1000)


def test_pretraining_budget_rule_prefers_the_cheaper_within_tolerance() -> None:
    assert select_line_samples({250: 0.60, 500: 0.681, 1000: 0.682, 2000: 0.679}, 0.002) == 500
    assert select_line_samples({250: 0.60, 500: 0.67, 1000: 0.682}, 0.002) == 1000
    assert select_line_samples({250: 0.70, 500: 0.60}, 0.0) == 250
    with pytest.raises(ValueError, match="no LINE-BFS pretraining budgets"):
        select_line_samples({}, 0.002)


def test_selection_reads_validation_only_and_selects_per_agent(tmp_path: Path) -> None:
    out = tmp_path / "budget.json"
    args = ["bench", "link-prediction-budget", "--splits", "make-drink", "--agents",
            "distmult,line-bfs", "--seeds", "1", "--max-epochs", "20", "--line-samples",
            "20000,40000", "--out", str(out)]  # fmt: skip
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    report = json.loads(out.read_text())
    assert out.with_suffix(".md").is_file()
    assert set(report["splits"]["make-drink"]) == {"train", "valid"}  # no test triples
    assert len(report["runs"]) == 3  # distmult once, line-bfs per pretraining budget
    for agent, entry in report["selected"].items():
        runs = [r for r in report["runs"] if r["agent"] == agent]
        assert entry["latest_best_epoch"] == max(r["best_epoch"] for r in runs)
        assert entry["epochs"] == select_epochs([entry["latest_best_epoch"]], 1.25, 50, 20)
        assert all(r["curve"][-1][0] == r["epochs_run"] <= 20 for r in runs)
    means = report["selected"]["line-bfs"]["mean_valid_mrr_by_line_samples"]
    assert report["selected"]["line-bfs"]["line_samples"] == select_line_samples(
        {int(k): v for k, v in means.items()}, 0.002
    )


def test_bad_input_exits_2() -> None:
    result = CliRunner().invoke(app, ["bench", "link-prediction-budget", "--line-samples", "x"])
    assert result.exit_code == 2 and "--line-samples takes whole numbers" in result.output
    with pytest.raises(ValueError, match="unknown link-prediction agent 'conve'"):
        run_selection(("make-drink",), ("conve",), progress=lambda _: None)


def test_the_defaults_are_the_committed_selection() -> None:
    """The agents' budgets are what the committed selection report selects, recomputed here."""
    from agents.kge import CONFIGS

    report = json.loads((ROOT / "results/link_prediction/budget.json").read_text())
    assert set(report["splits"]) == {"make-drink", "paper"} and report["seeds"] == 3
    for agent, entry in report["selected"].items():
        runs = [r for r in report["runs"] if r["agent"] == agent]
        assert all(set(r) >= {"best_epoch", "best_valid_mrr", "curve"} for r in runs)
        if agent == "line-bfs":
            means = {}
            for samples in {r["line_samples"] for r in runs}:
                mrrs = [r["best_valid_mrr"] for r in runs if r["line_samples"] == samples]
                means[samples] = sum(mrrs) / len(mrrs)
            assert entry["line_samples"] == select_line_samples(means, 0.002)
            assert CONFIGS[agent]().line.samples == entry["line_samples"]
            runs = [r for r in runs if r["line_samples"] == entry["line_samples"]]
        assert len(runs) == 6 and all(r["stopped"] == "patience" for r in runs)
        best = [r["best_epoch"] for r in runs]
        assert entry["epochs"] == select_epochs(best, 1.25, 50, report["max_epochs"])
        assert CONFIGS[agent]().epochs == entry["epochs"], agent
