from typer.testing import CliRunner

from benchmarks import evaluator_speed
from benchmarks.cli import app


def test_run_times_both_scorers_and_ranks_every_query():
    rows = evaluator_speed.run(repeats=1, threads=1)
    assert [row["label"] for row in rows] == [
        "precomputed scores (evaluator only)",
        "DistMult dim 200 (scoring included)",
    ]
    for row in rows:
        assert row["queries"] == 2 * 13148
        assert 0 < row["best_s"] <= row["median_s"]
        assert "mrr" in str(row["summary"]).lower()


def test_bench_command_prints_the_goal_line():
    result = CliRunner().invoke(app, ["bench", "evaluator-speed", "--repeats", "1"])
    assert result.exit_code == 0, result.output
    assert result.output.count("goal <= 0.5 s") == 2
