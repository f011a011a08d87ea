"""Environment speed: episodes per second of the registered environments.

Symbolic execution (the knowledge's pre- and postconditions) is timed for every registered
id through ``gym.make``, wrappers included, with seeded random actions on one thread. Physics
execution: one episode per template-selection id (the first test task of the id, the prior
whose transfer is the ground truth) timed through ``gym.make(..., execution="physics")``, and
the simulation's own figures (:mod:`benchmarks.speed.physics`: MuJoCo steps/s beside raw
``mj_step``, IK and planning time, one full execution per task type).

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
    episodes: int = 2000, seed: int = 0, physics: bool = True, quick_physics: bool = False
) -> dict[str, object]:
    """Time every registered id in symbolic mode (and the physics figures).

    Args:
        episodes: Symbolic episodes per template environment (primitives: a twentieth).
        seed: Seed of the episodes, actions and worlds.
        physics: Also time physics episodes and the simulation.
        quick_physics: The simulation's figures on a small workload
            (:data:`benchmarks.speed.physics.QUICK`).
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
        "physics": _physics(seed, quick_physics) if physics else "skipped (--no-physics)",
    }


def _physics(seed: int, quick: bool) -> dict[str, object]:
    from benchmarks.speed import physics as physics_speed

    template_ids = [i for i in registered_ids() if "Primitives" not in i and "AllTasks" not in i]
    return {
        "episodes": {env_id: time_physics_episode(env_id, seed) for env_id in template_ids},
        "simulation": physics_speed.run_benchmark(seed, **(physics_speed.QUICK if quick else {})),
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
    return "\n".join(lines)


def command(
    episodes: Annotated[
        int, typer.Option(min=1, help="Symbolic episodes per template env (primitives: /20).")
    ] = 2000,
    seed: Annotated[int, typer.Option(help="Seed of the episodes and actions.")] = 0,
    physics: Annotated[
        bool, typer.Option("--physics/--no-physics", help="Also time physics (MuJoCo).")
    ] = True,
    out: Annotated[
        Path | None,
        typer.Option(help="JSON report (.md beside); default: a new run directory under runs/."),
    ] = None,
) -> None:
    """Episodes per second of every registered environment (symbolic, and physics)."""
    report = run_benchmark(episodes, seed, physics=physics)
    publish(report, default_out(out, "env-speed", "env_speed.json"), format_report(report))


if __name__ == "__main__":
    typer.run(command)
