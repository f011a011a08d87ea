"""Scripted oracle benchmark: the ground-truth sequence of every template, executed in physics.

For each of the catalogue's templates (36 with the packaged one) and each trial seed, the
template's ground-truth action sequence (:func:`kg.makedrink.ground_truth`) runs in the MuJoCo
simulation (:class:`skillkg_env.sim.executor.PhysicsExecutor`, per-trial randomisation from the
seed) and the task's goal is read from the final state. This measures the simulation itself:
the primitives and goal checks should make the right sequence succeed (goal: at least
:data:`GOAL_SUCCESS` overall), so that execution accuracy in the skill-transfer benchmark
reflects the chosen sequences, not the simulator.

Run ``skillkg bench oracle --trials 5 --workers 2`` (or
``python -m benchmarks.skill_transfer.oracle_execution``; writes the JSON report and a Markdown
table beside it; see ``--help``).
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Sequence
from functools import partial
from pathlib import Path
from typing import Annotated, Any

import typer

from benchmarks.common.backends import Backend, open_backend
from benchmarks.common.catalogue import CatalogueOption, load_or_exit
from benchmarks.common.cli import names, publish, run_or_exit, started_backend
from benchmarks.common.runs import default_out

GOAL_SUCCESS = 0.98  # overall success rate the oracle sequences should reach (issue 13)
#: Report keys that describe the run (machine, backend, times), not the figures.
RUN_KEYS: tuple[str, ...] = ("machine", "timing")


def _reason_kind(reason: str | None) -> str | None:
    return None if reason is None else reason.split(":", 1)[0]


#: This process's (catalogue, physics executor) per catalogue file (``None``: packaged).
_EXECUTOR: dict[str | None, tuple[Any, Any]] = {}


def _executor(path: str | None = None) -> tuple[Any, Any]:
    """This process's catalogue and physics executor (built once, reused by every episode)."""
    if path not in _EXECUTOR:
        from kg.makedrink import load_catalogue
        from skillkg_env.execution import ExecutorContext
        from skillkg_env.sim.executor import PhysicsExecutor

        catalogue = load_catalogue(path)
        _EXECUTOR[path] = (catalogue, PhysicsExecutor(ExecutorContext(catalogue, None)))
    return _EXECUTOR[path]


def run_episode(episode: tuple[str, int], catalogue: str | None = None) -> dict[str, object]:
    """Execute one template's ground truth with one trial seed (the episode runner).

    The same function runs in this process, in the pool's processes and as a Ray task;
    ``catalogue`` is the make-drink catalogue file (``None``: the packaged one).

    Returns:
        The row: outcome, failed step, simulated time, the RRT plans this episode needed,
        and (``wall_time_s``, ``cpu_time_s``: how the run went, moved to the report's timing).
    """
    from kg.makedrink import ground_truth

    template, seed = episode
    loaded, executor = _executor(catalogue)
    steps = ground_truth(loaded, template)
    cpu, plans = time.process_time(), executor.random_plans
    result = executor.execute(loaded.template(template).name, steps, seed=seed)
    return {
        "template": template,
        "seed": seed,
        "success": result.success,
        "success_measured": result.success_measured,
        "decided_by": list(result.decided_by),
        "failure_reason": result.failure_reason,
        "failure_kind": _reason_kind(result.failure_reason),
        "failed_step": next((s.step for s in result.steps if not s.success), None),
        "sim_time_s": round(result.sim_time_s, 3),
        "random_plans": executor.random_plans - plans,
        "wall_time_s": round(result.wall_time_s, 3),
        "cpu_time_s": round(time.process_time() - cpu, 3),
    }


def resolve_templates(
    templates: Sequence[str] | None, catalogue_path: str | None = None
) -> list[str]:
    """``templates``, or every template of the catalogue (``catalogue_path``: packaged if None).

    Raises:
        ValueError: Naming the unknown templates and the known ones.
    """
    from kg.makedrink import load_catalogue

    catalogue = load_catalogue(catalogue_path)
    names = list(templates) if templates else list(catalogue.templates)
    unknown = [name for name in names if name not in catalogue.templates]
    if unknown:
        raise ValueError(
            f"unknown template(s) {', '.join(unknown)}; the catalogue has "
            f"{', '.join(catalogue.templates)}"
        )
    return names


