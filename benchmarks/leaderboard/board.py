"""The leaderboard: every benchmark of the project in one run, written to ``results/``.

Stages run in order; a stage whose part is not built yet, or whose optional input (the SkillKG
data) is missing, is reported as skipped with the reason, never as a failure.

Stages: knowledge-base statistics (make-drink, and SkillKG when its data is found), the
make-drink catalogue report (templates, priors, tests, oracle bound), the knowledge-base
query benchmark (embedded, RDF, and Neo4j when a server answers), link prediction
(make-drink, and SkillKG's paper and leakage-free splits), the RL baselines (trained with
symbolic execution), skill transfer executed in physics (every agent, the RL stage's models
included, through ``gym.make``; the scripted oracle beside it) and the environment speed
(symbolic and physics).
"""

from __future__ import annotations

import csv
import json
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table
from tqdm import tqdm

from kg.errors import DataNotFoundError


@dataclass
class StageResult:
    """What one stage produced.

    Attributes:
        name: Stage name.
        status: ``done``, ``skipped`` or ``not built``.
        summary: One line for the terminal table.
        markdown: The stage's section of ``LEADERBOARD.md``.
        data: JSON-serialisable figures.
        seconds: Wall time of the stage.
    """

    name: str
    status: str
    summary: str
    markdown: str = ""
    data: dict[str, object] = field(default_factory=dict)
    seconds: float = 0.0


@dataclass(frozen=True)
class Options:
    """Leaderboard options."""

    out: Path
    data: Path | None
    quick: bool
    workers: int = 2
    stages: tuple[str, ...] = ()
    rl_models: dict[str, str] = field(default_factory=dict)


#: Test templates of the quick run's physics stage: one per task type.
QUICK_TASKS = ("Pour_Tea_e", "Stir_Milk_d", "Make_Tea_c")


def stage_make_drink(options: Options) -> StageResult:
    """Statistics and catalogue report of our make-drink knowledge."""
    from benchmarks.leaderboard.sections import make_drink_report
    from kg.makedrink import load_catalogue, oracle_bound
    from kg.summary import make_drink_summary

    summary = make_drink_summary(None)
    catalogue = load_catalogue(None)
    markdown = make_drink_report(catalogue, oracle_bound(catalogue))
    line = (
        f"{summary['beverages']} beverages, {summary['templates']} templates "
        f"({summary['priors']} priors / {summary['tests']} tests), oracle "
        f"{100 * float(summary['oracle_sequence_accuracy']):.2f}%"
    )
    return StageResult("make-drink knowledge", "done", line, markdown, summary)


def stage_skillkg(options: Options) -> StageResult:
    """Statistics of the published SkillKG data (skipped when it is not found)."""
    from benchmarks.leaderboard.sections import skillkg_report
    from kg.summary import skillkg_summary

    try:
        meta = skillkg_summary(options.data, "meta")
        split = skillkg_summary(options.data, "split")
    except DataNotFoundError as error:
        return StageResult("SkillKG statistics", "skipped", f"SkillKG data not found: {error}")
    test_unique = split["splits"]["test"]["unique"]  # type: ignore[index]
    line = (
        f"meta {meta['triples']} triples / {meta['entities']} entities; split "
        f"{split['test_in_train']} of {test_unique} unique test triples in train"
    )
    data = {"meta": meta, "split": split}
    return StageResult("SkillKG statistics", "done", line, skillkg_report(meta, split), data)


def neo4j_available() -> tuple[bool, str]:
    """Whether a Neo4j server answers with the configured settings, and why not."""
    from kg.neo4j_server import check_bolt, connection_settings

    try:
        settings = connection_settings()
        check_bolt(settings.uri, settings.user, settings.password, timeout_s=5.0)
    except Exception as error:  # any failure means: skip Neo4j, and say why
        return False, f"no Neo4j server answers ({' '.join(str(error).split())[:160]})"
    return True, ""


def stage_kb_query(options: Options) -> StageResult:
    """Path-query speed of the embedded store, Neo4j (when a server answers) and RDF (Fig. 5)."""
    from benchmarks.speed.kb_query import format_report, plot, run_benchmark

    backends = ["memory", "rdf"] if options.quick else ["memory", "rdf", "rdf-text"]
    ok, why = neo4j_available()
    if ok:
        backends.insert(1, "neo4j")
    size = {"queries": 50, "repeats": 1} if options.quick else {"queries": 500, "repeats": 3}
    dataset = "skillkg"
    try:
        report = run_benchmark(dataset, backends, data=options.data, progress=False, **size)
    except DataNotFoundError:
        dataset = "make-drink"
        report = run_benchmark(dataset, backends, progress=False, **size)
    rows = [r for r in report["results"]["memory"] if r["kind"] == "path"]  # type: ignore[index]
    line = "memory path queries " + ", ".join(f"d{r['depth']} {r['p50_us']:.1f} µs" for r in rows)
    if not ok:
        line += f"; Neo4j skipped: {why}"
    figure = options.out / "kb_query.png"
    plot(report, figure)
    markdown = (
        "## Knowledge-base query speed\n\n"
        + format_report(report)
        + (f"\n\nNeo4j skipped: {why}; start it with `skillkg kb neo4j start`." if not ok else "")
        + f"\n\n![query time by depth]({figure.name})\n"
    )
    report["neo4j_skipped"] = why
    return StageResult(f"KB query speed ({dataset})", "done", line, markdown, report)


