"""The physics environments under gymnasium.vector.AsyncVectorEnv: same seeds, same episodes."""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np

from benchmarks.speed.vector import physics_env_factory, run_single, run_vector


def test_factories_pickle() -> None:
    factory = pickle.loads(pickle.dumps(physics_env_factory("SkillKG/Stir-v0")))
    assert factory.keywords == {"split": "test", "execution": "physics"}


def test_async_vector_env_plays_the_single_envs_episodes() -> None:
    """Two physics sub-environments, seeded 5 and 6, one same-step autoreset step each."""
    vector = run_vector("SkillKG/Stir-v0", workers=2, steps=1, seed=5)
    single = run_single("SkillKG/Stir-v0", workers=2, steps=1, seed=5)
    assert vector["episodes"] == single["episodes"]
    tasks = [run[0]["task"] for run in vector["episodes"]]
    assert all(task.startswith("Stir_") for task in tasks)
    for run in vector["episodes"]:
        assert run[0]["sim_time_s"] > 1.0  # MuJoCo ran in the worker
        reason = run[0]["failure_reason"]  # every step ran: only the end state may fail
        assert reason is None or reason.startswith("goal_not_met: "), reason


def test_next_step_autoreset_of_gymnasium_1() -> None:
    """The default mode: the step after an episode's end resets that sub-environment."""
    envs = gym.vector.AsyncVectorEnv(
        [lambda: gym.make("SkillKG/Pour-v0") for _ in range(2)]  # lambdas: cloudpickle
    )
    try:
        _, infos = envs.reset(seed=[3, 4])
        first = gym.make("SkillKG/Pour-v0")
        _, info = first.reset(seed=4)
        assert infos["task"][1] == info["task"]  # sub-env 1 seeded 4
        _, rewards, terminated, _, step_infos = envs.step(np.array([0, 0]))
        assert terminated.all()
        *_, expected = first.step(0)
        assert step_infos["sequence_correct"][1] == expected["sequence_correct"]
        _, rewards, terminated, _, _ = envs.step(np.array([0, 0]))  # the autoreset step
        assert not terminated.any() and (rewards == 0).all()
    finally:
        envs.close()
