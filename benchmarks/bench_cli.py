"""The ``skillkg bench`` commands: the benchmark modules' ``command``, and skill transfer."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from benchmarks import alignment, evaluator_speed, link_prediction, link_prediction_budget
from benchmarks.common.cli import names as _names
from benchmarks.common.cli import run_or_exit as _run

bench_app = typer.Typer(help="Run the benchmarks.")
bench_app.command("evaluator-speed")(evaluator_speed.command)
bench_app.command("alignment")(alignment.command)
bench_app.command("link-prediction")(link_prediction.command)
bench_app.command("link-prediction-budget")(link_prediction_budget.command)


@bench_app.command("skill-transfer")
def skill_transfer(
    agents: Annotated[
        str,
        typer.Option(help="Comma-separated agent names (registry names, ppo, dqn, module:Class)."),
    ] = "pattern,distmult,transe,line-bfs,rgcn",
    seeds: Annotated[int, typer.Option(min=1, help="Seeds per agent.")] = 3,
    execution: Annotated[str, typer.Option(help="none (sequences only) or physics.")] = "none",
    trials: Annotated[int, typer.Option(min=1, help="Physics trials per test template.")] = 5,
    workers: Annotated[int, typer.Option(min=1, help="Processes for the physics episodes.")] = 2,
    tasks: Annotated[
        str | None, typer.Option(help="Only these test templates (comma-separated; physics).")
    ] = None,
    rl_timesteps: Annotated[
        int, typer.Option(min=1, help="Training steps of the RL agents (physics).")
    ] = 3072,
    out: Annotated[
        Path | None,
        typer.Option(help="JSON report (.md, and with physics .csv and .png, beside)."),
    ] = None,
) -> None:
    """Choose a prior for every make-drink test template; judge the sequence (and execute it)."""
    from agents.registry import make_agent

    names = _names(agents, "--agents")
    if execution not in ("none", "physics"):
        raise typer.BadParameter(
            f"unknown execution {execution!r}; use none or physics", param_hint="--execution"
        )
    if execution == "physics":
        _skill_transfer_physics(names, seeds, trials, workers, tasks, rl_timesteps, out)
        return
    from benchmarks.skill_transfer import markdown_table, run_symbolic

    out = out or Path("results/skill_transfer/symbolic.json")
    report = _run(
        run_symbolic,
        lambda name, seed: make_agent(name, seed=seed),
        names,
        seeds,
        progress=typer.echo,
    )
    table = markdown_table(report)
    typer.echo(table)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=2) + "\n")
    out.with_suffix(".md").write_text(table)
    typer.echo(f"wrote {out} and {out.with_suffix('.md')}")


def _skill_transfer_physics(
    names: list[str],
    seeds: int,
    trials: int,
    workers: int,
    tasks: str | None,
    rl_timesteps: int,
    out: Path | None,
) -> None:
    from benchmarks.skill_transfer_physics import PhysicsConfig, run_physics
    from benchmarks.skill_transfer_report import markdown_table, write_report

    out = out or Path("results/skill_transfer/physics.json")
    config = PhysicsConfig(
        agents=tuple(names),
        seeds=seeds,
        trials=trials,
        workers=workers,
        tasks=tuple(t.strip() for t in tasks.split(",") if t.strip()) if tasks else None,
        rl_timesteps=rl_timesteps,
        out_dir=out.parent / "rl",
    )
    report = _run(run_physics, config, progress=typer.echo)
    typer.echo(markdown_table(report))
    for path in write_report(report, out):
        typer.echo(f"wrote {path}")
