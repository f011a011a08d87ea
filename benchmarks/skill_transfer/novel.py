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


def _cached(cache: Path | None, level: str, path: str | None, agent: str) -> Path | None:
    stem = Path(path or PACKAGED).stem
    return None if cache is None else cache / f"{level}-{stem}-{agent}.json"


def run_novel(
    agents: Sequence[str],
    seeds: int,
    workers: int,
    progress=print,
    cache: Path | None = None,
    only_cached: bool = False,
) -> dict[str, Any]:
    """The report: per level (``packaged`` and the four), every agent's pooled accuracy.

    One job is one agent on one catalogue (the packaged one first, then the novel ones seed
    by seed, so that a partial run covers every level).

    Args:
        agents: Agent names.
        seeds: Seeds per agent.
        workers: Processes, one job each.
        progress: Receives one line per job.
        cache: A directory keeping each job's report as it completes; a rerun reuses those
            of the same seeds (delete an agent's files to rerun it).
        only_cached: Aggregate the cached reports only; the jobs not run are listed under
            ``missing`` and an agent's figure of a level is over the catalogues it ran.
    """
    import json

    from kg.makedrink.novel import LEVELS

    catalogues = novel_jobs()
    jobs = [(level, path, agent) for level, path in catalogues for agent in agents]
    done: dict[tuple[str, str | None, str], dict[str, Any]] = {}
    for job in jobs:
        file = _cached(cache, *job)
        if file is not None and file.exists():
            report = json.loads(file.read_text())
            if report.get("seeds") == seeds:
                done[job] = report
    todo = [job for job in jobs if job not in done]
    if todo and not only_cached:
        if cache is not None:
            cache.mkdir(parents=True, exist_ok=True)
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = {job: pool.submit(_run_one, (job[1], (job[2],), seeds)) for job in todo}
            for job, future in futures.items():
                report = {**future.result(), "seeds": seeds}
                done[job] = report
                file = _cached(cache, *job)
                if file is not None:
                    file.write_text(json.dumps(report))
                progress(f"[novel] {job[2]} on {job[1] or PACKAGED} done")
    levels: dict[str, Any] = {}
    for level in [PACKAGED, *LEVELS]:
        paths = [p for lv, p in catalogues if lv == level]
        ran = {p: next(done[j] for j in done if j[:2] == (level, p)) for p in paths
               if any(j[:2] == (level, p) for j in done)}  # fmt: skip
        if not ran:
            continue
        mine = list(ran.values())
        levels[level] = {
            "catalogues": [r["catalogue"] for r in mine],
            "tests": sum(len(r["tests"]) for r in mine),
            "oracle_sequence_accuracy": _bound(mine, "oracle_sequence_accuracy"),
            "category_baseline_accuracy": _bound(mine, "category_baseline_accuracy"),
            "agents": {},
            "per_catalogue": {},
        }
        for agent in agents:
            reports = [done[(level, p, agent)] for p in paths if (level, p, agent) in done]
            if not reports:
                continue
            entry = _pooled(reports, agent, seeds)
            entry["catalogues"] = len(reports)
            entry["tests"] = sum(len(r["tests"]) for r in reports)
            levels[level]["agents"][agent] = entry
            for r in reports:
                levels[level]["per_catalogue"].setdefault(r["catalogue"]["path"], {})[agent] = r[
                    "agents"
                ][agent]["sequence_accuracy"]["mean"]
    return {
        "benchmark": "skill_transfer_novel",
        "execution": "none",
        "seeds": seeds,
        "agents": list(agents),
        "levels": levels,
        "missing": [f"{a} on {p or PACKAGED}" for lv, p, a in jobs if (lv, p, a) not in done],
    }


def _cell(entry: dict[str, Any] | None, level: dict[str, Any]) -> str:
    """``mean ± std``, with ``(k of n catalogues)`` when the agent ran only some of them."""
    if entry is None:
        return "—"
    text = f"{100 * entry['mean']:.1f} ± {100 * entry['std']:.1f}"
    if entry["catalogues"] < len(level["catalogues"]):
        text += f" ({entry['catalogues']} of {len(level['catalogues'])} cat.)"
    return text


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
        cells = [report["levels"][lv]["agents"].get(agent) for lv in levels]
        lines.append(
            f"| {agent} | "
            + " | ".join(
                _cell(c, report["levels"][lv]) for c, lv in zip(cells, levels, strict=True)
            )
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
    lines += [
        "",
        f"Command: `python -m benchmarks.skill_transfer.novel --seeds {report['seeds']}`.",
        "",
        "No weight was selected on these tests: the embedding agents' choice weights by",
        "leave-one-out on the knowledge base's priors (`symbolic.md`), their budgets on",
        "validation triples; the handling agent's weights on development catalogues",
        "(seeds 100-104, `handling_selection.json`); pattern matching has none.",
    ]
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
