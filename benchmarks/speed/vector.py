"""Physics episodes per second: one environment beside ``gymnasium.vector.AsyncVectorEnv``.

The vector environment runs ``workers`` physics environments in their own processes
(picklable factories: :func:`physics_env_factory`), seeded ``seed, seed + 1, ...`` by
``reset(seed=seed)``, with Gymnasium 1.x's ``SAME_STEP`` autoreset: a template-selection
episode is one step, so every ``step`` ends one episode per sub-environment and starts the
next (its task in the step's info). The agent is the oracle (the first prior whose transfer is
the task's ground truth), so every episode runs a full execution in MuJoCo.

The baseline plays exactly the same episodes in one environment, one after the other: for
each sub-environment ``i``, ``reset(seed=seed + i)`` then ``steps`` times ``step`` and
``reset()``, which is what the sub-environment does under ``SAME_STEP``. Both runs must give
the same episodes (task, outcome, failure, simulated time); the figure is the ratio of their
episodes per second, measured in one run.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

import skillkg_env  # noqa: F401 - registers the ids

#: The environment of the figure: make-drink tasks (the longest executions).
VECTOR_ENV_ID = "SkillKG/MakeDrink-v0"
#: Goal of the issue: episodes/s of AsyncVectorEnv with 2 workers over one environment.
GOAL_VECTOR_SPEEDUP = 1.7
#: What is compared between the runs, per episode.
EPISODE_KEYS = ("task", "execution_success", "failure_reason", "sim_time_s")


def physics_env_factory(env_id: str = VECTOR_ENV_ID, **kwargs: Any) -> Callable[[], gym.Env]:
    """A picklable factory of the physics environment (``split="test"``)."""
    return functools.partial(gym.make, env_id, split="test", execution="physics", **kwargs)


class _Oracle:
    """The first prior whose transfer is the task's ground truth (symbolic, cached)."""

    def __init__(self, env_id: str) -> None:
        self._env = gym.make(env_id, split="test", execution="symbolic").unwrapped
        self._memo: dict[str, int] = {}

    def __call__(self, task: str) -> int:
        if task not in self._memo:
            correct = self._env.correct_actions(task)
            self._memo[task] = correct[0] if correct else 0
        return self._memo[task]


def _episode(info: dict[str, Any], task: str) -> dict[str, Any]:
    return {"task": task, **{k: info[k] for k in EPISODE_KEYS if k != "task"}}


def run_single(
    env_id: str = VECTOR_ENV_ID, workers: int = 2, steps: int = 2, seed: int = 0
) -> dict[str, Any]:
    """The vector run's episodes in one environment, in sub-environment order.

    Returns:
        ``episodes`` (one list per sub-environment), ``seconds`` (the episodes' wall time).
    """
    oracle = _Oracle(env_id)
    env = physics_env_factory(env_id)()
    episodes: list[list[dict[str, Any]]] = []
    begin = time.perf_counter()
    for index in range(workers):
        _, info = env.reset(seed=seed + index)
        played = []
        for _ in range(steps):
            task = info["task"]
            *_, step_info = env.step(oracle(task))
            played.append(_episode(step_info, task))
            _, info = env.reset()
        episodes.append(played)
    seconds = time.perf_counter() - begin
    env.close()
    return {"episodes": episodes, "seconds": seconds}


def run_vector(
    env_id: str = VECTOR_ENV_ID, workers: int = 2, steps: int = 2, seed: int = 0
) -> dict[str, Any]:
    """``steps`` steps of an ``AsyncVectorEnv`` of ``workers`` physics environments.

    Returns:
        ``episodes`` (one list per sub-environment), ``seconds`` (from the seeded reset to the
        last step), ``setup_s`` (starting the worker processes).
    """
    oracle = _Oracle(env_id)
    begin = time.perf_counter()
    envs = gym.vector.AsyncVectorEnv(
        [physics_env_factory(env_id) for _ in range(workers)],
        autoreset_mode=gym.vector.AutoresetMode.SAME_STEP,
    )
    setup = time.perf_counter() - begin
    episodes: list[list[dict[str, Any]]] = [[] for _ in range(workers)]
    begin = time.perf_counter()
    try:
        _, infos = envs.reset(seed=seed)
        tasks = [str(t) for t in infos["task"]]
        for _ in range(steps):
            actions = np.array([oracle(task) for task in tasks])
            *_, infos = envs.step(actions)
            final = infos["final_info"]
            for index, task in enumerate(tasks):
                info = {k: final[k][index] for k in EPISODE_KEYS if k != "task"}
                episodes[index].append(_episode(_plain(info), task))
            tasks = [str(t) for t in infos["task"]]  # the next episodes (reset in the step)
    finally:
        seconds = time.perf_counter() - begin
        envs.close()
    return {"episodes": episodes, "seconds": seconds, "setup_s": setup}


def _plain(info: dict[str, Any]) -> dict[str, Any]:
    """Numpy scalars of the vector env's infos as Python values."""
    return {k: v.item() if hasattr(v, "item") else v for k, v in info.items()}


def time_vector(
    env_id: str = VECTOR_ENV_ID, workers: int = 2, steps: int = 2, seed: int = 0
) -> dict[str, Any]:
    """Episodes/s of one environment and of ``AsyncVectorEnv(workers)``, the same episodes.

    Returns:
        Both rates, their ratio (``speedup``), the goal, and whether the episodes agree.
    """
    single = run_single(env_id, workers, steps, seed)
    vector = run_vector(env_id, workers, steps, seed)
    episodes = workers * steps
    single_rate = episodes / single["seconds"]
    vector_rate = episodes / vector["seconds"]
    return {
        "env_id": env_id,
        "workers": workers,
        "episodes": episodes,
        "autoreset_mode": "same-step",
        "single": {"seconds": round(single["seconds"], 2), "episodes_per_s": single_rate},
        "vector": {
            "seconds": round(vector["seconds"], 2),
            "setup_s": round(vector["setup_s"], 2),
            "episodes_per_s": vector_rate,
        },
        "speedup": vector_rate / single_rate,
        "goal_speedup": GOAL_VECTOR_SPEEDUP,
        "goal_met": vector_rate / single_rate >= GOAL_VECTOR_SPEEDUP,
        "same_episodes": single["episodes"] == vector["episodes"],
        "successes": sum(e["execution_success"] for run in single["episodes"] for e in run),
    }
