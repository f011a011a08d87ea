"""RL baselines: SB3 PPO / DQN with MLP and GNN extractors on the SkillKG environments.

Template selection (``SkillKG/AllTasks-v0``): train on ``split="train"`` (the 9 prior tasks,
symbolic execution, the env's default reward: execution success), then evaluate the
deterministic policy on ``split="test"`` (the 27 unseen tasks, each once per trial via
``reset(options={"task": ...})``): sequence accuracy (the transferred sequence equals the
ground truth) and execution accuracy (symbolic; physics with ``--eval-execution physics`` once
that backend exists, otherwise reported as skipped with the reason). Mean ± std over seeds.

Primitives (``SkillKG/MakeDrinkPrimitives-v0``): PPO without and with action masking, trained
on the 9 prior tasks and evaluated on the 27 test tasks (:mod:`benchmarks.rl.primitives`).
Training curves are plotted by :mod:`benchmarks.rl.plots`.

Run ``python -m benchmarks.rl.baselines --algos ppo,dqn --extractors mlp,gnn --seeds 3
--timesteps 3072 --out results/rl/`` (``--quick``: 1 seed, tiny budgets, for CI).
"""

from __future__ import annotations

import json
import statistics
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Annotated, Any

import gymnasium as gym
import typer

import skillkg_env  # noqa: F401 - registers the ids
from agents.rl import DQNConfig, ExtractorConfig, PPOConfig, model_predictor, train_dqn, train_ppo
from benchmarks.rl.common import aggregate, evaluate_on, over_executions, parse_executions
from benchmarks.rl.plots import plot_curves
from benchmarks.rl.primitives import PRIMITIVE_ENV, run_primitive_stage
from benchmarks.skill_transfer.symbolic import PAPER_TABLE3
from kg.makedrink import load_catalogue, oracle_bound

TEMPLATE_ENV = "SkillKG/AllTasks-v0"


@dataclass(frozen=True)
class RLBaselineConfig:
    """What the driver trains and evaluates.

    Attributes:
        algos: ``ppo`` and/or ``dqn`` (template selection).
        extractors: ``mlp`` and/or ``gnn``.
        seeds: Seeds per agent (0 .. seeds-1).
        timesteps: Training steps per template-selection run.
        learning_starts: DQN steps before learning.
        primitive_variants: ``unmasked`` and/or ``masked`` PPO on the primitive env.
        primitive_timesteps: Training steps per primitive run.
        eval_trials: Trials over the 27 test tasks (the paper: 5).
        eval_executions: Execution backends of the evaluation (symbolic always first).
    """

    algos: tuple[str, ...] = ("ppo", "dqn")
    extractors: tuple[str, ...] = ("mlp", "gnn")
    seeds: int = 3
    timesteps: int = 3072
    learning_starts: int = 256
    primitive_variants: tuple[str, ...] = ("unmasked", "masked")
    primitive_timesteps: int = 12_000
    eval_trials: int = 5
    eval_executions: tuple[str, ...] = ("symbolic",)

    @classmethod
    def quick(cls) -> RLBaselineConfig:
        """One seed and tiny budgets (a smoke test: the figures mean little)."""
        return cls(
            seeds=1,
            timesteps=512,
            learning_starts=128,
            primitive_variants=("masked",),
            primitive_timesteps=1024,
            eval_trials=1,
        )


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
    (out / "rl_baselines.json").write_text(json.dumps(report, indent=2, default=str) + "\n")
    (out / "rl_baselines.md").write_text(markdown_table(report))
    return report


def _pct(entry: dict[str, Any] | None) -> str:
    if not entry:
        return "—"
    return f"{100 * entry['mean']:.2f} ± {100 * entry['std']:.2f}"


def _row(cells: list[str]) -> str:
    return "| " + " | ".join(cells) + " |"


def _template_rows(report: dict[str, Any], physics: bool) -> list[str]:
    header = ["agent", "test sequence acc.", "test execution acc. (symbolic)"]
    header += ["test execution acc. (physics)"] if physics else []
    header += ["train-split sequence acc.", "train time (s)"]
    lines = [_row(header), _row(["---"] + ["---:"] * (len(header) - 1))]
    for name, agent in report["template_selection"].items():
        s = agent["summary"]
        sym = s["symbolic"]
        cells = [name, _pct(sym.get("sequence_accuracy")), _pct(sym.get("execution_accuracy"))]
        if physics:
            phys = s["physics"]
            done = phys["status"] == "done"
            cells.append(_pct(phys["execution_accuracy"]) if done else "skipped")
        cells += [_pct(s["train_sequence_accuracy"]), f"{s['train_seconds']['mean']:.1f}"]
        lines.append(_row(cells))
    rnd = report["reference"]["random"]
    cells = ["random choice (expected)", f"{100 * rnd['sequence_accuracy']:.2f}"]
    cells += [f"{100 * rnd['execution_accuracy']:.2f}"] + ["—"] * (len(header) - 3)
    return [*lines, _row(cells)]


