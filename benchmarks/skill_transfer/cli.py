"""The ``skillkg bench skill-transfer`` command: symbolic or physical skill transfer.

Every agent name is checked before any agent is fitted or trained: a registered name
(:data:`agents.registry.AGENTS`), an import path ``package.module:Class``, or, with physics
execution, an RL agent (``ppo``, ``dqn``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from benchmarks.common.catalogue import CatalogueOption, load_or_exit
from benchmarks.common.cli import check_backend_option, names, publish, run_or_exit, started_backend
from benchmarks.common.runs import default_out

#: The RL agents (trained on the priors; physics execution only).
RL_AGENTS: tuple[str, ...] = ("ppo", "dqn")
#: Execution modes: ``none`` judges the sequences only; ``physics`` also runs them in MuJoCo.
EXECUTIONS: tuple[str, ...] = ("none", "physics")


def check_agents(agents: list[str], physics: bool, option: str = "--agents") -> None:
    """Refuse an unknown agent name before any work.

    Raises:
        typer.BadParameter: Naming the agent and what is known (registered names, RL agents
            with physics, ``package.module:Class``).
    """
    from agents.registry import AGENTS, load_agent_class

    for name in agents:
        if name in RL_AGENTS:
            if not physics:
                raise typer.BadParameter(
                    f"{name!r} is an RL agent: it needs --execution physics", param_hint=option
                )
        elif ":" in name:
            try:
                load_agent_class(name)
            except ValueError as error:
                raise typer.BadParameter(str(error), param_hint=option) from None
        elif name not in AGENTS:
            known = [*sorted(AGENTS), *(RL_AGENTS if physics else ())]
            raise typer.BadParameter(
                f"unknown agent {name!r}; use {', '.join(known)}, or an agent class as "
                "'package.module:ClassName'",
                param_hint=option,
            )


def command(
    agents: Annotated[
        str,
        typer.Option(help="Comma-separated agent names (registry names, ppo, dqn, module:Class)."),
    ] = "pattern,distmult,transe,line-bfs,rgcn,handling",
    seeds: Annotated[int, typer.Option(min=1, help="Seeds per agent.")] = 3,
    execution: Annotated[str, typer.Option(help="none (sequences only) or physics.")] = "none",
    trials: Annotated[int, typer.Option(min=1, help="Physics trials per test template.")] = 5,
    workers: Annotated[
        int, typer.Option(min=1, help="Processes (or local Ray CPUs) for the physics episodes.")
    ] = 2,
    backend: Annotated[
        str, typer.Option(help="Where the physics episodes run: pool (this machine) or ray.")
    ] = "pool",
    address: Annotated[
        str | None,
        typer.Option(help="Ray cluster HOST:PORT (ray start --head); default: a local Ray."),
    ] = None,
    tasks: Annotated[
        str | None, typer.Option(help="Only these test templates (comma-separated; physics).")
    ] = None,
    rl_timesteps: Annotated[
        int, typer.Option(min=1, help="Training steps of the RL agents (physics).")
    ] = 3072,
    out: Annotated[
        Path | None,
        typer.Option(
            help="JSON report (.md, with physics .csv and .png, beside); default: a new run "
            "directory under runs/."
        ),
    ] = None,
    catalogue: CatalogueOption = None,
) -> None:
    """Choose a prior for every make-drink test template; judge the sequence (and execute it)."""
    if execution not in EXECUTIONS:
        raise typer.BadParameter(
            f"unknown execution {execution!r}; use none or physics", param_hint="--execution"
        )
    physics = execution == "physics"
    if physics:  # first: Ray's absence or an unreachable cluster is told within seconds
        check_backend_option(backend, address, workers)
    elif backend != "pool" or address is not None:
        raise typer.BadParameter("only with --execution physics", param_hint="--backend")
    chosen = names(agents, "--agents", what="agent")
    check_agents(chosen, physics)
    if tasks is not None and not physics:
        raise typer.BadParameter("only with --execution physics", param_hint="--tasks")
    loaded = load_or_exit(catalogue)  # before any agent is fitted or any file written
    if physics:
        _physics(
            chosen, seeds, trials, workers, tasks, rl_timesteps, out, backend, address, catalogue
        )
        return
    from agents.registry import make_agent
    from benchmarks.skill_transfer.symbolic import markdown_table, run_symbolic

    report = run_or_exit(
        run_symbolic,
        lambda name, seed: make_agent(name, seed=seed),
        chosen,
        seeds,
        catalogue=loaded,
        progress=typer.echo,
    )
    publish(report, default_out(out, "skill-transfer", "symbolic.json"), markdown_table(report))


def _physics(
    agents: list[str],
    seeds: int,
    trials: int,
    workers: int,
    tasks: str | None,
    rl_timesteps: int,
    out: Path | None,
    backend: str,
    address: str | None,
    catalogue: Path | None,
) -> None:
    from benchmarks.skill_transfer.physics import PhysicsConfig, run_physics
    from benchmarks.skill_transfer.report import markdown_table, write_report

    test_tasks = tuple(names(tasks, "--tasks", what="test template")) if tasks else None
    with started_backend(backend, workers, address) as runner:  # before the run directory
        out = default_out(out, "skill-transfer", "physics.json")
        config = PhysicsConfig(
            agents=tuple(agents),
            seeds=seeds,
            trials=trials,
            workers=workers,
            tasks=test_tasks,
            rl_timesteps=rl_timesteps,
            out_dir=out.parent / "rl",
            catalogue=None if catalogue is None else str(catalogue),
        )
        report = run_or_exit(run_physics, config, progress=typer.echo, backend=runner)
    typer.echo(markdown_table(report))
    for path in write_report(report, out):
        typer.echo(f"wrote {path}")


if __name__ == "__main__":
    typer.run(command)
