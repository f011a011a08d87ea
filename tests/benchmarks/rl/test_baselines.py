from __future__ import annotations

import json
import statistics

import gymnasium as gym
import pytest

from benchmarks.rl import common
from benchmarks.rl.baselines import run_rl_baselines
from benchmarks.rl.common import execution_unavailable, over_executions
from benchmarks.rl.config import RLBaselineConfig, parse_executions
from benchmarks.rl.report import markdown_table
from skillkg_env.execution import ExecutionUnavailableError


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
    env = gym.make("SkillKG/AllTasks-v0", split="test")
    names = env.unwrapped.candidate_names
    correct = {
        task: {names[a] for a in env.unwrapped.correct_actions(task)}
        for task in report["eval"]["tasks"]
    }
    env.close()
    assert len(report["train"]["tasks"]) == 9 and len(report["eval"]["tasks"]) == 27
    assert not set(report["train"]["tasks"]) & set(report["eval"]["tasks"])
    trials = report["eval"]["trials"]
    for agent in report["template_selection"].values():
        (run,) = agent["runs"]
        symbolic = run["test"]["symbolic"]
        assert symbolic["status"] == "done" and symbolic["n_episodes"] == 27 * trials
        assert set(symbolic["choices"]) == set(report["eval"]["tasks"])
        assert agent["summary"]["symbolic"]["n_episodes_per_seed"] == 27 * trials
        # the accuracy is the fraction of test tasks whose chosen prior transfers right
        right = [symbolic["choices"][task] in correct[task] for task in report["eval"]["tasks"]]
        accuracy = agent["summary"]["symbolic"]["sequence_accuracy"]
        assert accuracy["per_seed"] == [symbolic["sequence_accuracy"]]
        assert accuracy["mean"] == pytest.approx(statistics.fmean(right)), agent["algo"]
        with open(run["curve_path"]) as handle:
            assert handle.readline().strip() == "timestep,episode,reward,length,success"
    for agent in report["primitives"]["agents"].values():
        assert agent["runs"][0]["test"]["symbolic"]["n_episodes"] == 27 * trials
    random = report["reference"]["random"]
    assert abs(random["sequence_accuracy"] - 1 / 9) < 1e-9  # one right prior per test task


def test_physics_is_evaluated_when_mujoco_is_there():
    config = RLBaselineConfig(eval_executions=parse_executions("physics"))
    assert config.eval_executions == ("symbolic", "physics")
    assert execution_unavailable("physics") is None  # MuJoCo ships with the package
    results = over_executions(config, lambda execution: {"execution": execution})
    assert results == {
        "symbolic": {"status": "done", "execution": "symbolic"},
        "physics": {"status": "done", "execution": "physics"},
    }


def test_a_missing_physics_backend_is_skipped_with_its_reason(monkeypatch):
    def resolve(name):
        if name == "physics":
            raise ExecutionUnavailableError("physics execution needs mujoco (not installed)")

    monkeypatch.setattr(common, "resolve_factory", resolve)
    config = RLBaselineConfig(eval_executions=("symbolic", "physics"))
    results = over_executions(config, lambda execution: {"execution": execution})
    assert results["symbolic"] == {"status": "done", "execution": "symbolic"}
    assert results["physics"] == {
        "status": "skipped",
        "reason": "physics execution needs mujoco (not installed)",
    }


def test_a_failing_backend_is_reported_not_raised():
    def evaluate(execution):
        raise RuntimeError("no robot")

    results = over_executions(RLBaselineConfig(), evaluate)
    assert results["symbolic"] == {"status": "skipped", "reason": "RuntimeError: no robot"}


def test_unknown_execution_is_named():
    with pytest.raises(ValueError, match="unknown execution"):
        parse_executions("mujoco")
