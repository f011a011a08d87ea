"""The ``skillkg bench`` commands, one per benchmark.

Each benchmark module defines a plain ``command(...)`` function with typer options and this
module mounts it; the modules import their heavy dependencies (torch, MuJoCo, SB3) inside the
command, so ``skillkg --help`` stays fast. Unless given ``--out``, every command writes into a
new run directory under ``runs/`` (:mod:`benchmarks.common.runs`), never into ``results/``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from benchmarks import alignment, evaluator_speed, extraction, soak
from benchmarks.common.cli import names as _names
from benchmarks.common.cli import run_or_exit as _run
from benchmarks.common.runs import default_out
from benchmarks.rl import cli as rl_cli
from benchmarks.skill_transfer import cli as skill_transfer_cli
from benchmarks.skill_transfer import oracle_execution
from benchmarks.speed import env as env_speed
from benchmarks.speed import kb_query
from benchmarks.speed import physics as physics_speed

bench_app = typer.Typer(help="Run the benchmarks.", no_args_is_help=True)
bench_app.command("alignment")(alignment.command)
bench_app.command("env-speed")(env_speed.command)
bench_app.command("evaluator-speed")(evaluator_speed.command)
bench_app.command("kb-query")(kb_query.command)
bench_app.command("oracle")(oracle_execution.command)
bench_app.command("physics-speed")(physics_speed.command)
bench_app.command("rl")(rl_cli.command)
bench_app.command("skill-transfer")(skill_transfer_cli.command)
bench_app.command("extraction")(extraction.command)
bench_app.command("soak")(soak.command)


@bench_app.command("link-prediction")
def link_prediction(
    split: Annotated[
        str, typer.Option(help="paper, clean, or a split-layout directory.")
    ] = "paper",
    agents: Annotated[str, typer.Option(help="Comma-separated agent names.")] = (
        "transe,distmult,line-bfs,rgcn"
    ),
    seeds: Annotated[int, typer.Option(min=1, help="Seeds per agent.")] = 3,
    data: Annotated[Path | None, typer.Option(help="SkillKG data root.")] = None,
    make_drink: Annotated[
        bool, typer.Option("--make-drink", help="Use the make-drink KB's triples.")
    ] = False,
    out: Annotated[
        Path | None,
        typer.Option(help="JSON report (.md, .png beside); default: a new run under runs/."),
    ] = None,
) -> None:
    """Train each agent per seed, select on valid MRR, report filtered test metrics."""
    from benchmarks.link_prediction import markdown_table, run_benchmark, write_report

    names = _names(agents, "--agents")
    report = _run(run_benchmark, split, names, seeds, data, make_drink, progress=typer.echo)
    typer.echo(markdown_table(report))
    for path in write_report(report, default_out(out, "link-prediction", "link_prediction.json")):
        typer.echo(f"wrote {path}")
