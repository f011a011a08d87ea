"""RL baselines: SB3 PPO / DQN with MLP and GNN extractors on the SkillKG environments.

Template selection (``SkillKG/AllTasks-v0``): train on ``split="train"`` (the 9 prior tasks,
symbolic execution, the env's default reward: execution success), then evaluate the
deterministic policy on ``split="test"`` (the 27 unseen tasks, each once per trial via
``reset(options={"task": ...})``): sequence accuracy (the transferred sequence equals the
ground truth) and execution accuracy (symbolic; with ``--eval-execution physics`` also in
MuJoCo, or reported as skipped with the reason when that backend cannot run). Mean ± std over
seeds.

Primitives (``SkillKG/MakeDrinkPrimitives-v0``): PPO without and with action masking, trained
on the 9 prior tasks and evaluated on the 27 test tasks (:mod:`benchmarks.rl.primitives`).
Training curves are plotted by :mod:`benchmarks.rl.plots`.

Run ``skillkg bench rl --algos ppo,dqn --extractors mlp,gnn --seeds 3 --timesteps 3072``
(or ``python -m benchmarks.rl.baselines``; ``--quick``: 1 seed, tiny budgets, a smoke test).
The Markdown tables are in :mod:`benchmarks.rl.report`.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import gymnasium as gym

import skillkg_env  # noqa: F401 - registers the ids
from agents.rl import DQNConfig, ExtractorConfig, PPOConfig, model_predictor, train_dqn, train_ppo
from benchmarks.common.report import write_report
from benchmarks.common.stats import aggregate
from benchmarks.rl import PRIMITIVE_ENV, TEMPLATE_ENV
from benchmarks.rl.common import evaluate_on, over_executions
from benchmarks.rl.config import RLBaselineConfig, parse_executions
from benchmarks.rl.plots import plot_curves
from benchmarks.rl.primitives import run_primitive_stage
from benchmarks.rl.report import markdown_table
from benchmarks.skill_transfer.symbolic import PAPER_TABLE3
from kg.makedrink import load_catalogue, oracle_bound


def template_env_fn(split: str, execution: str = "symbolic") -> Callable[[], gym.Env]:
    """Factory of the template-selection env."""
    return lambda: gym.make(TEMPLATE_ENV, split=split, execution=execution)


def random_reference(execution: str = "symbolic") -> dict[str, float]:
    """Expected test accuracies of a uniformly random choice among the priors."""
    env = template_env_fn("test", execution)()
    sequence, success = [], []
    for task in env.unwrapped.task_names:
        for action in range(int(env.action_space.n)):
            env.reset(seed=0, options={"task": task})
            *_, info = env.step(action)
            sequence.append(info["sequence_correct"])
            success.append(info["execution_success"])
    env.close()
    return {
        "sequence_accuracy": statistics.fmean(sequence),
        "execution_accuracy": statistics.fmean(success),
    }


def _algo_config(algo: str, extractor: str, config: RLBaselineConfig) -> PPOConfig | DQNConfig:
    ex = ExtractorConfig(kind=extractor)
    if algo == "ppo":
        return PPOConfig(total_timesteps=config.timesteps, extractor=ex)
    if algo == "dqn":
        return DQNConfig(
            total_timesteps=config.timesteps, extractor=ex, learning_starts=config.learning_starts
        )
    raise ValueError(f"unknown algo {algo!r}; use ppo or dqn")


def _template_run(
    algo: str, algo_config: PPOConfig | DQNConfig, seed: int, config: RLBaselineConfig, out: Path
) -> tuple[dict[str, Any], list]:
    """Train one seed on the priors; evaluate it on the priors and on the test tasks."""
    train = train_ppo if algo == "ppo" else train_dqn
    result = train(template_env_fn("train"), algo_config, seed, out / "runs")  # type: ignore[arg-type]
    predict = model_predictor(result.model)
    on_train = evaluate_on(predict, template_env_fn("train"), 1, seed)

    def on_test(execution: str) -> dict[str, Any]:
        env_fn = template_env_fn("test", execution)
        return evaluate_on(predict, env_fn, config.eval_trials, 1000 * (seed + 1))

    run = result.as_dict()
    run.pop("curve")
    run["episodes"] = len(result.curve)
    run["train_split"] = {
        "sequence_accuracy": on_train["sequence_accuracy"],
        "execution_accuracy": on_train["success_rate"],
        "choices": on_train["choices"],
    }
    run["test"] = over_executions(config, on_test)
    return run, result.curve


def _template_summary(runs: list[dict[str, Any]], config: RLBaselineConfig) -> dict[str, Any]:
    """Mean ± std over the seeds' runs, per execution backend."""
    summary: dict[str, Any] = {
        "train_sequence_accuracy": aggregate([r["train_split"]["sequence_accuracy"] for r in runs]),
        "train_seconds": aggregate([r["train_seconds"] for r in runs]),
    }
    for execution in config.eval_executions:
        done = [r["test"][execution] for r in runs if r["test"][execution]["status"] == "done"]
        if not done:
            summary[execution] = runs[0]["test"][execution]
            continue
        summary[execution] = {
            "status": "done",
            "sequence_accuracy": aggregate([d["sequence_accuracy"] for d in done]),
            "execution_accuracy": aggregate([d["success_rate"] for d in done]),
            "n_episodes_per_seed": done[0]["n_episodes"],
        }
    return summary


