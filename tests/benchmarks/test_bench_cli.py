"""``skillkg bench``: every benchmark a command; bad options exit 2 naming the problem."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

import agents.registry
from benchmarks.bench_cli import bench_app
from benchmarks.cli import app

runner = CliRunner()

COMMANDS = (
    "alignment", "env-speed", "evaluator-speed", "extraction", "kb-query", "link-prediction",
    "link-prediction-budget", "oracle",
    "physics-speed", "rl", "skill-transfer", "soak",
)  # fmt: skip


def _text(output: str) -> str:
    """The output with rich's box drawing removed and the wrapping undone."""
    return " ".join(re.sub(r"[│╭╮╰╯─]", " ", output).split())


def test_every_benchmark_is_a_command() -> None:
    assert sorted(c.name for c in bench_app.registered_commands) == sorted(COMMANDS)


@pytest.mark.parametrize("command", COMMANDS)
def test_help(command: str) -> None:
    result = runner.invoke(app, ["bench", command, "--help"])
    assert result.exit_code == 0, result.output
    assert f"bench {command} [OPTIONS]" in _text(result.output)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["alignment", "--seeds", "0"], "Invalid value for '--seeds'"),
        (["env-speed", "--episodes", "0"], "Invalid value for '--episodes'"),
        (["evaluator-speed", "--repeats", "0"], "Invalid value for '--repeats'"),
        (["kb-query", "--backends", "memory,bogus"], "unknown backend 'bogus'"),
        (["link-prediction", "--seeds", "0"], "Invalid value for '--seeds'"),
        (["oracle", "--trials", "0"], "Invalid value for '--trials'"),
        (["oracle", "--workers", "0"], "Invalid value for '--workers'"),
        (["physics-speed", "--seed", "abc"], "Invalid value for '--seed'"),
        (["rl", "--algos", "ppo,a2c"], "unknown algorithm 'a2c'; use ppo, dqn"),
        (["rl", "--extractors", "cnn"], "unknown extractor 'cnn'; use mlp, gnn"),
        (["rl", "--primitives", "half"], "unknown variant 'half'; use unmasked, masked"),
        (["rl", "--eval-execution", "mujoco"], "unknown execution 'mujoco'"),
        (["rl", "--timesteps", "0"], "Invalid value for '--timesteps'"),
        (["skill-transfer", "--agents", "transe,nosuchagent"], "unknown agent 'nosuchagent'"),
        (["skill-transfer", "--agents", "ppo"], "'ppo' is an RL agent: it needs --execution"),
        (["skill-transfer", "--agents", "nomodule.x:Agent"], "cannot import module 'nomodule.x'"),
        (["skill-transfer", "--agents", "pattern,pattern"], "agent pattern named twice"),
        (["skill-transfer", "--execution", "mujoco"], "unknown execution 'mujoco'"),
        (["skill-transfer", "--tasks", "Pour_Tea_e"], "only with --execution physics"),
        (["skill-transfer", "--execution", "physics", "--agents", "pattern", "--tasks", "Nope"],
         "unknown test template(s) ['Nope']"),
        (["skill-transfer", "--seeds", "0"], "Invalid value for '--seeds'"),
    ],
)  # fmt: skip
def test_bad_options_exit_2_with_the_problem(
    args: list[str], message: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    def no_agent(*args: object, **kwargs: object) -> None:
        raise AssertionError("an agent was made before the options were checked")

    monkeypatch.setattr(agents.registry, "make_agent", no_agent)
    result = runner.invoke(app, ["bench", *args])
    assert result.exit_code == 2, result.output
    assert message in _text(result.output)
    assert "Traceback" not in result.output


def test_default_out_is_a_new_run_directory(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("SKILLKG_RUNS", str(tmp_path / "runs"))
    for _ in range(2):  # two runs in the same second get two directories
        result = runner.invoke(app, ["bench", "env-speed", "--episodes", "2", "--no-physics"])
        assert result.exit_code == 0, result.output
    runs = sorted((tmp_path / "runs").iterdir())
    assert len(runs) == 2
    assert all(re.fullmatch(r"\d{8}-\d{6}-env-speed(-2)?", run.name) for run in runs), runs
    for run in runs:
        report = json.loads((run / "env_speed.json").read_text())
        assert report["benchmark"] == "env_speed"
        assert (run / "env_speed.md").exists()
