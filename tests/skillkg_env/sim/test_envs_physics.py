"""The registered environments with ``execution="physics"``: conformance and determinism."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium.utils.env_checker import check_env, data_equivalence
from gymnasium.wrappers import RecordVideo

import skillkg_env  # noqa: F401
from skillkg_env.sim.motion.errors import REASONS


def _right_and_wrong(env: gym.Env, task: str) -> tuple[int, int]:
    """The first prior whose transfer is the task's ground truth, and the first that is not."""
    correct = env.unwrapped.correct_actions(task)
    wrong = next(a for a in range(int(env.action_space.n)) if a not in correct)
    return correct[0], wrong


def test_gymnasium_check_env_in_physics() -> None:
    env = gym.make("SkillKG/Stir-v0", execution="physics", render_mode="rgb_array")
    try:
        check_env(env.unwrapped, skip_render_check=True)
    finally:
        env.close()


def test_same_seed_same_physics_episode() -> None:
    infos = []
    for _ in range(2):
        env = gym.make("SkillKG/Stir-v0", execution="physics")
        obs, _ = env.reset(seed=3, options={"task": "Stir_Milk_d"})
        _, reward, _, _, info = env.step(1)
        infos.append((obs, reward, info))
        env.close()
    assert data_equivalence(infos[0], infos[1])
    assert infos[0][2]["sim_time_s"] > 1.0


def test_a_wrong_prior_fails_in_physics_and_the_right_one_succeeds() -> None:
    env = gym.make("SkillKG/Pour-v0", execution="physics")
    right, wrong = _right_and_wrong(env, "Pour_Tea_e")
    try:
        env.reset(seed=0, options={"task": "Pour_Tea_e"})
        *_, good = env.step(right)
        env.reset(seed=0, options={"task": "Pour_Tea_e"})
        *_, bad = env.step(wrong)
    finally:
        env.close()
    assert good["execution_success"] and good["sequence_correct"], good["failure_reason"]
    assert not bad["sequence_correct"] and not bad["execution_success"]
    kind = bad["failure_reason"].split(":", 1)[0]
    assert kind in {*REASONS, "goal_not_met", "invalid_step", "unknown_action"}


def test_record_video_of_a_physics_episode(tmp_path: Path) -> None:
    env = gym.make("SkillKG/Stir-v0", execution="physics", render_mode="rgb_array")
    env = RecordVideo(env, str(tmp_path), episode_trigger=lambda _: True, disable_logger=True)
    env.reset(seed=0, options={"task": "Stir_Milk_d"})
    frame = env.unwrapped.render()
    assert isinstance(frame, np.ndarray) and frame.ndim == 3 and frame.shape[2] == 3
    env.step(1)
    env.close()
    assert list(tmp_path.glob("*.mp4"))
