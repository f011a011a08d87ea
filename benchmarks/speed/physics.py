"""Physics part of the environment-speed benchmark: stepping, IK, planning, full executions.

Figures, all on one core (CPU time, so a shared machine inflates only the wall times):

* **Physics steps/s**: raw ``mujoco.mj_step`` on a task's world at rest (objects and particles
  asleep), the same model with everything awake (sleeping disabled), and the steps/s reached
  inside full executions (all the simulation's own work per step: tracking, contact checks,
  the goal trace).
* **IK**: time per query (median, p90) and solved rate, for the primitives' grasp poses of
  every object over seeded worlds.
* **Planning**: time per joint-space query (median, p90) and solved rate, home to each grasp's
  pre-grasp pose (the deterministic strategies first, RRTConnect when they fail).
* **Full executions**: wall and CPU time of one ground-truth execution per task type.

Goals: >= :data:`GOAL_STEPS_PER_S` steps/s, planning median <= :data:`GOAL_PLAN_MS`,
a full make-drink execution <= :data:`GOAL_MAKE_S` on one core. :mod:`benchmarks.speed.env`
calls :func:`run_benchmark`; run it alone with ``skillkg bench physics-speed`` (or
``python -m benchmarks.speed.physics``).
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Annotated

import typer

from benchmarks.common.cli import publish
from benchmarks.common.runs import default_out

GOAL_STEPS_PER_S = 10_000.0
GOAL_PLAN_MS = 5.0
GOAL_MAKE_S = 5.0
#: The task of each task type whose ground truth is timed (and whose worlds IK is timed on).
TASKS = {"Pour_Drink": "Pour_Coffee_e", "Stir_Drink": "Stir_Milk_a", "Make_Drink": "Make_Coffee_a"}
#: ``--quick``: the make-drink task alone, one IK world, a short stepping run.
QUICK = {"tasks": {"Make_Drink": "Make_Coffee_a"}, "ik_seeds": (0,), "steps": 500}


def _stats(values: Sequence[float], scale: float = 1.0) -> dict[str, float]:
    import numpy as np

    array = np.asarray(values, dtype=float) * scale
    if array.size == 0:
        return {"n": 0, "median": float("nan"), "p90": float("nan")}
    return {
        "n": int(array.size),
        "median": round(float(np.median(array)), 3),
        "p90": round(float(np.percentile(array, 90)), 3),
    }


def time_stepping(task: str = "Make_Coffee_a", steps: int = 3000) -> dict[str, float]:
    """Raw ``mj_step`` rates on a task's world: at rest (asleep) and all awake."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    import mujoco

    from kg.makedrink import load_catalogue
    from skillkg_env.sim.world import build_world

    world = build_world(load_catalogue(), task, seed=0)
    model, data = world.model, world.data
    out = {}
    for label, sleeping in (("asleep", True), ("awake", False)):
        if not sleeping:
            model.opt.enableflags &= ~int(mujoco.mjtEnableBit.mjENBL_SLEEP)
        mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
        mujoco.mj_forward(model, data)
        start = time.process_time()
        for _ in range(steps):
            mujoco.mj_step(model, data)
        out[f"raw_{label}_steps_per_s"] = round(steps / (time.process_time() - start))
    out["nbody"] = int(model.nbody)
    out["nv"] = int(model.nv)
    return out


def time_ik_and_planning(
    seeds: Sequence[int] = (0, 1, 2), tasks: Mapping[str, str] = TASKS
) -> dict[str, object]:
    """IK and planning queries of the primitives' grasp poses over seeded worlds."""
    import numpy as np

    from kg.makedrink import load_catalogue
    from skillkg_env.sim.motion import PrimitiveError, Robot
    from skillkg_env.sim.primitives.geometry import grasps
    from skillkg_env.sim.world import build_world

    catalogue = load_catalogue()
    ik_times, ik_ok, plan_times, plan_ok, random = [], [], [], [], 0
    for task in tasks.values():
        for seed in seeds:
            world = build_world(catalogue, task, seed=seed)
            robot = Robot(world)
            checker = robot.paths.checker(robot.paths.transit_config())
            for name in world.objects:
                for grasp in grasps(world, name)[:1]:
                    target = grasp.point + grasp.retreat * 0.12
                    start = time.process_time()
                    result = robot.ik.solve(
                        target, grasp.quat, data=world.data, is_valid=checker.is_valid
                    )
                    ik_times.append(time.process_time() - start)
                    ik_ok.append(result.success)
                    if not result.success:
                        continue
                    before = robot.random_plans
                    start = time.process_time()
                    try:
                        robot.paths.plan(result.qpos, "benchmark", checker)
                        plan_ok.append(True)
                    except PrimitiveError:
                        plan_ok.append(False)
                    plan_times.append(time.process_time() - start)
                    random += robot.random_plans - before
    return {
        "ik_ms": _stats(ik_times, 1000.0),
        "ik_solved_rate": round(float(np.mean(ik_ok)), 3),
        "planning_ms": _stats(plan_times, 1000.0),
        "planning_solved_rate": round(float(np.mean(plan_ok)), 3),
        "planning_rrt_queries": random,
    }