def run_benchmark(
    trials: int = 5,
    seed: int = 0,
    templates: Sequence[str] | None = None,
    workers: int = 1,
    backend: Backend | None = None,
    catalogue_path: str | None = None,
) -> dict[str, object]:
    """Execute every template's ground truth over ``trials`` seeds; aggregate the outcomes.

    Each (template, seed) is one episode of :func:`run_episode` on ``backend`` (default: a
    process pool of ``workers``); the rows come back in (template, seed) order whatever ran
    them, and everything that depends on the run (machine, backend, wall and CPU times) is in
    :data:`RUN_KEYS`. ``catalogue_path``: the make-drink catalogue (default: the packaged one;
    the report names it, path and SHA-256).
    """
    from benchmarks.common.catalogue import describe
    from benchmarks.common.machine import machine_info
    from kg.makedrink import load_catalogue

    catalogue = load_catalogue(catalogue_path)
    names = resolve_templates(templates, catalogue_path)
    if backend is None:
        with open_backend("pool", workers) as pool:
            return run_benchmark(trials, seed, names, workers, pool, catalogue_path)
    seeds = list(range(seed, seed + trials))
    begin = time.perf_counter()
    episodes = [(name, s) for name in names for s in seeds]
    play = run_episode if catalogue_path is None else partial(run_episode, catalogue=catalogue_path)
    rows = backend.map(play, episodes, "oracle episodes")
    wall = time.perf_counter() - begin
    times = [(r.pop("wall_time_s"), r.pop("cpu_time_s")) for r in rows]
    per_template = {}
    for name in names:
        template_rows = [r for r in rows if r["template"] == name]
        successes = sum(bool(r["success"]) for r in template_rows)
        per_template[name] = {
            "task_type": catalogue.template(name).task_type,
            "trials": len(template_rows),
            "successes": successes,
            "success_rate": successes / len(template_rows),
            "failures": Counter(r["failure_kind"] for r in template_rows if r["failure_kind"]),
        }
    by_type: dict[str, list[bool]] = {}
    for row in rows:
        task_type = catalogue.template(str(row["template"])).task_type
        by_type.setdefault(task_type, []).append(bool(row["success"]))
    overall = sum(bool(r["success"]) for r in rows) / len(rows)
    measured = sum(bool(r["success_measured"]) for r in rows) / len(rows)
    decided = Counter("+".join(r["decided_by"]) for r in rows)
    return {
        "benchmark": "oracle_execution",
        "catalogue": describe(catalogue_path),
        "machine": machine_info(),
        "trials": trials,
        "seeds": seeds,
        "goal_success": GOAL_SUCCESS,
        "overall_success": overall,
        "goal_met": overall >= GOAL_SUCCESS,
        "overall_success_measured": measured,
        "decided_by": dict(sorted(decided.items())),
        "per_task_type": {t: sum(v) / len(v) for t, v in by_type.items()},
        "per_template": per_template,
        "failure_histogram": dict(Counter(r["failure_kind"] for r in rows if r["failure_kind"])),
        "random_plans": sum(int(r["random_plans"]) for r in rows),
        "rows": rows,
        "timing": {
            "wall_time_s": round(wall, 1),
            "cpu_time_s": round(sum(c for _, c in times), 1),
            "mean_execution_wall_s": round(sum(w for w, _ in times) / len(times), 2),
            "per_row": [{"wall_time_s": w, "cpu_time_s": c} for w, c in times],
            "workers": workers,
            **backend.describe(),
        },
    }


def format_report(report: dict[str, object]) -> str:
    """A Markdown report: per template, per task type, overall, failure histogram."""
    lines = [
        f"# Oracle execution: ground-truth sequences in physics ({report['trials']} trials each)",
        "",
        "| template | task type | success | failures |",
        "|---|---|---:|---|",
    ]
    for name, row in report["per_template"].items():  # type: ignore[union-attr]
        failures = ", ".join(f"{k} x{v}" for k, v in sorted(row["failures"].items())) or "-"
        lines.append(
            f"| {name} | {row['task_type']} | {row['successes']}/{row['trials']} | {failures} |"
        )
    lines += ["", "| task type | success rate |", "|---|---:|"]
    for task_type, rate in report["per_task_type"].items():  # type: ignore[union-attr]
        lines.append(f"| {task_type} | {rate:.1%} |")
    histogram = report["failure_histogram"] or {}
    verdict = "met" if report["goal_met"] else "NOT met"
    lines += [
        "",
        f"overall: {report['overall_success']:.1%} (goal >= {GOAL_SUCCESS:.0%}: {verdict}); "
        f"with the declared rules left out (measured checks only): "
        f"{report['overall_success_measured']:.1%}",
        "decided by: "
        + ", ".join(f"{k} x{v}" for k, v in report["decided_by"].items())  # type: ignore[union-attr]
        + " (step: a step failed; measured / rule: the kinds of goal check that decided)",
        "failure reasons: "
        + (", ".join(f"{k} x{v}" for k, v in sorted(histogram.items())) or "none"),
        f"{report['random_plans']} RRT plans",
        run_line(report["timing"]),  # type: ignore[arg-type]
    ]
    return "\n".join(lines)


def run_line(timing: dict[str, object]) -> str:
    """The report's last line: how the run went (backend, times; differs between runs)."""
    where = f"{timing['backend']}, {timing.get('cpus') or timing['workers']} CPU(s)"
    return (
        f"Run: {where}: wall time {timing['wall_time_s']} s, CPU {timing['cpu_time_s']} s, "
        f"mean {timing['mean_execution_wall_s']} s wall per execution"
    )


def command(
    trials: Annotated[int, typer.Option(min=1, help="Seeded trials per template.")] = 5,
    seed: Annotated[int, typer.Option(help="First trial seed.")] = 0,
    templates: Annotated[
        str | None, typer.Option(help="Only these templates (comma-separated; default: all).")
    ] = None,
    workers: Annotated[
        int, typer.Option(min=1, help="Processes (or local Ray CPUs; one per core).")
    ] = 1,
    backend: Annotated[
        str, typer.Option(help="Where the episodes run: pool (this machine) or ray.")
    ] = "pool",
    address: Annotated[
        str | None,
        typer.Option(help="Ray cluster HOST:PORT (ray start --head); default: a local Ray."),
    ] = None,
    out: Annotated[
        Path | None,
        typer.Option(help="JSON report (.md beside); default: a new run directory under runs/."),
    ] = None,
    catalogue: CatalogueOption = None,
) -> None:
    """Execute every template's ground-truth sequence in physics (the simulation's ceiling)."""
    load_or_exit(catalogue)  # the loader's error, exit code 2, before anything starts
    path = None if catalogue is None else str(catalogue)
    chosen = names(templates, "--templates", what="template") if templates else None
    chosen = run_or_exit(resolve_templates, chosen, path)  # before a backend starts
    with started_backend(backend, workers, address) as runner:  # before anything is written
        report = run_or_exit(run_benchmark, trials, seed, chosen, workers, runner, path)
    publish(report, default_out(out, "oracle", "oracle.json"), format_report(report))


if __name__ == "__main__":
    typer.run(command)