def stage_env_speed(options: Options) -> StageResult:
    """Episodes per second (symbolic), physics episode times and the simulation's speed."""
    from benchmarks.speed.env import format_report, run_benchmark

    report = run_benchmark(episodes=200 if options.quick else 2000)
    rows = report["symbolic"]  # type: ignore[index]
    line = ", ".join(f"{k.split('/')[1]} {v['episodes_per_s']:.0f} ep/s" for k, v in rows.items())
    physics = report["physics"]
    if isinstance(physics, dict):
        make = physics["simulation"]["executions"]["Make_Drink"]
        line += f"; physics make-drink execution {make['cpu_time_s']} s CPU"
    (options.out / "env_speed.json").write_text(json.dumps(report, indent=2) + "\n")
    markdown = "## Environment speed\n\n" + format_report(report) + "\n"
    return StageResult("environment speed", "done", line, markdown, report)


def stage_link_prediction(options: Options) -> StageResult:
    """Link prediction (Table 2): make-drink always; SkillKG's paper and clean splits if found."""
    from benchmarks import link_prediction as lp

    agents = ("transe", "distmult") if options.quick else ("transe", "distmult", "line-bfs", "rgcn")
    seeds = 1 if options.quick else 3
    splits: list[tuple[str, bool]] = [("make-drink", True)]
    skipped = ""
    try:
        from kg.datasets import resolve_data_root

        resolve_data_root(options.data)
        splits += [] if options.quick else [("paper", False), ("clean", False)]
    except DataNotFoundError as error:
        skipped = f"SkillKG splits skipped: {error}"
    sections, data, summary = [], {}, []
    for split, make_drink in splits:
        report = lp.run_benchmark(
            split, agents, seeds, options.data, make_drink, _quiet, options.workers
        )
        lp.write_report(report, options.out / "link_prediction" / f"{split}.json")
        _write_submissions(report, options.out / "submissions")
        data[split] = {a: e["summary"] for a, e in report["agents"].items()}  # type: ignore[union-attr]
        best = max(data[split].items(), key=lambda item: item[1]["filtered/mrr"]["mean"])
        summary.append(f"{split}: best {best[0]} MRR {100 * best[1]['filtered/mrr']['mean']:.1f}")
        sections.append(
            lp.markdown_table(report)
            + f"\n![{split} link prediction](link_prediction/{split}.png)\n"
        )
    line = "; ".join(summary) + (f"; {skipped}" if skipped else "")
    markdown = (
        "## Link prediction\n\n" + "\n".join(sections) + (f"\n{skipped}\n" if skipped else "")
    )
    return StageResult("link prediction", "done", line, markdown, data)


def stage_rl(options: Options) -> StageResult:
    """Stable-Baselines3 baselines on the template and primitive environments (symbolic)."""
    from benchmarks.rl.baselines import markdown_table, run_rl_baselines

    report = run_rl_baselines(
        options.quick, 1 if options.quick else 3, options.out / "rl", progress=_quiet
    )
    for agent, entry in report.get("template_selection", {}).items():
        algo, extractor = agent.split("-", 1)
        if extractor == "gnn":  # the skill-transfer stage evaluates these in physics
            for run in entry["runs"]:
                options.rl_models[f"{algo}:{run['seed']}"] = str(run["model_path"])
    table = markdown_table(report)  # it has its own heading
    cells = []
    for agent, entry in report.get("template_selection", {}).items():
        symbolic = entry["summary"].get("symbolic", {})
        if symbolic.get("status") == "done":
            accuracy = 100 * symbolic["sequence_accuracy"]["mean"]
            cells.append(f"{agent} {accuracy:.1f}%")
    line = "test sequence accuracy: " + ", ".join(cells) if cells else "see rl/"
    return StageResult("RL baselines", "done", line, table, report)


