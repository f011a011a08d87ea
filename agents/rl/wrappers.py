"""Gymnasium wrappers for the RL baselines (they take an environment object, of any id)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

__all__ = ["FlatActionMask"]


class FlatActionMask(gym.Wrapper):
    """``MultiDiscrete`` actions as one ``Discrete``, with the env's action mask in the observation.

    For an environment that reports a flat validity mask in ``info["action_mask"]`` (index
    ``ravel_multi_index(action, nvec)``, as ``SkillKG/MakeDrinkPrimitives-v0`` does), the
    wrapped env takes ``Discrete(prod(nvec))`` actions and adds the key ``action_mask``
    (``MultiBinary(prod(nvec))``) to its ``Dict`` observation, so that
    :class:`agents.rl.policies.MaskedActorCriticPolicy` can mask with it.

    Args:
        env: The environment (``MultiDiscrete`` actions, ``Dict`` observations).

    Raises:
        TypeError: If the spaces are not ``MultiDiscrete`` and ``Dict``.
    """

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        if not isinstance(env.action_space, spaces.MultiDiscrete):
            raise TypeError(f"FlatActionMask needs MultiDiscrete actions, got {env.action_space}")
        if not isinstance(env.observation_space, spaces.Dict):
            raise TypeError(
                f"FlatActionMask needs Dict observations (obs_mode='dict'), got "
                f"{type(env.observation_space).__name__}"
            )
        self.nvec = env.action_space.nvec.astype(np.int64)
        n = int(np.prod(self.nvec))
        self.action_space = spaces.Discrete(n)
        self.observation_space = spaces.Dict(
            {**env.observation_space.spaces, "action_mask": spaces.MultiBinary(n)}
        )

    def _with_mask(self, obs: dict[str, Any], info: dict[str, Any]) -> dict[str, Any]:
        if "action_mask" not in info:
            raise KeyError("FlatActionMask: the environment put no 'action_mask' in info")
        return {**obs, "action_mask": np.asarray(info["action_mask"], np.int8)}

    def reset(self, **kwargs: Any) -> tuple[dict[str, Any], dict[str, Any]]:
        """Reset the env and add the mask."""
        obs, info = self.env.reset(**kwargs)
        return self._with_mask(obs, info), info

    def step(self, action: Any) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        """Unravel the flat action, step, and add the mask."""
        flat = int(np.asarray(action).reshape(()))
        multi = np.array(np.unravel_index(flat, tuple(self.nvec)), dtype=np.int64)
        obs, reward, terminated, truncated, info = self.env.step(multi)
        return self._with_mask(obs, info), float(reward), terminated, truncated, info
