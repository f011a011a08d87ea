"""Soak benchmark: memory and speed over long runs of episodes (issue 15).

``skillkg bench soak`` (or ``python -m benchmarks.soak``) runs ``SkillKG/AllTasks-v0`` for many
episodes, each run in a fresh process (spawned), so that its memory starts clean:

* ``symbolic``: symbolic episodes, no logging (run twice: first and last, so that the speed of
  a loaded machine is compared with itself);
* ``log-memory``: the same episodes, each logged in the embedded store's instance layer
  (``log_instances=True``). The store holds in memory what it logs, so its growth is data, and
  is reported as KB per logged episode, not judged against the flat-memory goal;
* ``log-file``: logged into a file store instead (``kb="sqlite:///..."`` in a temporary
  folder): the process's memory must stay flat however much is logged;
* ``physics``: physics episodes (MuJoCo) of varied tasks and seeds.

Every episode resets with seed ``seed + episode`` (so the task varies) and takes an action
drawn from a generator seeded with ``seed``. A run samples the process's resident memory (RSS,
psutil) and the elapsed time every ``every`` episodes and reports: episodes/s after warm-up;
RSS at the end of warm-up and at the end; the growth between them; its slope over the samples
after warm-up (least squares, MB per 1,000 episodes). Warm-up is the first ``warmup`` share of
the episodes (caches of observations, transfers and worlds fill then).

Goals (issue 15): RSS growth after warm-up at most 5 MB over the symbolic soaks (``symbolic``,
``log-file``) and at most 20 MB over the physics soak; throughput with logging at least 80% of
without (per logging run, against the mean of the ``symbolic`` runs).
"""

from __future__ import annotations

import multiprocessing
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Annotated

import typer

#: Goals of issue 15.
SYMBOLIC_GROWTH_GOAL_MB = 5.0
PHYSICS_GROWTH_GOAL_MB = 20.0
LOGGING_SPEED_GOAL = 0.8
RUNS = ("symbolic", "log-memory", "log-file", "physics")
ENV_ID = "SkillKG/AllTasks-v0"
MB = 2**20


@dataclass(frozen=True)
class SoakRun:
    """The figures of one run (see the module docstring)."""

    name: str
    episodes: int
    warmup: int
    seconds: float
    episodes_per_s: float
    rss_start_mb: float
    rss_warm_mb: float
    rss_end_mb: float
    growth_mb: float
    slope_mb_per_1000: float
    logged: int = 0
    samples: list[tuple[int, float, float]] = field(default_factory=list)  # (episode, s, MB)


def _rss_mb() -> float:
    import psutil

    return psutil.Process().memory_info().rss / MB


def run_one(name: str, episodes: int, every: int, warmup: int, seed: int) -> SoakRun:
    """Run one soak in this process (the parent spawns a process per run)."""
    import gymnasium as gym
    import numpy as np

    import skillkg_env  # noqa: F401  (registers the ids)

    start_rss = _rss_mb()
    folder = tempfile.TemporaryDirectory(prefix="skillkg-soak-")
    kwargs: dict[str, object] = {}
    if name == "physics":
        kwargs["execution"] = "physics"
    if name.startswith("log-"):
        kwargs["log_instances"] = True
    if name == "log-file":
        kwargs["kb"] = f"sqlite:///{Path(folder.name) / 'soak.sqlite'}"
    env = gym.make(ENV_ID, **kwargs)
    rng = np.random.default_rng(seed)
    samples: list[tuple[int, float, float]] = []
    logged = 0
    begin = time.perf_counter()
    try:
        for episode in range(episodes):
            env.reset(seed=seed + episode)
            *_, info = env.step(int(rng.integers(env.action_space.n)))
            logged += "instance" in info
            if (episode + 1) % every == 0 or episode + 1 in (warmup, episodes):
                samples.append((episode + 1, time.perf_counter() - begin, _rss_mb()))
    finally:
        env.close()
        folder.cleanup()
    return summarise(name, episodes, warmup, start_rss, samples, logged)


def summarise(
    name: str,
    episodes: int,
    warmup: int,
    start_rss: float,
    samples: list[tuple[int, float, float]],
    logged: int = 0,
) -> SoakRun:
    """The figures of a run from its samples ``(episodes done, seconds, RSS MB)``."""
    import numpy as np

    warm = next(s for s in samples if s[0] >= warmup)
    end = samples[-1]
    after = [s for s in samples if s[0] >= warm[0]]
    slope = 0.0
    if len(after) >= 2:
        x = np.array([s[0] for s in after], float)
        y = np.array([s[2] for s in after], float)
        slope = float(np.polyfit(x, y, 1)[0] * 1000.0)
    timed = end[0] - warm[0]
    speed = timed / (end[1] - warm[1]) if timed and end[1] > warm[1] else end[0] / end[1]
    return SoakRun(
        name=name,
        episodes=episodes,
        warmup=warm[0],
        seconds=round(end[1], 2),
        episodes_per_s=round(speed, 1) if speed >= 10 else round(speed, 4),
        rss_start_mb=round(start_rss, 1),
        rss_warm_mb=round(warm[2], 1),
        rss_end_mb=round(end[2], 1),
        growth_mb=round(end[2] - warm[2], 2),
        slope_mb_per_1000=round(slope, 3),
        logged=logged,
        samples=[(n, round(t, 3), round(m, 2)) for n, t, m in samples],
    )