def run_template_stage(
    config: RLBaselineConfig, out: Path, progress: Callable[[str], None]
) -> tuple[dict[str, Any], dict[str, list]]:
    """Train every algo x extractor x seed on the priors; evaluate on the test tasks.

    Returns:
        ``(agents, curves)``: per agent (e.g. ``ppo-gnn``) its config, runs and summary; per
        agent one training curve per seed.
    """
    agents: dict[str, Any] = {}
    curves: dict[str, list] = {}
    for algo in config.algos:
        for extractor in config.extractors:
            algo_config = _algo_config(algo, extractor, config)
            runs = []
            for seed in range(config.seeds):
                progress(f"[rl] {algo}-{extractor} seed {seed}: {config.timesteps} steps")
                run, curve = _template_run(algo, algo_config, seed, config, out)
                runs.append(run)
                curves.setdefault(run["agent"], []).append(curve)
            agents[runs[0]["agent"]] = {
                "algo": algo,
                "extractor": extractor,
                "config": asdict(algo_config),
                "runs": runs,
                "summary": _template_summary(runs, config),
            }
    return agents, curves


def run_rl_baselines(
    quick: bool,
    seeds: int,
    out: Path,
    eval_execution: str = "symbolic",
    config: RLBaselineConfig | None = None,
    progress: Callable[[str], None] = print,
) -> dict[str, Any]:
    """Train and evaluate every RL baseline; write the report, its table and the plots.

    Args:
        quick: Tiny budgets (:meth:`RLBaselineConfig.quick`) for smoke tests.
        seeds: Seeds per agent (overrides the config's).
        out: Output folder (``runs/``, ``plots/``, ``rl_baselines.json``, ``rl_baselines.md``).
        eval_execution: ``"symbolic"`` or ``"physics"`` (symbolic is always evaluated; physics
            is reported as skipped, with the reason, when its backend is unavailable).
        config: Everything else (default: :class:`RLBaselineConfig` or its quick form).
        progress: Receives one line per run.

    Returns:
        The JSON-serialisable report (also written to ``out / "rl_baselines.json"``).
    """
    base = config or (RLBaselineConfig.quick() if quick else RLBaselineConfig())
    config = replace(base, seeds=seeds, eval_executions=parse_executions(eval_execution))
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    begin = time.perf_counter()
    train_env, test_env = template_env_fn("train")(), template_env_fn("test")()
    train_tasks, test_tasks = train_env.unwrapped.task_names, test_env.unwrapped.task_names
    candidates = train_env.unwrapped.candidate_names
    train_env.close()
    test_env.close()
    if set(train_tasks) & set(test_tasks):
        raise RuntimeError(f"test tasks leak into training: {set(train_tasks) & set(test_tasks)}")
    oracle = oracle_bound(load_catalogue())
    template, template_curves = run_template_stage(config, out, progress)
    primitives, primitive_curves = run_primitive_stage(config, out, progress)
    plots = {
        "template_selection": str(
            plot_curves(template_curves, out / "plots" / "template_selection.png",
                        f"{TEMPLATE_ENV}, split=train (9 priors)")
        ),
        "primitives": str(
            plot_curves(primitive_curves, out / "plots" / "primitives.png",
                        f"{PRIMITIVE_ENV}, split=train (9 priors)")
        ),
    }  # fmt: skip
    report: dict[str, Any] = {
        "benchmark": "rl_baselines",
        "quick": quick,
        "config": asdict(config),
        "train": {"env": TEMPLATE_ENV, "split": "train", "execution": "symbolic",
                  "tasks": list(train_tasks), "reward": "env default (execution_success)"},
        "eval": {"split": "test", "tasks": list(test_tasks), "trials": config.eval_trials,
                 "policy": "deterministic", "executions": list(config.eval_executions)},
        "candidates": list(candidates),
        "reference": {
            "random": random_reference(),
            "category_baseline_sequence_accuracy": oracle.category_baseline,
            "oracle_sequence_accuracy": oracle.bound,
            "paper_table3": {k: list(v) for k, v in PAPER_TABLE3.items()},
        },
        "template_selection": template,
        "primitives": primitives,
        "plots": plots,
    }  # fmt: skip
    report["seconds"] = round(time.perf_counter() - begin, 2)
    write_report(report, out / "rl_baselines.json", markdown=markdown_table(report))
    return report
