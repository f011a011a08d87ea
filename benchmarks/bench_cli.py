"""The ``skillkg bench`` commands: link prediction and skill transfer."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from kg.errors import KGError

bench_app = typer.Typer(help="Run the benchmarks: link prediction and skill transfer.")


def _agents(text: str) -> list[str]:
    names = [name.strip() for name in text.split(",") if name.strip()]
    if not names:
        raise typer.BadParameter("name at least one agent", param_hint="--agents")
    return names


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
    out: Annotated[Path, typer.Option(help="JSON report (a .md table and .png plot beside).")] = (
        Path("results/link_prediction.json")
    ),
) -> None:
    """Train each agent per seed, select on valid MRR, report filtered test metrics."""
    from benchmarks.link_prediction import markdown_table, run_benchmark, write_report

    names = _agents(agents)
    try:
        report = run_benchmark(split, names, seeds, data, make_drink, progress=typer.echo)
    except (KGError, ValueError) as error:
        typer.secho(f"error: {error}", err=True, fg=typer.colors.RED)
        raise typer.Exit(code=2) from error
    typer.echo(markdown_table(report))
    for path in write_report(report, out):
        typer.echo(f"wrote {path}")


@bench_app.command("skill-transfer")
def skill_transfer(
    agents: Annotated[str, typer.Option(help="Comma-separated agent names.")] = (
        "pattern,distmult,transe,line-bfs,rgcn"
    ),
    seeds: Annotated[int, typer.Option(min=1, help="Seeds per agent.")] = 3,
    execution: Annotated[str, typer.Option(help="none (sequences only) or physics.")] = "none",
    out: Annotated[Path, typer.Option(help="JSON report (a .md table beside).")] = Path(
        "results/skill_transfer_symbolic.json"
    ),
) -> None:
    """Choose a prior for every make-drink test template and judge the transferred sequence."""
    from agents.registry import make_agent
    from benchmarks.skill_transfer import markdown_table, run_symbolic

    if execution != "none":
        typer.secho(
            f"error: --execution {execution!r} is not available yet: physical execution comes "
            "with the simulation and environment issues; use --execution none",
            err=True,
            fg=typer.colors.RED,
        )
        raise typer.Exit(code=2)
    try:
        report = run_symbolic(
            lambda name, seed: make_agent(name, seed=seed),
            _agents(agents),
            seeds,
            progress=typer.echo,
        )
    except (KGError, ValueError) as error:
        typer.secho(f"error: {error}", err=True, fg=typer.colors.RED)
        raise typer.Exit(code=2) from error
    table = markdown_table(report)
    typer.echo(table)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=2) + "\n")
    out.with_suffix(".md").write_text(table)
    typer.echo(f"wrote {out} and {out.with_suffix('.md')}")
