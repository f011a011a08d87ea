"""Environment speed: episodes per second of the registered environments.

Symbolic execution (the knowledge's pre- and postconditions) is timed for every registered
id through ``gym.make``, wrappers included, with seeded random actions on one thread. Physics
execution: one episode per template-selection id (the first test task of the id, the prior
whose transfer is the ground truth) timed through ``gym.make(..., execution="physics")``, the
simulation's own figures (:mod:`benchmarks.speed.physics`: MuJoCo steps/s beside raw
``mj_step``, IK and planning time, one full execution per task type), and two ratios measured
in this run beside their baselines: physics episodes/s of ``AsyncVectorEnv`` with 2 workers
over one environment (:mod:`benchmarks.speed.vector`), and the physical skill transfer on Ray
over the process pool (:mod:`benchmarks.speed.backends`).

Run ``skillkg bench env-speed`` (or ``python -m benchmarks.speed.env``; see ``--help``).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import typer

from benchmarks.common.cli import publish
from benchmarks.common.machine import machine_info
from benchmarks.common.runs import default_out

#: Goal of the symbolic template environments, episodes per second on one core.
SYMBOLIC_GOAL_EPS = 1000.0


def registered_ids() -> list[str]:
    """The SkillKG environment ids, sorted."""
    import gymnasium as gym

    import skillkg_env  # noqa: F401  (registers the SkillKG/* ids)

    return sorted(env_id for env_id in gym.registry if env_id.startswith("SkillKG/"))


def time_symbolic(env_id: str, episodes: int, seed: int = 0, **kwargs: object) -> dict[str, float]:
    """Run ``episodes`` seeded episodes with random actions; return episodes/s and steps/s."""
    import gymnasium as gym

    env = gym.make(env_id, execution="symbolic", **kwargs)
    env.action_space.seed(seed)
    env.reset(seed=seed)
    steps = 0
    begin = time.perf_counter()
    for episode in range(episodes):
        env.reset(seed=seed + episode)
        done = False
        while not done:
            _, _, terminated, truncated, _ = env.step(env.action_space.sample())
            steps += 1
            done = terminated or truncated
    seconds = time.perf_counter() - begin
    env.close()
    return {
        "episodes": episodes,
        "steps": steps,
        "seconds": seconds,
        "episodes_per_s": episodes / seconds,
        "steps_per_s": steps / seconds,
    }


def time_physics_episode(env_id: str, seed: int = 0) -> dict[str, object]:
    """One physics episode of ``env_id`` on its first test task with the right prior."""
    import gymnasium as gym

    env = gym.make(env_id, split="test", execution="physics")
    task = env.unwrapped.task_names[0]
    correct = env.unwrapped.correct_actions(task)
    action = correct[0] if correct else 0
    begin = time.perf_counter()
    cpu = time.process_time()
    env.reset(seed=seed, options={"task": task})
    *_, info = env.step(action)
    row = {
        "task": task,
        "chosen": info["chosen_template"],
        "execution_success": info["execution_success"],
        "failure_reason": info["failure_reason"],
        "sim_time_s": round(info["sim_time_s"], 2),
        "wall_time_s": round(time.perf_counter() - begin, 2),
        "cpu_time_s": round(time.process_time() - cpu, 2),
    }
    env.close()
    return row


def run_benchmark(
    episodes: int = 2000,
    seed: int = 0,
    physics: bool = True,
    quick_physics: bool = False,
    vector_steps: int = 3,
    backend_trials: int = 1,
) -> dict[str, object]:
    """Time every registered id in symbolic mode (and the physics figures).

    Args:
        episodes: Symbolic episodes per template environment (primitives: a twentieth).
        seed: Seed of the episodes, actions and worlds.
        physics: Also time physics episodes and the simulation.
        quick_physics: The simulation's figures on a small workload
            (:data:`benchmarks.speed.physics.QUICK`), one vector step, one template per
            backend.
        vector_steps: Steps of the 2-worker vector environment (2 episodes each; ``0``: not
            measured).
        backend_trials: Trials per template of the pool-vs-Ray skill transfer (``0``: not
            measured).
    """
    import torch

    torch.set_num_threads(1)
    results = {}
    for env_id in registered_ids():
        count = episodes if "Primitives" not in env_id else max(1, episodes // 20)
        results[env_id] = time_symbolic(env_id, count, seed)
    return {
        "benchmark": "env_speed",
        "execution": "symbolic",
        "machine": machine_info(),
        "goal_episodes_per_s": SYMBOLIC_GOAL_EPS,
        "symbolic": results,
        "physics": _physics(seed, quick_physics, vector_steps, backend_trials)
        if physics
        else "skipped (--no-physics)",
    }


def _physics(seed: int, quick: bool, vector_steps: int, backend_trials: int) -> dict[str, object]:
    from benchmarks.speed import backends, vector
    from benchmarks.speed import physics as physics_speed

    template_ids = [i for i in registered_ids() if "Primitives" not in i and "AllTasks" not in i]
    steps = min(vector_steps, 1) if quick else vector_steps
    tasks = backends.TASKS[1:2] if quick else backends.TASKS
    return {
        "episodes": {env_id: time_physics_episode(env_id, seed) for env_id in template_ids},
        "simulation": physics_speed.run_benchmark(seed, **(physics_speed.QUICK if quick else {})),
        "vector": vector.time_vector(steps=steps, seed=seed) if steps else "skipped",
        "backends": backends.time_backends(trials=backend_trials, tasks=tasks, agents=("pattern",))
        if backend_trials
        else "skipped",
    }


def format_report(report: dict[str, object]) -> str:
    """A Markdown table of the figures."""
    lines = [
        "| environment | execution | episodes/s | steps/s |",
        "|---|---|---:|---:|",
    ]
    for env_id, row in report["symbolic"].items():  # type: ignore[union-attr]
        lines.append(
            f"| {env_id} | symbolic | {row['episodes_per_s']:.0f} | {row['steps_per_s']:.0f} |"
        )
    template = [
        row["episodes_per_s"]
        for env_id, row in report["symbolic"].items()  # type: ignore[union-attr]
        if "Primitives" not in env_id
    ]
    if template:
        worst = min(template)
        verdict = "met" if worst >= SYMBOLIC_GOAL_EPS else "NOT met"
        lines += [
            "",
            f"goal >= {SYMBOLIC_GOAL_EPS:.0f} symbolic episodes/s: worst {worst:.0f} ({verdict})",
        ]
    physics = report["physics"]
    if isinstance(physics, dict):
        from benchmarks.speed.physics import format_report as physics_report

        lines += [
            "",
            "| environment (physics) | task | chosen | success | sim s | wall s | CPU s |",
            "|---|---|---|---|---:|---:|---:|",
        ]
        for env_id, row in physics["episodes"].items():
            lines.append(
                f"| {env_id} | {row['task']} | {row['chosen']} | {row['execution_success']} | "
                f"{row['sim_time_s']} | {row['wall_time_s']} | {row['cpu_time_s']} |"
            )
        lines += ["", physics_report(physics["simulation"])]
        lines += _ratio_lines(physics.get("vector"), physics.get("backends"))
    return "\n".join(lines)


def _ratio_lines(vector: object, backends: object) -> list[str]:
    """The two ratios measured in the run, each beside its baseline."""
    lines = ["", "| ratio (this run) | baseline | measured | ratio | goal | same results |",
             "|---|---|---|---:|---|---|"]  # fmt: skip
    if isinstance(vector, dict):
        verdict = "met" if vector["goal_met"] else "NOT met"
        lines.append(
            f"| AsyncVectorEnv, {vector['workers']} workers ({vector['env_id']}, "
            f"{vector['episodes']} episodes) | one env {vector['single']['episodes_per_s']:.3f} "
            f"ep/s | {vector['vector']['episodes_per_s']:.3f} ep/s | {vector['speedup']:.2f}x | "
            f">= {vector['goal_speedup']}x: {verdict} | {vector['same_episodes']} |"
        )
    if isinstance(backends, dict) and backends.get("status") == "done":
        verdict = "met" if backends["goal_met"] else "NOT met"
        work = backends["workload"]
        lines.append(
            f"| skill transfer on local Ray, {backends['workers']} CPUs "
            f"({work['distinct_episodes']} episodes) | pool {backends['pool_wall_s']} s | "
            f"Ray {backends['ray_wall_s']} s (start {backends['ray_start_s']} s) | "
            f"{backends['ray_over_pool']:.2f}x ({backends['ray_over_pool_without_start']:.2f}x "
            f"without the start) | <= {1 + backends['goal_ray_overhead']:.2f}x: {verdict} | "
            f"{backends['same_figures']} |"
        )
    elif isinstance(backends, dict):
        lines.append(f"| skill transfer on Ray | - | {backends['status']} | - | - | - |")
    return lines if len(lines) > 3 else []


def command(
    episodes: Annotated[
        int, typer.Option(min=1, help="Symbolic episodes per template env (primitives: /20).")
    ] = 2000,
    seed: Annotated[int, typer.Option(help="Seed of the episodes and actions.")] = 0,
    physics: Annotated[
        bool, typer.Option("--physics/--no-physics", help="Also time physics (MuJoCo).")
    ] = True,
    vector_steps: Annotated[
        int, typer.Option(min=0, help="Steps of the 2-worker AsyncVectorEnv (0: none).")
    ] = 3,
    backend_trials: Annotated[
        int, typer.Option(min=0, help="Trials of the pool-vs-Ray skill transfer (0: none).")
    ] = 1,
    out: Annotated[
        Path | None,
        typer.Option(help="JSON report (.md beside); default: a new run directory under runs/."),
    ] = None,
) -> None:
    """Episodes per second of every registered environment (symbolic, and physics)."""
    report = run_benchmark(
        episodes, seed, physics=physics, vector_steps=vector_steps, backend_trials=backend_trials
    )
    publish(report, default_out(out, "env-speed", "env_speed.json"), format_report(report))


if __name__ == "__main__":
    typer.run(command)
