"""Symbolic skill transfer on the packaged tests and the committed novel-object catalogues.

``python -m benchmarks.skill_transfer.novel --agents ... --seeds 3 --workers 2 --out FILE``
runs :func:`benchmarks.skill_transfer.symbolic.run_symbolic` on the packaged catalogue (27
tests) and on every committed novel catalogue (:func:`kg.makedrink.novel.committed_catalogues`:
five seeds per level), one catalogue per process. Per level, an agent's accuracy for a seed is
over all tests of the level's five catalogues (pooled); mean ± std over seeds. Beside the agents:
the oracle bound and the category baseline of each level (pooled the same way). Each catalogue
is named by path and SHA-256.
"""

from __future__ import annotations

import statistics
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Annotated, Any

import typer

PACKAGED = "packaged"


def _run_one(job: tuple[str | None, tuple[str, ...], int]) -> dict[str, Any]:
    """One catalogue's symbolic report (in a worker process, one torch thread)."""
    import torch

    from agents.registry import make_agent
    from benchmarks.skill_transfer.symbolic import run_symbolic
    from kg.makedrink import load_catalogue

    torch.set_num_threads(1)
    path, agents, seeds = job
    return run_symbolic(
        lambda name, seed: make_agent(name, seed=seed),
        agents,
        seeds,
        catalogue=load_catalogue(path),
        progress=lambda _: None,
    )


def _pooled(reports: Sequence[dict[str, Any]], agent: str, seeds: int) -> dict[str, Any]:
    per_seed = []
    for seed in range(seeds):
        rows = [
            c["sequence_correct"]
            for r in reports
            for c in r["agents"][agent]["choices"]
            if c["seed"] == seed
        ]
        per_seed.append(statistics.fmean(rows))
    return {
        "mean": statistics.fmean(per_seed),
        "std": statistics.stdev(per_seed) if seeds > 1 else 0.0,
        "per_seed": per_seed,
    }


def _bound(reports: Sequence[dict[str, Any]], key: str) -> float:
    total = sum(len(r["tests"]) for r in reports)
    return sum(float(r[key]) * len(r["tests"]) for r in reports) / total


def novel_jobs() -> list[tuple[str, str | None]]:
    """``(level, catalogue path)``: the packaged catalogue, then seed by seed every level."""
    from kg.makedrink.novel import LEVELS, committed_catalogues

    by_level = {level: committed_catalogues(level) for level in LEVELS}
    jobs: list[tuple[str, str | None]] = [(PACKAGED, None)]
    for index in range(max(len(paths) for paths in by_level.values())):
        jobs += [(lv, str(paths[index])) for lv, paths in by_level.items() if index < len(paths)]
    return jobs


def _cached(cache: Path | None, level: str, path: str | None) -> Path | None:
    return None if cache is None else cache / f"{level}-{Path(path or 'packaged').stem}.json"