def _primitive_rows(report: dict[str, Any]) -> list[str]:
    header = [
        "agent",
        "test success (deterministic)",
        "test success (stochastic)",
        "train-split success",
        "invalid-action rate (test)",
        "steps per episode (test)",
        "train time (s)",
    ]
    lines = [_row(header), _row(["---"] + ["---:"] * (len(header) - 1))]
    for name, agent in report["primitives"]["agents"].items():
        s = agent["summary"]
        test = s["test"]
        cells = [name, _pct(test["success_rate"]), _pct(s["test_stochastic"]["success_rate"])]
        cells += [_pct(s["train_split"]["success_rate"]), _pct(test["invalid_rate"])]
        cells += [f"{test['mean_length']['mean']:.1f}", f"{s['train_seconds']['mean']:.1f}"]
        lines.append(_row(cells))
    for name, r in report["primitives"]["reference"].items():
        cells = [f"{name} policy", f"{100 * r['success_rate']:.2f}", "—", "—"]
        cells += [f"{100 * r['invalid_rate']:.2f}", f"{r['mean_length']:.1f}", "—"]
        lines.append(_row(cells))
    return lines


def markdown_table(report: dict[str, Any]) -> str:
    """The report as Markdown: template selection, then primitives, then notes."""
    ref = report["reference"]
    trials, seeds = report["eval"]["trials"], report["config"]["seeds"]
    physics = "physics" in report["eval"]["executions"]
    paper = ", ".join(f"{k} {v[0]:.2f} / {v[1]:.2f}" for k, v in ref["paper_table3"].items())
    lines = [
        "## RL baselines",
        "",
        f"Template selection ({TEMPLATE_ENV}): trained on the 9 prior tasks (symbolic), "
        f"evaluated on the 27 test tasks x {trials} trial(s), deterministic policy; mean ± std "
        f"over {seeds} seed(s), {report['config']['timesteps']} training steps per run.",
        "",
        *_template_rows(report, physics),
        "",
        f"Choosing by category: {100 * ref['category_baseline_sequence_accuracy']:.2f}% "
        f"sequence accuracy; the paper's Table 3 (knowledge-graph agents, sequence / "
        f"execution %): {paper}.",
    ]
    skipped = [
        a["summary"]["physics"]
        for a in report["template_selection"].values()
        if a["summary"].get("physics", {}).get("status") == "skipped"
    ]
    if skipped:
        lines += ["", f"Physics evaluation skipped: {skipped[0]['reason']}"]
    lines += [
        "",
        f"Primitives ({PRIMITIVE_ENV}): PPO on the symbolic state keys, trained on the 9 "
        f"priors, tested on the 27 test tasks x {trials} trial(s).",
        "",
        *_primitive_rows(report),
        "",
        f"Curves: {', '.join(report['plots'].values())}.",
        "",
    ]
    return "\n".join(lines)


def main(
    algos: Annotated[str, typer.Option(help="Comma-separated: ppo,dqn.")] = "ppo,dqn",
    extractors: Annotated[str, typer.Option(help="Comma-separated: mlp,gnn.")] = "mlp,gnn",
    seeds: Annotated[int, typer.Option(help="Seeds per agent.")] = 3,
    timesteps: Annotated[int | None, typer.Option(help="Template-selection steps per run.")] = None,
    primitive_timesteps: Annotated[
        int | None, typer.Option(help="Primitive steps per run.")
    ] = None,
    primitives: Annotated[
        str | None, typer.Option(help="Comma-separated: unmasked,masked; 'none'.")
    ] = None,
    eval_execution: Annotated[
        str, typer.Option(help="symbolic or physics (symbolic always).")
    ] = "symbolic",
    trials: Annotated[int | None, typer.Option(help="Trials over the test tasks.")] = None,
    out: Annotated[Path, typer.Option(help="Output folder.")] = Path("results/rl"),
    quick: Annotated[bool, typer.Option(help="1 seed, tiny budgets (smoke test).")] = False,
) -> None:
    """Train the RL baselines on the prior tasks and evaluate them on the test tasks."""
    config = RLBaselineConfig.quick() if quick else RLBaselineConfig()
    changes: dict[str, Any] = {
        "algos": tuple(a.strip() for a in algos.split(",") if a.strip()),
        "extractors": tuple(e.strip() for e in extractors.split(",") if e.strip()),
    }
    if timesteps is not None:
        changes["timesteps"] = timesteps
    if primitive_timesteps is not None:
        changes["primitive_timesteps"] = primitive_timesteps
    if primitives is not None:
        changes["primitive_variants"] = tuple(
            p.strip() for p in primitives.split(",") if p.strip() and p.strip() != "none"
        )
    if trials is not None:
        changes["eval_trials"] = trials
    report = run_rl_baselines(
        quick, 1 if quick else seeds, out, eval_execution, replace(config, **changes)
    )
    print(markdown_table(report))
    print(
        f"wrote {out / 'rl_baselines.json'} and {out / 'rl_baselines.md'} in {report['seconds']} s"
    )


app = typer.Typer(pretty_exceptions_enable=False, add_completion=False)
app.command()(main)

if __name__ == "__main__":
    app()
