"""The ``skillkg bench rl`` command (the training and evaluation: :mod:`benchmarks.rl.baselines`).

Every option is checked before anything trains.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Annotated, Any

import typer

from benchmarks.common.cli import names, run_or_exit
from benchmarks.common.runs import default_out
from benchmarks.rl.config import ALGOS, EXECUTIONS, EXTRACTORS, VARIANTS, RLBaselineConfig


def command(
    algos: Annotated[str, typer.Option(help="Comma-separated: ppo,dqn.")] = "ppo,dqn",
    extractors: Annotated[str, typer.Option(help="Comma-separated: mlp,gnn.")] = "mlp,gnn",
    seeds: Annotated[int, typer.Option(min=1, help="Seeds per agent.")] = 3,
    timesteps: Annotated[
        int | None, typer.Option(min=1, help="Template-selection steps per run.")
    ] = None,
    primitive_timesteps: Annotated[
        int | None, typer.Option(min=1, help="Primitive steps per run.")
    ] = None,
    primitives: Annotated[
        str | None, typer.Option(help="Comma-separated: unmasked,masked; or none.")
    ] = None,
    eval_execution: Annotated[
        str, typer.Option(help="symbolic or physics (symbolic always).")
    ] = "symbolic",
    trials: Annotated[int | None, typer.Option(min=1, help="Trials over the test tasks.")] = None,
    out: Annotated[
        Path | None, typer.Option(help="Output folder; default: a new run directory under runs/.")
    ] = None,
    quick: Annotated[bool, typer.Option(help="1 seed, tiny budgets (smoke test).")] = False,
) -> None:
    """Train the RL baselines on the prior tasks and evaluate them on the test tasks."""
    config = RLBaselineConfig.quick() if quick else RLBaselineConfig()
    changes: dict[str, Any] = {
        "algos": tuple(names(algos, "--algos", ALGOS, "algorithm")),
        "extractors": tuple(names(extractors, "--extractors", EXTRACTORS, "extractor")),
    }
    names(eval_execution, "--eval-execution", EXECUTIONS, "execution")
    if timesteps is not None:
        changes["timesteps"] = timesteps
    if primitive_timesteps is not None:
        changes["primitive_timesteps"] = primitive_timesteps
    if primitives is not None:
        changes["primitive_variants"] = (
            ()
            if primitives.strip() == "none"
            else tuple(names(primitives, "--primitives", VARIANTS, "variant"))
        )
    if trials is not None:
        changes["eval_trials"] = trials
    from benchmarks.rl.baselines import run_rl_baselines
    from benchmarks.rl.report import markdown_table

    out = default_out(out, "rl")
    report = run_or_exit(
        run_rl_baselines,
        quick,
        1 if quick else seeds,
        out,
        eval_execution,
        replace(config, **changes),
    )
    typer.echo(markdown_table(report))
    typer.echo(f"wrote {out / 'rl_baselines.json'}, its .md and plots/ in {report['seconds']} s")


if __name__ == "__main__":
    typer.run(command)
