from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import PPO

import skillkg_env  # noqa: F401 - registers the ids
from agents.rl.extractor import FeatureLayout
from agents.rl.policies import MASKED_LOGIT, CandidateScorer, MaskedActorCriticPolicy
from agents.rl.wrappers import FlatActionMask

STATE_KEYS = ["task_type", "at", "holding", "contains", "mixed", "affordances"]


def primitive_env(split: str = "train") -> gym.Env:
    env = gym.make("SkillKG/MakeDrinkPrimitives-v0", split=split)
    return FlatActionMask(gym.wrappers.FilterObservation(env, STATE_KEYS))


def test_scorer_masks_absent_candidates():
    torch.manual_seed(0)
    layout = FeatureLayout(hidden=4, n_candidates=3, extra_dim=2)
    scorer = CandidateScorer(layout, hidden=8)
    features = torch.randn(5, layout.features_dim)
    mask = torch.tensor([1.0, 0.0, 1.0])
    features[:, 4 * 4 : 4 * 4 + 3] = mask
    scores = scorer(features)
    assert scores.shape == (5, 3)
    assert (scores[:, 1] == MASKED_LOGIT).all() and (scores[:, [0, 2]] > MASKED_LOGIT).all()


def test_flat_action_mask_matches_the_env_indexing():
    env = primitive_env()
    obs, info = env.reset(seed=0, options={"task": "Pour_Soda_a"})
    assert env.action_space.n == 7 * 4 * 8 and obs["action_mask"].shape == (224,)
    for step, action in enumerate(info["expert_actions"]):
        flat = int(np.ravel_multi_index(action, (7, 4, 8)))
        assert obs["action_mask"][flat] == 1
        obs, _, terminated, _, info = env.step(flat)
        assert info["valid"], (step, action)
    assert terminated


def test_masked_policy_only_takes_valid_actions():
    env = primitive_env()
    model = PPO(MaskedActorCriticPolicy, env, seed=0, n_steps=64, batch_size=64, device="cpu")
    obs, _ = env.reset(seed=1)
    for _ in range(40):
        action, _ = model.predict(obs, deterministic=False)
        assert obs["action_mask"][int(action)] == 1
        obs, _, terminated, truncated, info = env.step(action)
        assert info["valid"]
        if terminated or truncated:
            obs, _ = env.reset()
