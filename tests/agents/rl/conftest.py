"""Fixtures of the RL tests: real observations of the template-selection environment."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3.common.preprocessing import preprocess_obs

import skillkg_env  # noqa: F401 - registers the ids

TEMPLATE_ENV = "SkillKG/AllTasks-v0"


def make_template_env(split: str = "train") -> gym.Env:
    return gym.make(TEMPLATE_ENV, split=split)


def stack(observations: list[dict[str, np.ndarray]]) -> dict[str, torch.Tensor]:
    return {k: torch.as_tensor(np.stack([o[k] for o in observations])) for k in observations[0]}


@pytest.fixture(scope="session")
def template_env() -> gym.Env:
    return make_template_env("test")


@pytest.fixture(scope="session")
def raw_observations() -> list[dict[str, np.ndarray]]:
    """One observation per task: the 9 priors, then the 27 test tasks."""
    out = []
    for split in ("train", "test"):
        env = make_template_env(split)
        out += [env.reset(options={"task": t})[0] for t in env.unwrapped.task_names]
        env.close()
    return out


@pytest.fixture(scope="session")
def observation_batch(raw_observations, template_env) -> dict[str, torch.Tensor]:
    """The observations as SB3 hands them to a features extractor (float tensors)."""
    return preprocess_obs(stack(raw_observations), template_env.observation_space)
