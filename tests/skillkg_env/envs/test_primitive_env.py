"""The primitive-level env: expert sequences, invalid actions, masks, the time limit."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from kg.makedrink import ground_truth
from skillkg_env.options import OptionError
from tests.skillkg_env.envs.conftest import PRIMITIVE_ID

STATE_KEYS = ("at", "holding", "contains", "mixed", "affordances")


def _state(obs: dict) -> dict:
    return {key: obs[key].copy() for key in STATE_KEYS}


def test_the_expert_actions_make_every_drink(catalogue) -> None:
    env = gym.make(PRIMITIVE_ID)
    tasks = env.unwrapped.task_names
    assert len(tasks) == 36  # split="all" by default
    for task in tasks:
        _, info = env.reset(seed=0, options={"task": task})
        expert = info["expert_actions"]
        assert len(expert) == len(ground_truth(catalogue, task))
        for position, action in enumerate(expert):
            flat = np.ravel_multi_index(action, env.action_space.nvec)
            assert info["action_mask"][flat] == 1
            _, reward, terminated, truncated, info = env.step(np.array(action))
            assert info["valid"] and not truncated
            assert terminated == (position == len(expert) - 1), (task, position)
        assert info["is_success"] and info["goal_unmet"] == []
        assert reward == pytest.approx(1.0 - 0.01)
        assert reward == pytest.approx(sum(info["reward_terms"].values()))


def test_an_invalid_action_is_penalised_and_changes_nothing() -> None:
    env = gym.make(PRIMITIVE_ID)
    obs, _ = env.reset(seed=0, options={"task": "Make_Coffee_a"})
    pour_cup_into_cup = np.array([2, 0, 4])
    obs2, reward, terminated, _, info = env.step(pour_cup_into_cup)
    assert not info["valid"] and not terminated
    assert info["failure_reason"] == "precondition_failed: holding(?object)"
    assert info["action"] == "pour(ur5.i, cup.o, into cup.o)"
    assert reward == pytest.approx(-0.11)
    assert info["reward_terms"] == {"goal_reached": 0.0, "invalid_action": -0.1, "step": -0.01}
    for key in STATE_KEYS:
        np.testing.assert_array_equal(obs[key], obs2[key])


def test_the_mask_marks_exactly_the_valid_actions() -> None:
    env = gym.make(PRIMITIVE_ID).unwrapped
    nvec = env.action_space.nvec
    for prefix in (0, 2):
        _, info = env.reset(options={"task": "Stir_Tea_c"})
        expert = info["expert_actions"]
        for action in expert[:prefix]:
            env.step(np.array(action))
        mask = env.action_mask()
        assert 0 < mask.sum() < mask.size
        for flat in range(mask.size):
            env.reset(options={"task": "Stir_Tea_c"})
            for action in expert[:prefix]:
                env.step(np.array(action))
            _, _, _, _, info = env.step(np.array(np.unravel_index(flat, nvec)))
            assert info["valid"] == bool(mask[flat]), (prefix, np.unravel_index(flat, nvec))


def test_the_state_arrays() -> None:
    env = gym.make(PRIMITIVE_ID)
    obs, info = env.reset(seed=0, options={"task": "Pour_Coffee_a"})
    # object slots: cup, kettle, spoon, coffee_a; targets: 4 areas, then the object slots
    assert obs["at"][0].tolist() == [1, 0, 0, 0, 0, 0, 0, 0]  # cup on the production area
    assert obs["at"][3].tolist() == [0, 1, 0, 0, 0, 0, 0, 0]  # beverage on material area 1
    assert obs["contains"].tolist() == [[0, 0], [1, 0], [0, 0], [0, 1]]  # water, beverage
    assert not obs["holding"].any() and not obs["mixed"].any()
    obs, *_ = env.step(np.array(info["expert_actions"][0]))  # pick the spoon
    assert obs["holding"].tolist() == [0, 0, 1, 0] and not obs["at"][2].any()


def test_the_time_limit_truncates() -> None:
    env = gym.make(PRIMITIVE_ID)
    env.reset(seed=0)
    for step in range(50):
        _, _, terminated, truncated, _ = env.step(np.array([2, 0, 4]))
        assert not terminated and truncated == (step == 49)


def test_bad_actions_are_clear_errors() -> None:
    env = gym.make(PRIMITIVE_ID).unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"out of range for MultiDiscrete\(\[7, 4, 8\]\)"):
        env.step(np.array([7, 0, 0]))
    with pytest.raises(ValueError, match="primitives: 0=pick, 1=place"):
        env.step([0, -1, 0])
    with pytest.raises(ValueError, match="must be 3 integers"):
        env.step(3)
    with pytest.raises(ValueError, match="must be 3 integers"):
        env.step(np.array([0.0, 1.0, 2.0]))


def test_log_instances_is_refused() -> None:
    with pytest.raises(OptionError, match="log_instances=True is not supported"):
        gym.make(PRIMITIVE_ID, log_instances=True)


def test_graph_mode_keeps_the_state_keys() -> None:
    env = gym.make(PRIMITIVE_ID, obs_mode="graph")
    obs, _ = env.reset(seed=0)
    assert isinstance(obs["graph"], gym.spaces.GraphInstance)
    assert set(obs) == {"graph", *STATE_KEYS}
    assert obs in env.observation_space
