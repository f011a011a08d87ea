"""The soak benchmark: short real runs in spawned processes, and the goal judgement."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from benchmarks.bench_cli import bench_app
from benchmarks.soak import SoakRun, judge, summarise


def test_summary_of_samples() -> None:
    samples = [(10, 1.0, 100.0), (20, 2.0, 101.0), (30, 3.0, 102.0), (40, 4.0, 103.0)]
    run = summarise("symbolic", 40, 10, 90.0, samples)
    assert (run.warmup, run.rss_warm_mb, run.rss_end_mb, run.growth_mb) == (10, 100.0, 103.0, 3.0)
    assert run.episodes_per_s == 10.0 and run.slope_mb_per_1000 == 100.0


def _run(name: str, speed: float, growth: float) -> SoakRun:
    return SoakRun(name, 100, 10, 1.0, speed, 40.0, 50.0, 50.0 + growth, growth, 0.0)


def test_goals_are_judged_per_run() -> None:
    goals = judge(
        [
            _run("symbolic", 1000.0, 1.0),
            _run("log-memory", 850.0, 30.0),
            _run("log-file", 500.0, 6.0),
            _run("physics", 1.0, 19.0),
            _run("symbolic", 800.0, 0.5),
        ]
    )
    assert goals["symbolic: RSS growth after warm-up <= 5 MB"]["met"] is True
    assert goals["log-file: RSS growth after warm-up <= 5 MB"] == {"value_mb": 6.0, "met": False}
    assert goals["physics: RSS growth after warm-up <= 20 MB"]["met"] is True
    assert goals["log-memory: episodes/s >= 80% of symbolic"] == {"ratio": 0.944, "met": True}
    assert goals["log-file: episodes/s >= 80% of symbolic"]["met"] is False
    held = goals["log-memory: memory held per logged episode (data, not judged)"]
    assert held == {"value_kb": round(1024 * 30.0 / 90, 2)}


def test_a_short_soak_through_the_cli(tmp_path: Path) -> None:
    out = tmp_path / "soak.json"
    args = ["soak", "--runs", "symbolic,log-file", "--episodes", "30", "--samples", "3"]
    result = CliRunner().invoke(bench_app, [*args, "--out", str(out)])
    assert result.exit_code == 0, result.output
    report = json.loads(out.read_text())
    assert [r["name"] for r in report["runs"]] == ["symbolic", "log-file", "symbolic"]
    logged = report["runs"][1]
    assert logged["logged"] == 30 and logged["episodes"] == 30 and logged["samples"][-1][0] == 30
    assert "log-file: episodes/s >= 80% of symbolic" in report["goals"]
    assert out.with_suffix(".md").is_file()
    bad = CliRunner().invoke(bench_app, ["soak", "--runs", "symbolic,bogus", "--out", str(out)])
    assert bad.exit_code == 2 and "unknown run 'bogus'" in bad.output
