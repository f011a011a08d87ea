"""The physics skill transfer on the process pool beside Ray on the same machine.

The same small skill-transfer workload (:func:`benchmarks.skill_transfer.physics.run_physics`:
agents, test templates, trials) runs twice in one process: on the local process pool and on a
local Ray instance, each with ``workers`` CPUs. The figure is the ratio of their wall times
(Ray's includes starting Ray, which a run on an existing cluster does not pay; it is given
apart), and the two reports must agree in everything but their run fields
(:data:`~benchmarks.skill_transfer.physics.RUN_KEYS`).
"""

from __future__ import annotations

import json
import time
from typing import Any

#: Goal of the issue: Ray's wall time at most this much above the pool's (one machine).
GOAL_RAY_OVERHEAD = 0.15
#: The default workload: one test template per task type, two trials, two agents.
TASKS = ("Pour_Tea_e", "Stir_Milk_d", "Make_Tea_c")
AGENTS = ("pattern", "transe")


def _figures(report: dict[str, Any]) -> str:
    from benchmarks.skill_transfer.physics import RUN_KEYS

    return json.dumps({k: v for k, v in report.items() if k not in RUN_KEYS}, sort_keys=True)


def time_backends(
    workers: int = 2,
    trials: int = 2,
    tasks: tuple[str, ...] = TASKS,
    agents: tuple[str, ...] = AGENTS,
) -> dict[str, Any]:
    """Wall time of the physical skill transfer on the pool and on a local Ray.

    Returns:
        Per backend its wall time (Ray: and its start), the ratio ``ray_over_pool``, the goal,
        whether the figures agree; ``{"status": "skipped ..."}`` without Ray.
    """
    from benchmarks.common.backends import RAY_INSTALL, open_backend, ray_installed
    from benchmarks.skill_transfer.physics import PhysicsConfig, run_physics

    if not ray_installed():
        return {"status": f"skipped: Ray is not installed ({RAY_INSTALL})"}
    config = PhysicsConfig(agents=agents, seeds=1, trials=trials, workers=workers, tasks=tasks)
    runs: dict[str, dict[str, Any]] = {}
    for name in ("pool", "ray"):
        begin = time.perf_counter()
        with open_backend(name, workers) as backend:
            report = run_physics(config, progress=lambda _: None, backend=backend)
        runs[name] = {"report": report, "wall_s": time.perf_counter() - begin}
    pool, ray = runs["pool"], runs["ray"]
    ray_start = float(ray["report"]["timing"]["start_s"])
    ratio = ray["wall_s"] / pool["wall_s"]
    return {
        "status": "done",
        "workers": workers,
        "workload": {
            "agents": list(agents),
            "tasks": list(tasks),
            "trials": trials,
            "distinct_episodes": pool["report"]["timing"]["distinct_episodes"],
        },
        "pool_wall_s": round(pool["wall_s"], 2),
        "ray_wall_s": round(ray["wall_s"], 2),
        "ray_start_s": round(ray_start, 2),
        "ray_over_pool": ratio,
        "ray_over_pool_without_start": (ray["wall_s"] - ray_start) / pool["wall_s"],
        "goal_ray_overhead": GOAL_RAY_OVERHEAD,
        "goal_met": ratio <= 1 + GOAL_RAY_OVERHEAD,
        "same_figures": _figures(pool["report"]) == _figures(ray["report"]),
        "ray": ray["report"]["timing"].get("ray"),
    }