def judge(runs: list[SoakRun]) -> dict[str, dict[str, object]]:
    """Each goal of the module docstring: the figure, the bound and whether it is met."""
    goals: dict[str, dict[str, object]] = {}
    for run in runs:
        bound = {"physics": PHYSICS_GROWTH_GOAL_MB}.get(run.name, SYMBOLIC_GROWTH_GOAL_MB)
        if run.name == "log-memory":
            kb_per_episode = 1024 * run.growth_mb / max(run.episodes - run.warmup, 1)
            goals[f"{run.name}: memory held per logged episode (data, not judged)"] = {
                "value_kb": round(kb_per_episode, 2)
            }
            continue
        key = f"{run.name}: RSS growth after warm-up <= {bound:g} MB"
        goals[key] = {"value_mb": run.growth_mb, "met": run.growth_mb <= bound}
    plain = [r.episodes_per_s for r in runs if r.name == "symbolic"]
    if plain:
        base = sum(plain) / len(plain)
        for run in runs:
            if run.name.startswith("log-"):
                ratio = run.episodes_per_s / base
                key = f"{run.name}: episodes/s >= {LOGGING_SPEED_GOAL:.0%} of symbolic"
                goals[key] = {"ratio": round(ratio, 3), "met": ratio >= LOGGING_SPEED_GOAL}
    return goals


def run_soak(
    runs: tuple[str, ...] = RUNS,
    episodes: int = 10_000,
    physics_episodes: int = 100,
    samples: int = 100,
    warmup: float = 0.1,
    seed: int = 0,
    progress: bool = True,
) -> dict[str, object]:
    """Run the soaks (``symbolic`` first and last), one spawned process each; the report."""
    from tqdm import tqdm

    from benchmarks.common.machine import machine_info

    unknown = sorted(set(runs) - set(RUNS))
    if unknown:
        raise ValueError(f"unknown run(s) {', '.join(unknown)}; choose from {', '.join(RUNS)}")
    if episodes < 10 or physics_episodes < 2:
        raise ValueError("give at least 10 symbolic and 2 physics episodes")
    if not 0.0 <= warmup < 1.0:
        raise ValueError(f"warmup must be a share in [0, 1), got {warmup}")
    order = [r for r in RUNS if r in runs]
    if "symbolic" in order and len(order) > 1:
        order.append("symbolic")
    context = multiprocessing.get_context("spawn")
    done: list[SoakRun] = []
    for name in tqdm(order, desc="soak runs", disable=not progress):
        count = physics_episodes if name == "physics" else episodes
        every = max(count // samples, 1)
        arguments = (name, count, every, max(int(count * warmup), 1), seed)
        with context.Pool(1) as pool:
            done.append(pool.apply(run_one, arguments))
    return {
        "benchmark": "soak",
        "env_id": ENV_ID,
        "seed": seed,
        "warmup_share": warmup,
        "machine": machine_info(),
        "runs": [asdict(run) for run in done],
        "goals": judge(done),
    }


def markdown(report: dict[str, object]) -> str:
    """The report as Markdown tables (runs, then goals)."""
    lines = [
        "| run | episodes | episodes/s (after warm-up) | RSS warm MB | RSS end MB | growth MB "
        "| slope MB/1000 ep |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for run in report["runs"]:  # type: ignore[union-attr]
        lines.append(
            f"| {run['name']} | {run['episodes']} | {run['episodes_per_s']} | "
            f"{run['rss_warm_mb']} | {run['rss_end_mb']} | {run['growth_mb']} | "
            f"{run['slope_mb_per_1000']} |"
        )
    lines += ["", "| goal | figure | met |", "|---|---:|---|"]
    for goal, value in report["goals"].items():  # type: ignore[union-attr]
        figure = next(v for k, v in value.items() if k != "met")
        met = {True: "yes", False: "NO"}.get(value.get("met"), "-")  # type: ignore[arg-type]
        lines.append(f"| {goal} | {figure} | {met} |")
    return "\n".join(lines) + "\n"


def command(
    runs: Annotated[str, typer.Option(help=f"Comma-separated runs: {','.join(RUNS)}.")] = ",".join(
        RUNS
    ),
    episodes: Annotated[int, typer.Option(min=10, help="Symbolic episodes per run.")] = 10_000,
    physics_episodes: Annotated[
        int, typer.Option(min=2, help="Physics episodes (varied tasks and seeds).")
    ] = 100,
    samples: Annotated[int, typer.Option(min=2, help="RSS samples per run.")] = 100,
    warmup: Annotated[float, typer.Option(help="Share of each run that is warm-up.")] = 0.1,
    seed: Annotated[int, typer.Option(help="Seed of the resets and actions.")] = 0,
    out: Annotated[
        Path | None,
        typer.Option(help="JSON report (a .md beside); default: a new run directory."),
    ] = None,
) -> None:
    """Soak the environments: RSS and episodes/s over long runs, with and without logging."""
    from benchmarks.common.cli import fail, names
    from benchmarks.common.report import write_report
    from benchmarks.common.runs import default_out

    chosen = tuple(names(runs, "--runs", RUNS, "run"))
    if not 0.0 <= warmup < 1.0:
        raise fail(f"--warmup must be a share in [0, 1), got {warmup}")
    report = run_soak(chosen, episodes, physics_episodes, samples, warmup, seed)
    table = markdown(report)
    typer.echo(table)
    for path in write_report(report, default_out(out, "soak", "soak.json"), markdown=table):
        typer.echo(f"wrote {path}")


if __name__ == "__main__":
    typer.run(command)
