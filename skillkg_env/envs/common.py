"""Pieces the environment classes share: reset options, task sampling, instance logging."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from kg.makedrink.model import Template
from kg.store.base import InstanceRecord, KnowledgeBase, PropertyValue
from skillkg_env.execution import ExecutionResult

#: Keys ``reset(options=...)`` accepts.
RESET_OPTIONS: tuple[str, ...] = ("task",)


def choose_task(
    options: Mapping[str, Any] | None,
    pool: Sequence[Template],
    rng: np.random.Generator,
    env_id: str,
    split: str,
) -> Template:
    """The task of a new episode: ``options["task"]`` if given, else drawn from ``pool``.

    Args:
        options: ``reset``'s options (``{"task": "Pour_Coffee_e"}``; ``.t`` may be appended).
        pool: The environment's tasks.
        rng: The environment's ``np_random`` (one draw when no task is given).
        env_id: Named in errors.
        split: Named in errors.

    Raises:
        ValueError: For an unknown option or a task outside ``pool``, listing the valid ones.
    """
    options = options or {}
    if not isinstance(options, Mapping):
        raise ValueError(f"{env_id}: reset options must be a dict, got {type(options).__name__}")
    unknown = sorted(set(options) - set(RESET_OPTIONS))
    if unknown:
        raise ValueError(
            f"{env_id}: unknown reset option(s) {', '.join(map(repr, unknown))}; "
            f"allowed: {', '.join(RESET_OPTIONS)}"
        )
    if options.get("task") is None:
        return pool[int(rng.integers(len(pool)))]
    name = options["task"]
    key = name[:-2] if isinstance(name, str) and name.endswith(".t") else name
    for task in pool:
        if task.key == key:
            return task
    raise ValueError(
        f"{env_id}: unknown task {name!r} for split={split!r}; valid tasks: "
        f"{', '.join(t.key for t in pool)}"
    )


def episode_parameters(
    task: Template, seed: int | None, episode: int, positions: Mapping[str, Sequence[float]]
) -> dict[str, PropertyValue]:
    """The parameters an episode is logged with (``position.<object>`` in m)."""
    params: dict[str, PropertyValue] = {
        "task": task.name,
        "seed": -1 if seed is None else int(seed),
        "episode": int(episode),
    }
    for name, (x, y) in positions.items():
        params[f"position.{name}"] = [float(x), float(y)]
    return params


def log_episode(
    kb: KnowledgeBase,
    template: str,
    parameters: Mapping[str, PropertyValue],
    result: ExecutionResult,
    sequence_correct: bool,
    execution: str,
) -> InstanceRecord:
    """Write one executed episode to the knowledge base's instance layer.

    Args:
        kb: The knowledge base.
        template: The executed (chosen prior) template.
        parameters: From :func:`episode_parameters`.
        result: The execution's outcome.
        sequence_correct: Whether the transferred sequence was the ground truth.
        execution: The backend (``symbolic``/``physics``), stored as a parameter.

    Returns:
        The logged instance (timestamp: now, UTC).
    """
    outcome: dict[str, PropertyValue] = {
        "success": bool(result.success),
        "failure_reason": result.failure_reason or "",
        "sequence_correct": bool(sequence_correct),
        "sim_time_s": float(result.sim_time_s),
    }
    return kb.add_instance(template, {**parameters, "execution": execution}, outcome)
