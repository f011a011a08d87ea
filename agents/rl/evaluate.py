"""Run a policy on given tasks of an environment object, one episode per task and trial.

Works for the one-step template-selection envs (reads ``info["sequence_correct"]``,
``info["chosen_template"]``) and the multi-step primitive env alike: an episode runs until
``terminated`` or ``truncated``, its success is the last step's ``info["is_success"]``. Every
episode is reset with its own seed (``seed + trial * len(tasks) + i``) and
``options={"task": task}``, so the run is reproducible and every task is played once per trial.
"""

from __future__ import annotations

import statistics
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import gymnasium as gym

__all__ = ["Episode", "model_predictor", "run_episodes", "summarise_episodes"]

Predictor = Callable[[Any], Any]


@dataclass(frozen=True)
class Episode:
    """One evaluated episode.

    Attributes:
        task: The task's key (e.g. ``Pour_Coffee_e``).
        task_type: Its task type, where the env reports one.
        trial: The trial index.
        success: ``info["is_success"]`` at the end.
        sequence_correct: ``info["sequence_correct"]`` (template envs), else ``None``.
        chosen: ``info["chosen_template"]`` (template envs), else ``None``.
        length: Steps taken.
        reward: Undiscounted return.
        invalid_steps: Steps with ``info["valid"] == False`` (primitive env).
    """

    task: str
    task_type: str | None
    trial: int
    success: bool
    sequence_correct: bool | None
    chosen: str | None
    length: int
    reward: float
    invalid_steps: int


def model_predictor(model: Any, deterministic: bool = True) -> Predictor:
    """``obs -> action`` from an SB3 model's ``predict``."""

    def predict(obs: Any) -> Any:
        action, _ = model.predict(obs, deterministic=deterministic)
        return action

    return predict


def run_episodes(
    predict: Predictor,
    env: gym.Env,
    tasks: Sequence[str],
    trials: int = 1,
    seed: int = 0,
    max_steps: int = 1000,
) -> list[Episode]:
    """Play each task once per trial.

    Args:
        predict: ``obs -> action``.
        env: The environment (not reset beforehand); it must accept
            ``reset(options={"task": ...})``.
        tasks: Task keys, each played once per trial.
        trials: Number of trials.
        seed: Base seed of the resets.
        max_steps: Safety cap on an episode's length (the registration's time limit normally
            ends it first).

    Returns:
        ``len(tasks) * trials`` episodes, trial-major.
    """
    episodes = []
    for trial in range(trials):
        for i, task in enumerate(tasks):
            obs, info = env.reset(seed=seed + trial * len(tasks) + i, options={"task": task})
            total, steps, invalid, done = 0.0, 0, 0, False
            while not done and steps < max_steps:
                obs, reward, terminated, truncated, info = env.step(predict(obs))
                total += float(reward)
                steps += 1
                invalid += int(info.get("valid", True) is False)
                done = terminated or truncated
            correct = info.get("sequence_correct")
            episodes.append(
                Episode(
                    task=str(info.get("task", task)),
                    task_type=info.get("task_type"),
                    trial=trial,
                    success=bool(info.get("is_success", False)),
                    sequence_correct=None if correct is None else bool(correct),
                    chosen=info.get("chosen_template"),
                    length=steps,
                    reward=round(total, 6),
                    invalid_steps=invalid,
                )
            )
    return episodes


def summarise_episodes(episodes: Sequence[Episode]) -> dict[str, Any]:
    """Rates over the episodes: success (execution accuracy), sequence accuracy, per task type.

    Returns:
        ``n_episodes``, ``success_rate``, ``sequence_accuracy`` (``None`` when the env does not
        judge sequences), ``mean_length``, ``mean_reward``, ``invalid_rate`` (invalid steps /
        steps), ``by_task_type`` (success and sequence accuracy) and ``episodes`` (as dicts).
    """
    if not episodes:
        raise ValueError("no episodes to summarise")
    judged = [e.sequence_correct for e in episodes if e.sequence_correct is not None]
    steps = sum(e.length for e in episodes)
    by_type: dict[str, dict[str, float | None]] = {}
    for task_type in sorted({e.task_type for e in episodes if e.task_type}):
        group = [e for e in episodes if e.task_type == task_type]
        seq = [e.sequence_correct for e in group if e.sequence_correct is not None]
        by_type[task_type] = {
            "success_rate": statistics.fmean(e.success for e in group),
            "sequence_accuracy": statistics.fmean(seq) if seq else None,
        }
    return {
        "n_episodes": len(episodes),
        "success_rate": statistics.fmean(e.success for e in episodes),
        "sequence_accuracy": statistics.fmean(judged) if judged else None,
        "mean_length": statistics.fmean(e.length for e in episodes),
        "mean_reward": statistics.fmean(e.reward for e in episodes),
        "invalid_rate": sum(e.invalid_steps for e in episodes) / steps if steps else 0.0,
        "by_task_type": by_type,
        "episodes": [asdict(e) for e in episodes],
    }
