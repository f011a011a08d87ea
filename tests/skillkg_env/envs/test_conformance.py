"""Conformance of every registered id: env checkers, determinism, vector envs, video."""

from __future__ import annotations

import importlib.util
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env, data_equivalence
from gymnasium.vector import AsyncVectorEnv, SyncVectorEnv
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from tests.skillkg_env.envs.conftest import ENV_IDS, PRIMITIVE_ID

#: SB3's checker recommends flat vectors; our padded graph arrays are 2-D by design.
SB3_SHAPE_WARNING = "unconventional shape"


def test_every_id_is_registered() -> None:
    assert set(ENV_IDS) == {
        "SkillKG/Pour-v0",
        "SkillKG/Stir-v0",
        "SkillKG/MakeDrink-v0",
        "SkillKG/AllTasks-v0",
        "SkillKG/MakeDrinkPrimitives-v0",
    }


@pytest.mark.parametrize("obs_mode", ["dict", "graph"])
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_gymnasium_check_env(env_id: str, obs_mode: str) -> None:
    env = gym.make(env_id, obs_mode=obs_mode, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=False)
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_sb3_check_env(env_id: str) -> None:
    env = gym.make(env_id)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sb3_check_env(env.unwrapped)
    unexpected = [str(w.message) for w in caught if SB3_SHAPE_WARNING not in str(w.message)]
    assert unexpected == []
    env.close()


def _rollout(env_id: str, seed: int, steps: int, obs_mode: str) -> list:
    env = gym.make(env_id, obs_mode=obs_mode)
    env.action_space.seed(seed)
    obs, info = env.reset(seed=seed)
    record = [(obs, info)]
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        record.append((obs, reward, terminated, truncated, info))
        if terminated or truncated:
            obs, info = env.reset()
            record.append((obs, info))
    env.close()
    return record


@pytest.mark.parametrize("obs_mode", ["dict", "graph"])
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_same_seed_same_everything(env_id: str, obs_mode: str) -> None:
    first = _rollout(env_id, 7, 12, obs_mode)
    second = _rollout(env_id, 7, 12, obs_mode)
    assert len(first) == len(second)
    for a, b in zip(first, second, strict=True):
        assert data_equivalence(a, b, exact=True)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_different_seeds_draw_different_tasks(env_id: str) -> None:
    env = gym.make(env_id)
    tasks = {env.reset(seed=seed)[1]["task"] for seed in range(20)}
    assert len(tasks) > 1


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_sync_vector_env(env_id: str) -> None:
    envs = SyncVectorEnv([lambda: gym.make(env_id)] * 2)
    envs.action_space.seed(0)
    obs, _ = envs.reset(seed=0)
    assert obs["node_features"].shape[0] == 2
    for _ in range(3):
        obs, rewards, _, _, _ = envs.step(envs.action_space.sample())
        assert rewards.shape == (2,)
    assert obs in envs.observation_space
    envs.close()


def test_sync_vector_env_graph_mode() -> None:
    envs = SyncVectorEnv([lambda: gym.make("SkillKG/AllTasks-v0", obs_mode="graph")] * 2)
    obs, _ = envs.reset(seed=0)
    assert len(obs) == 2 and obs[0].nodes.ndim == 2
    envs.action_space.seed(0)
    _, rewards, terminated, truncated, infos = envs.step(envs.action_space.sample())
    assert terminated.tolist() == [True, True] and not truncated.any()  # one step per episode
    assert rewards.tolist() == infos["execution_success"].astype(float).tolist()
    envs.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_async_vector_env(env_id: str) -> None:
    envs = AsyncVectorEnv([lambda: gym.make(env_id)] * 2)
    try:
        envs.action_space.seed(0)
        envs.reset(seed=0)
        for _ in range(2):
            _, rewards, _, _, _ = envs.step(envs.action_space.sample())
            assert rewards.shape == (2,)
    finally:
        envs.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_rgb_array_frames(env_id: str) -> None:
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    env.step(env.action_space.sample())
    assert env.render().shape == first.shape
    env.reset(seed=0)
    assert np.array_equal(env.render(), first)  # deterministic


@pytest.mark.skipif(importlib.util.find_spec("moviepy") is None, reason="moviepy not installed")
@pytest.mark.parametrize("env_id", ["SkillKG/AllTasks-v0", PRIMITIVE_ID])
def test_record_video(env_id: str, tmp_path) -> None:
    env = gym.wrappers.RecordVideo(
        gym.make(env_id, render_mode="rgb_array"), str(tmp_path), episode_trigger=lambda e: True
    )
    env.reset(seed=0)
    for _ in range(3):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    env.close()
    assert list(tmp_path.glob("*.mp4"))


@pytest.mark.parametrize("env_id", ["SkillKG/AllTasks-v0", PRIMITIVE_ID])
def test_frames_make_a_video_with_imageio(env_id: str, tmp_path) -> None:
    """Without moviepy (RecordVideo's dependency), frames are written with imageio-ffmpeg."""
    imageio = pytest.importorskip("imageio")
    pytest.importorskip("imageio_ffmpeg")
    env = gym.wrappers.RenderCollection(gym.make(env_id, render_mode="rgb_array"))
    env.reset(seed=0)
    for _ in range(4):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    frames = env.render()
    path = tmp_path / "episode.mp4"
    imageio.mimwrite(path, frames, fps=4, macro_block_size=16)
    assert path.stat().st_size > 0
    assert len(imageio.mimread(path)) == len(frames)


@pytest.mark.parametrize("env_id", ["SkillKG/AllTasks-v0", PRIMITIVE_ID])
def test_sb3_multi_input_policy_runs(env_id: str) -> None:
    torch = pytest.importorskip("torch")
    from stable_baselines3 import PPO

    torch.set_num_threads(1)
    model = PPO("MultiInputPolicy", gym.make(env_id), n_steps=16, batch_size=16, n_epochs=1, seed=0)
    model.learn(total_timesteps=32)
    env = gym.make(env_id)
    first, _ = env.reset(seed=0, options={"task": "Pour_Coffee_e"})
    second, _ = env.reset(seed=0, options={"task": "Make_Tea_b"})
    # The policy reads the observation: two tasks' observations get different values.
    values = [
        model.policy.predict_values(model.policy.obs_to_tensor(o)[0]).item()
        for o in (first, second)
    ]
    assert values[0] != values[1]
    action, _ = model.predict(first, deterministic=True)
    assert np.array_equal(action, model.predict(first, deterministic=True)[0])
