"""The physics executor: the environments' protocol, determinism, instability, step-wise use."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import skillkg_env  # noqa: F401  (registers the SkillKG/* ids)
from kg.makedrink import build_make_drink_kb, ground_truth, load_catalogue
from skillkg_env.execution import (
    Executor,
    ExecutorContext,
    StepwiseExecutor,
    make_executor,
)
from skillkg_env.sim.executor import PhysicsExecutor


@pytest.fixture(scope="module")
def catalogue():
    return load_catalogue()


@pytest.fixture(scope="module")
def context(catalogue):
    return ExecutorContext(catalogue, build_make_drink_kb(catalogue))


def test_it_is_the_registered_physics_backend(context):
    executor = make_executor("physics", context)
    assert isinstance(executor, PhysicsExecutor)
    assert isinstance(executor, Executor)
    assert isinstance(executor, StepwiseExecutor)
    assert executor.render() is None  # nothing to draw before an execution
    executor.close()


def test_ground_truth_of_a_pour_succeeds_with_per_step_outcomes(catalogue, context):
    executor = PhysicsExecutor(context)
    steps = ground_truth(catalogue, "Pour_Tea_a")
    result = executor.execute("Pour_Tea_a.t", steps, seed=1)
    assert result.success, result.failure_reason
    assert result.failure_reason is None and result.unmet_goal == ()
    assert [o.index for o in result.steps] == [0, 1]
    assert all(o.success and o.sim_time_s > 0 for o in result.steps)
    assert result.sim_time_s == pytest.approx(sum(o.sim_time_s for o in result.steps), abs=0.05)
    assert result.wall_time_s > 0
    frame = executor.render()
    assert frame.shape == (480, 640, 3) and frame.dtype == np.uint8 and frame.std() > 5
    executor.close()


def test_same_seed_same_final_state(catalogue, context):
    steps = ground_truth(catalogue, "Pour_Coffee_c")
    finals = []
    for _ in range(2):
        executor = PhysicsExecutor(context)
        result = executor.execute("Pour_Coffee_c.t", steps, seed=7)
        assert executor.random_plans == 0  # every plan came from the deterministic strategies
        finals.append((result.success, executor.world.data.qpos.copy(), result.sim_time_s))
        executor.close()
    assert finals[0][0] == finals[1][0]
    np.testing.assert_array_equal(finals[0][1], finals[1][1])
    assert finals[0][2] == finals[1][2]
    other = PhysicsExecutor(context).execute("Pour_Coffee_c.t", steps, seed=8)
    assert other.sim_time_s != finals[0][2] or other.success != finals[0][0]


def test_a_blow_up_ends_as_unstable_not_as_a_crash(catalogue, context):
    def kick(world):
        world.data.qvel[world.index.dof_adr] = 1e12  # a blow-up MuJoCo detects and resets

    executor = PhysicsExecutor(context, on_world=kick)
    result = executor.execute("Pour_Tea_a.t", ground_truth(catalogue, "Pour_Tea_a"), seed=0)
    assert not result.success
    assert result.failure_reason.startswith("unstable")
    assert result.steps[0].failure_reason.startswith("unstable")
    assert len(result.steps) == 1  # execution stops at the failed step
    executor.close()


def test_begin_and_step_run_one_primitive_at_a_time(catalogue, context):
    executor = PhysicsExecutor(context)
    executor.begin("Pour_Tea_a.t", seed=2)
    first, second = ground_truth(catalogue, "Pour_Tea_a")
    outcome = executor.step(second)  # place before pick: nothing is held
    assert not outcome.success and outcome.failure_reason.startswith("not_holding")
    assert executor.step(first).success
    assert executor.step(second).success
    assert executor.check().satisfied
    with pytest.raises(RuntimeError, match="begin"):
        PhysicsExecutor(context).step(first)
    executor.close()


def test_template_env_executes_in_physics():
    env = gym.make("SkillKG/Pour-v0", execution="physics")
    try:
        env.reset(seed=0, options={"task": "Pour_Coffee_c"})  # a bag: the tea-bag prior fits
        action = env.unwrapped.candidate_names.index("Pour_Tea_a")
        _, reward, terminated, _, info = env.step(action)
        assert terminated
        assert info["execution_success"] and info["failure_reason"] is None
        assert info["sim_time_s"] > 0
        assert [o["success"] for o in info["step_outcomes"]] == [True, True]
        assert reward > 0
    finally:
        env.close()


def test_primitive_env_steps_in_physics():
    env = gym.make("SkillKG/MakeDrinkPrimitives-v0", execution="physics")
    try:
        _, info = env.reset(seed=0, options={"task": "Pour_Tea_a"})
        for action in info["expert_actions"]:
            _, _, terminated, _, info = env.step(np.array(action))
            assert info["valid"], info["failure_reason"]
        assert terminated and info["is_success"]
    finally:
        env.close()
