"""The leaderboard: every benchmark of the project in one run (``skillkg leaderboard``).

A run writes ``LEADERBOARD.md``, ``leaderboard.json`` and ``leaderboard.csv`` and every
stage's files (:mod:`benchmarks.leaderboard.stages`) into one directory: by default a new run
directory under ``runs/`` (:mod:`benchmarks.common.runs`), or ``--out DIR``. Only a full run
asked to (``--update-results``, what ``make leaderboard`` does) writes the committed reference
results in ``results/``; a quick run, a ``--stages`` subset or an ``--out`` inside ``results/``
is refused there, so a smoke test can never overwrite the reference.

The submissions a run writes are validated as they are written (every episode re-judged, a
seeded sample of physics episodes simulated again); any problem is listed on the page and
the command exits with code 1.
"""

from __future__ import annotations

import csv
import os
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console
from rich.table import Table
from tqdm import tqdm

from benchmarks.common.backends import open_backend
from benchmarks.common.catalogue import CatalogueOption, load_or_exit
from benchmarks.common.cli import fail, names, started_backend
from benchmarks.common.machine import machine_info
from benchmarks.common.report import write_json
from benchmarks.common.runs import is_reference, new_run_dir, reference_results
from benchmarks.leaderboard.stages import STAGES, Options, StageResult, stage_skill_transfer

if TYPE_CHECKING:
    from kg.makedrink import Catalogue


def run_leaderboard(options: Options, console: Console | None = None) -> list[StageResult]:
    """Run every stage and write ``LEADERBOARD.md`` and ``leaderboard.json`` under ``out``.

    Stages run one after the other, with one exception: when both run, the RL stage runs
    inside the skill-transfer stage, after the episodes of every other agent are started on
    the backend, so that RL training (one process) and those physics episodes (the workers)
    share the cores; the RL agents' episodes follow. Timing stages (query speed, link
    prediction with its time budget, environment speed) never share the machine with another
    stage of the run.
    """
    if options.runner is None:
        with open_backend(options.backend, options.workers, options.address) as runner:
            return run_leaderboard(replace(options, runner=runner), console)
    console = console or Console()
    names = list(options.stages or STAGES)
    overlap = options.overlap and "rl" in names and "skill-transfer" in names
    options.out.mkdir(parents=True, exist_ok=True)
    begin = time.perf_counter()
    done: dict[str, StageResult] = {}

    def timed(name: str, stage: Callable[[], StageResult]) -> StageResult:
        started = time.perf_counter()
        result = stage()
        result.started = round(started - begin, 1)
        result.seconds = time.perf_counter() - started
        done[name] = result
        return result

    def train_rl() -> dict[str, str]:
        timed("rl", lambda: STAGES["rl"](options))
        return dict(options.rl_models)

    for name in tqdm(names, desc="leaderboard", unit="stage"):
        if overlap and name == "rl":
            continue  # runs inside the skill-transfer stage (train_rl)
        if overlap and name == "skill-transfer":
            timed(name, lambda: stage_skill_transfer(options, train_rl))
        else:
            timed(name, lambda name=name: STAGES[name](options))
    results = [done[name] for name in names]
    wall = time.perf_counter() - begin
    (options.out / "LEADERBOARD.md").write_text(render_markdown(results, options, wall))
    payload = {
        "quick": options.quick,
        "seconds": round(wall, 1),
        "stage_seconds": round(sum(r.seconds for r in results), 1),
        "workers": options.workers,
        "overlap": overlap,
        "backend": options.runner.describe(),
        "machine": machine_info(),
        "stages": [
            {
                "name": r.name,
                "status": r.status,
                "started": r.started,
                "seconds": r.seconds,
                "data": r.data,
                "problems": r.problems,
            }
            for r in results
        ],
    }
    write_json(payload, options.out / "leaderboard.json")
    with (options.out / "leaderboard.csv").open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["stage", "status", "summary", "started", "seconds"])
        writer.writerows(
            [r.name, r.status, r.summary, r.started, round(r.seconds, 1)] for r in results
        )
    console.print(summary_table(results))
    console.print(f"wrote {options.out / 'LEADERBOARD.md'} and {options.out / 'leaderboard.json'}")
    return results


def check_rl_priors(catalogue: Catalogue, stages: tuple[str, ...]) -> None:
    """Refuse a catalogue whose priors differ from the packaged ones when the RL stage runs.

    The RL stage trains on the packaged priors and the skill-transfer stage evaluates its
    models on the catalogue's tests: an action is an index into the priors, so they must agree.

    Raises:
        typer.BadParameter: Naming the difference and the fix (leave the RL stage out).
    """
    if stages and "rl" not in stages:
        return
    from kg.makedrink import load_catalogue

    ours = [t.key for t in catalogue.priors()]
    packaged = [t.key for t in load_catalogue().priors()]
    if ours != packaged:
        raise typer.BadParameter(
            f"the RL stage trains on the packaged priors ({', '.join(packaged)}) but "
            f"{catalogue.path} has {', '.join(ours)}; leave it out with --stages (every stage "
            "but rl)",
            param_hint="--catalogue",
        )


