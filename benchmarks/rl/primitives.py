"""RL baselines on ``SkillKG/MakeDrinkPrimitives-v0``: PPO without and with action masking.

PPO is trained on the 9 prior tasks and evaluated on the 27 test tasks, on the env's symbolic
state keys (:data:`PRIMITIVE_KEYS`; the knowledge-graph arrays are constant within a task and,
flattened unnormalised, only slow an MLP down). SB3's PPO has no action masking and sb3-contrib
is not installed: ``unmasked`` relies on the env's -0.1 invalid-action penalty; ``masked``
flattens the action to ``Discrete(224)``, puts the env's ``info["action_mask"]`` in the
observation (:class:`agents.rl.FlatActionMask`) and masks the logits in the policy
(:class:`agents.rl.MaskedActorCriticPolicy`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path
from typing import Any, Protocol

import gymnasium as gym
import numpy as np
from stable_baselines3.common.utils import set_random_seed

import skillkg_env  # noqa: F401 - registers the ids
from agents.rl import ExtractorConfig, FlatActionMask, PPOConfig, model_predictor, train_ppo
from benchmarks.common.stats import aggregate
from benchmarks.rl import PRIMITIVE_ENV
from benchmarks.rl.common import evaluate_on, over_executions
from benchmarks.rl.config import VARIANTS

#: Observation keys the primitive-level agents see: the symbolic state and the task type.
PRIMITIVE_KEYS: tuple[str, ...] = (
    "task_type", "at", "holding", "contains", "mixed", "affordances", "object_mask",
)  # fmt: skip


class PrimitiveStageConfig(Protocol):
    """The fields of :class:`benchmarks.rl.baselines.RLBaselineConfig` this stage reads."""

    seeds: int
    primitive_variants: tuple[str, ...]
    primitive_timesteps: int
    eval_trials: int
    eval_executions: tuple[str, ...]


def primitive_env_fn(
    split: str, masked: bool, execution: str = "symbolic"
) -> Callable[[], gym.Env]:
    """Factory of the primitive env restricted to :data:`PRIMITIVE_KEYS` (masked: flat actions)."""

    def make() -> gym.Env:
        env = gym.make(PRIMITIVE_ENV, split=split, execution=execution)
        env = gym.wrappers.FilterObservation(env, list(PRIMITIVE_KEYS))
        return FlatActionMask(env) if masked else env

    return make


def _random_primitive_predictor(env_fn: Callable[[], gym.Env], valid_only: bool, seed: int):
    """A seeded random policy (over valid actions with ``valid_only``, via the observed mask)."""
    rng = np.random.default_rng(seed)
    space = env_fn().action_space

    def predict(obs: Any) -> Any:
        if valid_only:
            return int(rng.choice(np.flatnonzero(obs["action_mask"])))
        return rng.integers(space.nvec) if hasattr(space, "nvec") else int(rng.integers(space.n))

    return predict


def run_primitive_stage(
    config: PrimitiveStageConfig, out: Path, progress: Callable[[str], None]
) -> tuple[dict[str, Any], dict[str, list]]:
    """PPO (unmasked / masked) on the primitive env: train on priors, evaluate on tests."""
    agents: dict[str, Any] = {}
    curves: dict[str, list] = {}
    trials = config.eval_trials
    for variant in config.primitive_variants:
        if variant not in VARIANTS:
            raise ValueError(f"unknown primitive variant {variant!r}; use {', '.join(VARIANTS)}")
        masked = variant == "masked"
        ppo = PPOConfig(
            total_timesteps=config.primitive_timesteps,
            extractor=ExtractorConfig(kind="mlp"),
            masked=masked,
            n_steps=128,
            batch_size=256,
            n_epochs=8,
            gamma=0.95,
        )
        runs = []
        for seed in range(config.seeds):
            progress(f"[rl] primitives ppo ({variant}) seed {seed}")
            result = train_ppo(primitive_env_fn("train", masked), ppo, seed, out / "runs")
            model = result.model

            def evaluate(
                ex: str, stochastic: bool = False, s: int = seed, m: Any = model, k: bool = masked
            ) -> dict[str, Any]:
                set_random_seed(s)
                predict = model_predictor(m, deterministic=not stochastic)
                return evaluate_on(predict, primitive_env_fn("test", k, ex), trials, 1000 * (s + 1))

            run = result.as_dict()
            run.pop("curve")
            run["episodes"] = len(result.curve)
            run["train_split"] = evaluate_on(
                model_predictor(model), primitive_env_fn("train", masked), 1, seed
            )
            run["test"] = over_executions(config, evaluate)
            run["test_stochastic"] = over_executions(config, lambda ex: evaluate(ex, True))
            runs.append(run)
            curves.setdefault(result.agent, []).append(result.curve)
        summary: dict[str, Any] = {"train_seconds": aggregate([r["train_seconds"] for r in runs])}
        for key in ("train_split", "test", "test_stochastic"):
            parts = [r[key] if key == "train_split" else r[key]["symbolic"] for r in runs]
            summary[key] = {
                "success_rate": aggregate([p["success_rate"] for p in parts]),
                "invalid_rate": aggregate([p["invalid_rate"] for p in parts]),
                "mean_length": aggregate([p["mean_length"] for p in parts]),
            }
        agents[runs[0]["agent"]] = {
            "variant": variant,
            "config": asdict(ppo),
            "runs": runs,
            "summary": summary,
        }
    reference = {}
    for name, masked in (("random", False), ("random valid", True)):
        predict = _random_primitive_predictor(primitive_env_fn("test", masked), masked, 0)
        ref = evaluate_on(predict, primitive_env_fn("test", masked), trials, 0)
        reference[name] = {k: ref[k] for k in ("success_rate", "invalid_rate", "mean_length")}
    return {"agents": agents, "reference": reference}, curves
