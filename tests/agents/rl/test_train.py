from __future__ import annotations

import csv

import gymnasium as gym
import numpy as np
import pytest

import skillkg_env  # noqa: F401 - registers the ids
from agents.rl.train import (
    DQNConfig,
    ExtractorConfig,
    PPOConfig,
    load_model,
    run_name,
    train_dqn,
    train_ppo,
)


def env_fn() -> gym.Env:
    return gym.make("SkillKG/AllTasks-v0", split="train")


TINY_PPO = PPOConfig(
    total_timesteps=128, n_envs=4, n_steps=32, batch_size=64, n_epochs=2,
    extractor=ExtractorConfig(hidden=8, node_id_dim=4),
)  # fmt: skip


def predictions(model, observations) -> list[int]:
    return [int(model.predict(o, deterministic=True)[0]) for o in observations]


def test_train_ppo_saves_and_reloads(tmp_path, raw_observations):
    result = train_ppo(env_fn, TINY_PPO, seed=0, out_dir=tmp_path)
    assert result.run_name == "SkillKG-AllTasks-v0__ppo-gnn__0"
    assert result.timesteps == 128 and result.train_seconds > 0
    with open(result.curve_path) as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == len(result.curve) == 128  # one-step episodes
    assert set(rows[0]) == {"timestep", "episode", "reward", "length", "success"}
    assert (tmp_path / result.run_name / "monitor").is_dir()
    reloaded = load_model(result.model_path, "ppo")
    assert predictions(reloaded, raw_observations) == predictions(result.model, raw_observations)
    assert "model" not in result.as_dict()


def test_same_seed_same_run(tmp_path, raw_observations):
    a = train_ppo(env_fn, TINY_PPO, seed=7, out_dir=tmp_path / "a")
    b = train_ppo(env_fn, TINY_PPO, seed=7, out_dir=tmp_path / "b")
    assert a.curve == b.curve
    obs = raw_observations[:9]
    assert predictions(a.model, obs) == predictions(b.model, obs)
    probs_a = a.model.policy.get_distribution(a.model.policy.obs_to_tensor(obs[0])[0])
    probs_b = b.model.policy.get_distribution(b.model.policy.obs_to_tensor(obs[0])[0])
    np.testing.assert_array_equal(
        probs_a.distribution.probs.detach().numpy(), probs_b.distribution.probs.detach().numpy()
    )


@pytest.mark.parametrize("kind", ["mlp", "gnn"])
def test_train_dqn_and_plain_policies(tmp_path, raw_observations, kind):
    config = DQNConfig(
        total_timesteps=96, n_envs=4, learning_starts=32, batch_size=16,
        extractor=ExtractorConfig(kind=kind, hidden=8),
    )  # fmt: skip
    result = train_dqn(env_fn, config, seed=0, out_dir=tmp_path)
    assert result.agent == f"dqn-{kind}"
    reloaded = load_model(result.model_path, "dqn")
    obs = raw_observations[:9]
    assert predictions(reloaded, obs) == predictions(result.model, obs)


def test_gnn_with_plain_mlp_head(tmp_path):
    config = PPOConfig(
        total_timesteps=64, n_envs=2, n_steps=32, batch_size=32, n_epochs=1,
        extractor=ExtractorConfig(head="mlp", hidden=8),
    )  # fmt: skip
    result = train_ppo(env_fn, config, seed=0, out_dir=tmp_path)
    assert result.agent == "ppo-gnn-mlphead"
    assert type(result.model.policy).__name__ == "MultiInputActorCriticPolicy"


def test_errors_name_the_problem(tmp_path):
    with pytest.raises(ValueError, match="extractor kind"):
        ExtractorConfig(kind="cnn")
    with pytest.raises(ValueError, match="algo="):
        load_model(tmp_path / "x.zip", "sac")
    with pytest.raises(FileNotFoundError, match="train_ppo"):
        load_model(tmp_path / "missing.zip", "ppo")


def test_run_name_is_path_safe():
    env = env_fn()
    assert run_name(env, "ppo-mlp", 3) == "SkillKG-AllTasks-v0__ppo-mlp__3"