def render_markdown(results: list[StageResult], options: Options, wall: float) -> str:
    """The leaderboard page (``wall``: the run's wall time, s)."""
    lines = ["# SkillKG-Gym leaderboard", ""]
    if options.quick:
        lines += ["_Quick run (smaller workloads): figures are indicative._", ""]
    lines += ["| stage | status | summary | start (s) | time (s) |", "|---|---|---|---:|---:|"]
    lines += [
        f"| {r.name} | {r.status} | {r.summary} | {r.started:.0f} | {r.seconds:.1f} |"
        for r in results
    ]
    where = options.runner.describe() if options.runner else {"backend": options.backend}
    ran = {r.name for r in results}
    overlapped = options.overlap and {"RL baselines", "skill transfer (physics)"} <= ran
    lines += [
        "",
        f"Total: {wall / 60:.1f} min wall with {options.workers} worker(s) "
        f"(physics on {where['backend']})"
        + (
            "; the RL baselines train while the skill-transfer episodes of the other agents "
            "run, so their times overlap."
            if overlapped
            else "."
        ),
        "",
    ]
    lines += [r.markdown for r in results if r.markdown]
    return "\n".join(lines) + "\n"


def summary_table(results: list[StageResult]) -> Table:
    """The terminal summary."""
    table = Table(title="SkillKG-Gym leaderboard")
    for column in ("stage", "status", "summary", "time (s)"):
        table.add_column(column)
    for r in results:
        table.add_row(r.name, r.status, r.summary, f"{r.seconds:.1f}")
    return table


def resolve_out(
    out: Path | None,
    update_results: bool,
    quick: bool,
    stages: tuple[str, ...],
    create: bool = True,
) -> Path | None:
    """The directory a run writes: ``results/`` (full runs asked to), ``out``, or a new run.

    With ``create=False`` only the checks are made (no run directory is created; ``None``
    stands for the new run directory).

    Raises:
        typer.BadParameter: If a quick or partial run, or a run not asked to update the
            reference, would write into ``results/``, or ``--update-results`` is combined with
            ``--out``.
    """
    if update_results:
        if quick or stages:
            what = "--quick" if quick else "--stages"
            raise typer.BadParameter(
                f"only a full run updates the reference results; drop {what}, or drop "
                "--update-results to write a run directory under runs/",
                param_hint="--update-results",
            )
        if out is not None and not is_reference(out):
            raise typer.BadParameter(
                f"--update-results writes {reference_results()}; drop --out {out}",
                param_hint="--out",
            )
        return reference_results()
    if out is not None and is_reference(out):
        raise typer.BadParameter(
            f"{out} holds the committed reference results; a run writes them only with "
            "--update-results (a full run: make leaderboard); drop --out to write a run "
            "directory under runs/, or give another directory",
            param_hint="--out",
        )
    if out is not None or not create:
        return out
    return new_run_dir("leaderboard")


def leaderboard_command(
    out: Annotated[
        Path | None,
        typer.Option("--out", help="Directory for the results (default: a new one under runs/)."),
    ] = None,
    update_results: Annotated[
        bool,
        typer.Option("--update-results", help="Write the committed results/ (a full run only)."),
    ] = False,
    data: Annotated[
        Path | None, typer.Option("--data", help="SkillKG data root (default: $SKILLKG_DATA).")
    ] = None,
    quick: Annotated[bool, typer.Option("--quick", help="Small workloads (a smoke test).")] = False,
    workers: Annotated[
        int, typer.Option("--workers", min=1, help="Processes for training and physics.")
    ] = min(2, os.cpu_count() or 1),
    stages: Annotated[
        str | None,
        typer.Option("--stages", help=f"Only these stages (comma-separated: {', '.join(STAGES)})."),
    ] = None,
    resimulate: Annotated[
        int,
        typer.Option(min=0, help="Physics episodes per skill-transfer submission simulated again."),
    ] = 2,
    backend: Annotated[
        str,
        typer.Option("--backend", help="Where physics episodes run: pool (this machine) or ray."),
    ] = "pool",
    address: Annotated[
        str | None,
        typer.Option("--address", help="Ray cluster HOST:PORT (default: a local Ray)."),
    ] = None,
    overlap: Annotated[
        bool,
        typer.Option(
            "--overlap/--no-overlap",
            help="Train the RL baselines while the other agents' physics episodes run.",
        ),
    ] = True,
    catalogue: CatalogueOption = None,
) -> None:
    """Run the leaderboard on the embedded knowledge base; write LEADERBOARD.md and the rest.

    Exit code 1 when a submission it wrote does not validate (the problems are listed).
    """
    chosen = tuple(names(stages, "--stages", STAGES, "stage")) if stages is not None else ()
    resolve_out(out, update_results, quick, chosen, create=False)  # refuse before starting
    if catalogue is not None:
        if update_results:
            raise typer.BadParameter(
                "the committed reference results are of the packaged catalogue; drop "
                "--update-results to write a run directory under runs/",
                param_hint="--catalogue",
            )
        check_rl_priors(load_or_exit(catalogue), chosen)
    with started_backend(backend, workers, address) as runner:  # before anything is written
        target = resolve_out(out, update_results, quick, chosen)
        options = Options(
            out=target,
            data=data,
            quick=quick,
            workers=workers,
            stages=chosen,
            resimulate=resimulate,
            backend=backend,
            address=address,
            runner=runner,
            overlap=overlap,
            catalogue=catalogue,
        )
        results = run_leaderboard(options)
    problems = [problem for result in results for problem in result.problems]
    if problems:
        for problem in problems:
            typer.secho(f"invalid submission: {problem}", err=True, fg="red")
        raise fail(f"{len(problems)} problem(s) in the submissions written", code=1)
