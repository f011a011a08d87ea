from __future__ import annotations

import json

import pytest

from benchmarks.rl.baselines import RLBaselineConfig, markdown_table, run_rl_baselines
from benchmarks.rl.common import execution_unavailable, over_executions, parse_executions


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("rl")
    return out, run_rl_baselines(quick=True, seeds=1, out=out, progress=lambda line: None)


def test_quick_mode_writes_report_and_plots(quick):
    out, report = quick
    assert json.loads((out / "rl_baselines.json").read_text())["benchmark"] == "rl_baselines"
    assert (out / "rl_baselines.md").read_text() == markdown_table(report)
    for path in report["plots"].values():
        assert path.endswith(".png") and (out / "plots").is_dir()
        with open(path, "rb") as handle:
            assert handle.read(8) == b"\x89PNG\r\n\x1a\n"
    assert set(report["template_selection"]) == {"ppo-mlp", "ppo-gnn", "dqn-mlp", "dqn-gnn"}
    assert set(report["primitives"]["agents"]) == {"ppo-mlp-masked"}
    json.dumps(report)  # serialisable as is


def test_quick_mode_counts_and_split(quick):
    _, report = quick
    assert len(report["train"]["tasks"]) == 9 and len(report["eval"]["tasks"]) == 27
    assert not set(report["train"]["tasks"]) & set(report["eval"]["tasks"])
    trials = report["eval"]["trials"]
    for agent in report["template_selection"].values():
        (run,) = agent["runs"]
        symbolic = run["test"]["symbolic"]
        assert symbolic["status"] == "done" and symbolic["n_episodes"] == 27 * trials
        assert set(symbolic["choices"]) == set(report["eval"]["tasks"])
        assert agent["summary"]["symbolic"]["n_episodes_per_seed"] == 27 * trials
        assert 0.0 <= agent["summary"]["symbolic"]["sequence_accuracy"]["mean"] <= 1.0
        with open(run["curve_path"]) as handle:
            assert handle.readline().strip() == "timestep,episode,reward,length,success"
    for agent in report["primitives"]["agents"].values():
        assert agent["runs"][0]["test"]["symbolic"]["n_episodes"] == 27 * trials
    random = report["reference"]["random"]
    assert abs(random["sequence_accuracy"] - 1 / 9) < 1e-9  # one right prior per test task


def test_physics_is_evaluated_or_skipped_with_a_reason():
    config = RLBaselineConfig(eval_executions=parse_executions("physics"))
    assert config.eval_executions == ("symbolic", "physics")
    results = over_executions(config, lambda execution: {"execution": execution})
    assert results["symbolic"] == {"status": "done", "execution": "symbolic"}
    reason = execution_unavailable("physics")
    if reason is None:
        assert results["physics"]["status"] == "done"
    else:
        assert results["physics"] == {"status": "skipped", "reason": reason}
        assert "physics" in reason


def test_a_failing_backend_is_reported_not_raised():
    def evaluate(execution):
        raise RuntimeError("no robot")

    results = over_executions(RLBaselineConfig(), evaluate)
    assert results["symbolic"] == {"status": "skipped", "reason": "RuntimeError: no robot"}


def test_unknown_execution_is_named():
    with pytest.raises(ValueError, match="unknown execution"):
        parse_executions("mujoco")
