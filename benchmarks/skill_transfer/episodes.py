"""The episode runner of the physical skill transfer: one function for every backend.

A job is ``(kind, task, action, seed)``: ``("env", task, action, reset_seed)`` plays one
episode of the physics environment (``reset(seed=reset_seed, options={"task": task})`` then
``step(action)``); ``("script", task, -1, seed)`` executes the task's ground-truth sequence
with the physics executor and trial seed ``seed``. :func:`run_job` plays one job in whatever
process runs it (this one, a pool's, a Ray worker), keeping one environment per process;
:class:`EpisodeQueue` starts each distinct job once on a backend
(:mod:`benchmarks.common.backends`) and gathers the rows in job order.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from functools import partial
from typing import Any

import gymnasium as gym

import skillkg_env  # noqa: F401 - registers the ids
from benchmarks.common.backends import Backend, Batch

ENV_ID = "SkillKG/AllTasks-v0"

Job = tuple[str, str, int, int]  # (kind "env" | "script", task, action, reset/trial seed)
#: This process's physics environment per catalogue file (``None``: the packaged one).
_ENVS: dict[str | None, gym.Env] = {}


def _worker_env(catalogue: str | None = None) -> gym.Env:
    if catalogue not in _ENVS:
        kwargs = {} if catalogue is None else {"catalogue": catalogue}
        _ENVS[catalogue] = gym.make(ENV_ID, split="test", execution="physics", **kwargs)
    return _ENVS[catalogue]


def run_job(job: Job, catalogue: str | None = None) -> dict[str, Any]:
    """Play one physics episode (``"env"``) or one scripted ground truth (``"script"``).

    Args:
        job: ``(kind, task, action, seed)``.
        catalogue: The make-drink catalogue file of the environment (``None``: packaged).
    """
    kind, task, action, seed = job
    begin = time.perf_counter()
    env = _worker_env(catalogue)
    if kind == "script":
        from kg.makedrink import ground_truth

        unwrapped = env.unwrapped
        steps = ground_truth(unwrapped.catalogue, task)
        result = unwrapped.executor.execute(unwrapped.catalogue.template(task).name, steps, seed)
        row = {
            "sequence_correct": True,
            "execution_success": result.success,
            "execution_success_measured": result.success_measured,
            "decided_by": list(result.decided_by),
            "failure_reason": result.failure_reason,
            "sim_time_s": result.sim_time_s,
        }
    else:
        env.reset(seed=seed, options={"task": task})
        *_, info = env.step(action)
        keys = ("sequence_correct", "execution_success", "execution_success_measured")
        row = {k: info[k] for k in (*keys, "decided_by", "failure_reason")}
        row["sim_time_s"] = info["sim_time_s"]
    row["wall_time_s"] = time.perf_counter() - begin
    return row


class EpisodeQueue:
    """The distinct jobs started on a backend so far; each job is started once."""

    def __init__(self, backend: Backend, catalogue: str | None = None) -> None:
        self.backend = backend
        self.catalogue = catalogue
        self.jobs: list[Job] = []
        self._batches: list[tuple[list[Job], Batch]] = []

    def add(self, choices: Sequence[dict[str, Any]], scripts: Sequence[tuple[str, int]]) -> int:
        """Start the episodes of ``choices`` and ``scripts`` not started yet; how many."""
        jobs: set[Job] = {("env", c["template"], c["action"], c["reset_seed"]) for c in choices}
        jobs |= {("script", task, -1, seed) for task, seed in scripts}
        new = sorted(jobs - set(self.jobs))
        self.jobs += new
        play = run_job if self.catalogue is None else partial(run_job, catalogue=self.catalogue)
        self._batches.append((new, self.backend.submit(play, new)))
        return len(new)

    def results(self) -> dict[Job, dict[str, Any]]:
        """Every started job's row (waits for them)."""
        bar = "physics episodes"
        return {
            job: row
            for jobs, batch in self._batches
            for job, row in zip(jobs, batch.results(bar), strict=True)
        }