def time_executions(
    seed: int = 0, tasks: Mapping[str, str] = TASKS
) -> dict[str, dict[str, object]]:
    """One ground-truth execution per task type: wall and CPU time, steps/s inside it."""
    from kg.makedrink import ground_truth, load_catalogue
    from skillkg_env.execution import ExecutorContext
    from skillkg_env.sim.executor import PhysicsExecutor

    catalogue = load_catalogue()
    executor = PhysicsExecutor(ExecutorContext(catalogue, None))
    out = {}
    for task_type, task in tasks.items():
        cpu = time.process_time()
        result = executor.execute(task, ground_truth(catalogue, task), seed=seed)
        cpu = time.process_time() - cpu
        steps = result.sim_time_s / executor.world.model.opt.timestep
        out[task_type] = {
            "task": task,
            "success": result.success,
            "failure_reason": result.failure_reason,
            "sim_time_s": round(result.sim_time_s, 2),
            "wall_time_s": round(result.wall_time_s, 2),
            "cpu_time_s": round(cpu, 2),
            "steps_per_s_in_execution": round(steps / cpu),
        }
    executor.close()
    return out


def run_benchmark(
    seed: int = 0,
    tasks: Mapping[str, str] = TASKS,
    ik_seeds: Sequence[int] = (0, 1, 2),
    steps: int = 3000,
) -> dict[str, object]:
    """Every figure of the module docstring.

    Args:
        seed: Seed of the worlds of the full executions.
        tasks: Task type -> the task whose ground truth runs (IK is timed on their worlds).
        ik_seeds: Seeds of the worlds IK and planning are timed on.
        steps: ``mj_step`` calls per stepping rate.
    """
    from benchmarks.common.machine import machine_info

    executions = time_executions(seed, tasks)
    make = executions.get("Make_Drink")
    planning = time_ik_and_planning(ik_seeds, tasks)
    stepping = time_stepping(steps=steps)
    return {
        "benchmark": "physics_speed",
        "machine": machine_info(),
        "workload": {"tasks": dict(tasks), "ik_seeds": list(ik_seeds), "steps": steps},
        "stepping": stepping,
        "ik_and_planning": planning,
        "executions": executions,
        "goals": {
            "steps_per_s": GOAL_STEPS_PER_S,
            "planning_median_ms": GOAL_PLAN_MS,
            "make_drink_s": GOAL_MAKE_S,
        },
        "goals_met": {
            "raw_steps_per_s_at_rest": stepping["raw_asleep_steps_per_s"] >= GOAL_STEPS_PER_S,
            "steps_per_s_in_execution": min(
                e["steps_per_s_in_execution"] for e in executions.values()
            )
            >= GOAL_STEPS_PER_S,
            "planning_median": planning["planning_ms"]["median"] <= GOAL_PLAN_MS,
            "make_drink_cpu": None if make is None else make["cpu_time_s"] <= GOAL_MAKE_S,
            "make_drink_wall": None if make is None else make["wall_time_s"] <= GOAL_MAKE_S,
        },
    }


def format_report(report: dict[str, object]) -> str:
    """A Markdown summary."""
    stepping = report["stepping"]
    planning = report["ik_and_planning"]
    met = report["goals_met"]

    def mark(ok: bool | None) -> str:
        return "not measured" if ok is None else "met" if ok else "NOT met"

    lines = [
        "| figure | value | goal |",
        "|---|---:|---|",
        f"| mj_step, world at rest (asleep) | {stepping['raw_asleep_steps_per_s']} steps/s | "
        f">= {GOAL_STEPS_PER_S:.0f} ({mark(met['raw_steps_per_s_at_rest'])}) |",
        f"| mj_step, everything awake | {stepping['raw_awake_steps_per_s']} steps/s | - |",
        f"| IK per query (median / p90) | {planning['ik_ms']['median']} / "
        f"{planning['ik_ms']['p90']} ms, solved {planning['ik_solved_rate']:.0%} | - |",
        f"| planning per query (median / p90) | {planning['planning_ms']['median']} / "
        f"{planning['planning_ms']['p90']} ms, solved {planning['planning_solved_rate']:.0%} | "
        f"<= {GOAL_PLAN_MS} ms ({mark(met['planning_median'])}) |",
        "",
        "| task type | task | success | sim s | wall s | CPU s | steps/s |",
        "|---|---|---|---:|---:|---:|---:|",
    ]
    for task_type, row in report["executions"].items():  # type: ignore[union-attr]
        lines.append(
            f"| {task_type} | {row['task']} | {row['success']} | {row['sim_time_s']} | "
            f"{row['wall_time_s']} | {row['cpu_time_s']} | {row['steps_per_s_in_execution']} |"
        )
    lines += [
        "",
        f"make-drink execution <= {GOAL_MAKE_S} s: CPU {mark(met['make_drink_cpu'])}, "
        f"wall {mark(met['make_drink_wall'])}; steps/s inside executions >= "
        f"{GOAL_STEPS_PER_S:.0f}: {mark(met['steps_per_s_in_execution'])}",
    ]
    return "\n".join(lines)


def command(
    seed: Annotated[int, typer.Option(help="Seed of the worlds of the full executions.")] = 0,
    quick: Annotated[
        bool, typer.Option(help="Make-drink only, one IK world, 500 steps (a smoke test).")
    ] = False,
    out: Annotated[
        Path | None,
        typer.Option(help="JSON report (.md beside); default: a new run directory under runs/."),
    ] = None,
) -> None:
    """The simulation's speed: mj_step rates, IK and planning times, full executions."""
    report = run_benchmark(seed, **QUICK) if quick else run_benchmark(seed)  # type: ignore[arg-type]
    publish(report, default_out(out, "physics-speed", "physics_speed.json"), format_report(report))


if __name__ == "__main__":
    typer.run(command)