def stage_skill_transfer(options: Options) -> StageResult:
    """Skill transfer in physics (Table 3): sequence and execution accuracy of every agent."""
    from benchmarks.skill_transfer.physics import PhysicsConfig, run_physics
    from benchmarks.skill_transfer.report import markdown_table, write_report

    agents = ("pattern", "transe", "distmult", "line-bfs", "rgcn", "ppo", "dqn")
    config = PhysicsConfig(
        agents=("pattern", "transe", "ppo") if options.quick else agents,
        seeds=1 if options.quick else 3,
        trials=1 if options.quick else 5,
        workers=options.workers,
        tasks=QUICK_TASKS if options.quick else None,
        out_dir=options.out / "skill_transfer",
        rl_models=dict(options.rl_models),
    )
    report = run_physics(config, progress=_quiet)
    write_report(report, options.out / "skill_transfer" / "physics.json")
    _write_submissions(report, options.out / "submissions")
    line = ", ".join(
        f"{name} {100 * e['sequence_accuracy']['mean']:.1f}/"
        f"{100 * e['execution_accuracy']['mean']:.1f}%"
        for name, e in report["agents"].items()
    )
    markdown = (
        "## Skill transfer (sequence / execution accuracy)\n\n"
        + markdown_table(report)
        + "\n![skill transfer](skill_transfer/physics.png)\n"
    )
    data = {
        name: {k: e[k] for k in ("sequence_accuracy", "execution_accuracy", "failure_reasons")}
        for name, e in report["agents"].items()
    }
    return StageResult("skill transfer (physics)", "done", line, markdown, data)


def _write_submissions(report: dict, out_dir: Path) -> list[Path]:
    """One validated result-submission file per agent of ``report`` (:mod:`.submission`)."""
    from benchmarks.submission import export

    return export(report, out_dir, command="skillkg leaderboard")


def _quiet(message: str) -> None:
    """Progress lines of inner benchmarks go to the log, not between the stage bars."""


#: The stages in running order, by the name ``--stages`` takes.
STAGES: dict[str, Callable[[Options], StageResult]] = {
    "make-drink": stage_make_drink,
    "skillkg": stage_skillkg,
    "kb-query": stage_kb_query,
    "link-prediction": stage_link_prediction,
    "rl": stage_rl,
    "skill-transfer": stage_skill_transfer,
    "env-speed": stage_env_speed,
}


def run_leaderboard(options: Options, console: Console | None = None) -> list[StageResult]:
    """Run every stage and write ``LEADERBOARD.md`` and ``leaderboard.json`` under ``out``."""
    console = console or Console()
    results = []
    stages = [STAGES[name] for name in options.stages or STAGES]
    for stage in tqdm(stages, desc="leaderboard", unit="stage"):
        begin = time.perf_counter()
        result = stage(options)
        result.seconds = time.perf_counter() - begin
        results.append(result)
    options.out.mkdir(parents=True, exist_ok=True)
    (options.out / "LEADERBOARD.md").write_text(render_markdown(results, options))
    from benchmarks.common.machine import machine_info

    payload = {
        "quick": options.quick,
        "seconds": round(sum(r.seconds for r in results), 1),
        "workers": options.workers,
        "machine": machine_info(),
        "stages": [
            {"name": r.name, "status": r.status, "seconds": r.seconds, "data": r.data}
            for r in results
        ],
    }
    (options.out / "leaderboard.json").write_text(json.dumps(payload, indent=2, default=str) + "\n")
    with (options.out / "leaderboard.csv").open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["stage", "status", "summary", "seconds"])
        writer.writerows([r.name, r.status, r.summary, round(r.seconds, 1)] for r in results)
    console.print(summary_table(results))
    console.print(f"wrote {options.out / 'LEADERBOARD.md'} and {options.out / 'leaderboard.json'}")
    return results


def render_markdown(results: list[StageResult], options: Options) -> str:
    """The leaderboard page."""
    lines = ["# SkillKG-Gym leaderboard", ""]
    if options.quick:
        lines += ["_Quick run (smaller workloads): figures are indicative._", ""]
    lines += ["| stage | status | summary | time (s) |", "|---|---|---|---:|"]
    lines += [f"| {r.name} | {r.status} | {r.summary} | {r.seconds:.1f} |" for r in results]
    total = sum(r.seconds for r in results)
    lines += ["", f"Total: {total / 60:.1f} min wall with {options.workers} worker(s).", ""]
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


def leaderboard_command(
    out: Annotated[Path, typer.Option("--out", help="Directory for the results.")] = Path(
        "results"
    ),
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
) -> None:
    """Run the leaderboard on the embedded knowledge base and write results/LEADERBOARD.md."""
    names = tuple(n.strip() for n in (stages or "").split(",") if n.strip())
    unknown = [n for n in names if n not in STAGES]
    if unknown:
        raise typer.BadParameter(
            f"unknown stage(s) {unknown}; use {', '.join(STAGES)}", param_hint="--stages"
        )
    run_leaderboard(Options(out=out, data=data, quick=quick, workers=workers, stages=names))