def run_novel(
    agents: Sequence[str],
    seeds: int,
    workers: int,
    progress=print,
    cache: Path | None = None,
    only_cached: bool = False,
) -> dict[str, Any]:
    """The report: per level (``packaged`` and the four), every agent's pooled accuracy.

    Args:
        agents: Agent names.
        seeds: Seeds per agent.
        workers: Processes, one catalogue each.
        progress: Receives one line per catalogue.
        cache: A directory keeping each catalogue's report as it completes (a rerun reuses
            them; a cached report must hold the same agents and seeds).
        only_cached: Aggregate the cached reports only (the catalogues not run yet are left
            out and listed under ``missing``).
    """
    import json

    from kg.makedrink.novel import LEVELS

    jobs = novel_jobs()
    done: dict[int, dict[str, Any]] = {}
    for i, (level, path) in enumerate(jobs):
        file = _cached(cache, level, path)
        if file is not None and file.exists():
            report = json.loads(file.read_text())
            if set(agents) <= set(report["agents"]) and report["seeds"] == seeds:
                done[i] = report
    todo = [i for i in range(len(jobs)) if i not in done]
    if todo and not only_cached:
        if cache is not None:
            cache.mkdir(parents=True, exist_ok=True)
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = {i: pool.submit(_run_one, (jobs[i][1], tuple(agents), seeds)) for i in todo}
            for i, future in futures.items():
                report = {**future.result(), "seeds": seeds}
                done[i] = report
                file = _cached(cache, *jobs[i])
                if file is not None:
                    file.write_text(json.dumps(report))
                progress(f"[novel] {jobs[i][0]} {jobs[i][1] or 'packaged'} done")
    levels: dict[str, Any] = {}
    for level in [PACKAGED, *LEVELS]:
        mine = [done[i] for i, (lv, _) in enumerate(jobs) if lv == level and i in done]
        if not mine:
            continue
        levels[level] = {
            "catalogues": [r["catalogue"] for r in mine],
            "tests": sum(len(r["tests"]) for r in mine),
            "oracle_sequence_accuracy": _bound(mine, "oracle_sequence_accuracy"),
            "category_baseline_accuracy": _bound(mine, "category_baseline_accuracy"),
            "agents": {a: _pooled(mine, a, seeds) for a in agents},
            "per_catalogue": {
                r["catalogue"]["path"]: {
                    a: r["agents"][a]["sequence_accuracy"]["mean"] for a in agents
                }
                for r in mine
            },
        }
    return {
        "benchmark": "skill_transfer_novel",
        "execution": "none",
        "seeds": seeds,
        "agents": list(agents),
        "levels": levels,
        "missing": [jobs[i][1] or PACKAGED for i in range(len(jobs)) if i not in done],
    }


def markdown(report: dict[str, Any]) -> str:
    """One table: agents x levels (sequence accuracy, mean ± std over seeds, percent)."""
    levels = list(report["levels"])
    lines = [
        f"Symbolic skill transfer, sequence accuracy (percent, mean ± std over "
        f"{report['seeds']} seeds; a level's tests pooled over its five catalogues).",
        "",
        "| agent | "
        + " | ".join(f"{lv} ({report['levels'][lv]['tests']})" for lv in levels)
        + " |",
        "|---|" + "---:|" * len(levels),
    ]
    for agent in report["agents"]:
        cells = [report["levels"][lv]["agents"][agent] for lv in levels]
        lines.append(
            f"| {agent} | "
            + " | ".join(f"{100 * c['mean']:.1f} ± {100 * c['std']:.1f}" for c in cells)
            + " |"
        )
    for key, label in (
        ("category_baseline_accuracy", "category baseline"),
        ("oracle_sequence_accuracy", "oracle bound"),
    ):
        cells = [f"{100 * report['levels'][lv][key]:.1f}" for lv in levels]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    if report.get("missing"):
        lines += ["", f"Not run (time): {', '.join(report['missing'])}."]
    return "\n".join(lines) + "\n"


def command(
    agents: Annotated[str, typer.Option(help="Comma-separated agent names.")] = (
        "pattern,transe,distmult,rgcn,line-bfs,handling"
    ),
    seeds: Annotated[int, typer.Option(min=1, help="Seeds per agent.")] = 3,
    workers: Annotated[int, typer.Option(min=1, help="Processes (one catalogue each).")] = 2,
    out: Annotated[Path | None, typer.Option(help="JSON report (.md beside).")] = None,
    cache: Annotated[
        Path | None, typer.Option(help="Keep each catalogue's report here (reruns reuse them).")
    ] = None,
    only_cached: Annotated[
        bool, typer.Option("--only-cached", help="Aggregate the cached reports only.")
    ] = False,
) -> None:
    """Skill transfer (symbolic) on the packaged tests and the committed novel catalogues."""
    from benchmarks.common.cli import names, publish
    from benchmarks.common.runs import default_out
    from benchmarks.skill_transfer.cli import check_agents

    chosen = names(agents, "--agents", what="agent")
    check_agents(chosen, physics=False)
    report = run_novel(chosen, seeds, workers, typer.echo, cache, only_cached)
    publish(report, default_out(out, "skill-transfer-novel", "novel.json"), markdown(report))


if __name__ == "__main__":
    typer.run(command)
