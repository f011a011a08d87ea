"""Shared pieces of the RL-baseline drivers: execution checks, evaluation, aggregation."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol

import gymnasium as gym

from agents.rl import run_episodes, summarise_episodes
from skillkg_env.execution import resolve_factory


class HasExecutions(Protocol):
    """A config naming the execution backends of the evaluation."""

    eval_executions: tuple[str, ...]


def execution_unavailable(name: str) -> str | None:
    """Why ``name`` cannot be used here (``None``: it can)."""
    try:
        resolve_factory(name)
    except Exception as error:  # ExecutionUnavailableError, ValueError
        return str(error)
    return None


def brief(summary: dict[str, Any]) -> dict[str, Any]:
    """A summary without its episode list, with each task's choice in trial 0 instead."""
    data = {k: v for k, v in summary.items() if k != "episodes"}
    data["choices"] = {
        e["task"]: e["chosen"] for e in summary["episodes"] if e["trial"] == 0 and e["chosen"]
    }
    return data


def evaluate_on(
    predict: Callable[[Any], Any], env_fn: Callable[[], gym.Env], trials: int, seed: int
) -> dict[str, Any]:
    """Play every task of a fresh ``env_fn()`` once per trial; the :func:`brief` summary."""
    env = env_fn()
    try:
        tasks = env.unwrapped.task_names
        return brief(summarise_episodes(run_episodes(predict, env, tasks, trials, seed)))
    finally:
        env.close()


def over_executions(
    config: HasExecutions, evaluate: Callable[[str], dict[str, Any]]
) -> dict[str, Any]:
    """``evaluate(execution)`` for each backend of the config, or why it was skipped.

    Returns:
        Per execution: ``{"status": "done", **result}`` or ``{"status": "skipped", "reason"}``.
    """
    results: dict[str, Any] = {}
    for execution in config.eval_executions:
        reason = execution_unavailable(execution)
        if reason is None:
            try:
                results[execution] = {"status": "done", **evaluate(execution)}
                continue
            except Exception as error:  # a backend failing to build is reported, not fatal
                reason = f"{type(error).__name__}: {error}"
        results[execution] = {"status": "skipped", "reason": reason}
    return results
