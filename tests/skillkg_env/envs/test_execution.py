"""The Executor protocol, the backend registry and symbolic execution."""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterator

import gymnasium as gym
import numpy as np
import pytest

from kg.makedrink import build_make_drink_kb, ground_truth
from kg.store.base import ActionStep
from kg.transfer import transfer
from skillkg_env.execution import (
    ExecutionResult,
    ExecutionUnavailableError,
    Executor,
    ExecutorContext,
    StepOutcome,
    StepwiseExecutor,
    SymbolicExecutor,
    available,
    make_executor,
    physics_executor,
    register_executor,
    resolve_factory,
)
from skillkg_env.options import OptionError


@pytest.fixture()
def kb(catalogue):
    return build_make_drink_kb(catalogue)


@pytest.fixture()
def symbolic(catalogue, kb) -> SymbolicExecutor:
    return SymbolicExecutor(ExecutorContext(catalogue, kb))


@pytest.fixture()
def restore_physics() -> Iterator[None]:
    yield
    register_executor("physics")  # the package's own backend again


def test_the_symbolic_executor_implements_both_protocols(symbolic) -> None:
    assert isinstance(symbolic, Executor) and isinstance(symbolic, StepwiseExecutor)


def test_every_ground_truth_succeeds(symbolic, catalogue) -> None:
    for template in catalogue.templates.values():
        result = symbolic.execute(template.name, ground_truth(catalogue, template))
        assert result.success, (template.key, result.failure_reason)
        assert result.failure_reason is None and result.unmet_goal == ()
        assert len(result.steps) == len(ground_truth(catalogue, template))
        assert result.sim_time_s == 0.0 and result.wall_time_s >= 0.0


def test_a_failing_precondition_stops_the_execution(symbolic, kb) -> None:
    steps = transfer(kb, "Make_Coffee_a.t", "Make_Tea_b.t")
    result = symbolic.execute("Make_Tea_b.t", steps)
    assert not result.success
    assert result.failure_reason == "precondition_failed: affords(?object, scoopable)"
    assert [s.success for s in result.steps] == [True, False]
    assert result.steps[1] == StepOutcome(
        1, "scoop(ur5.i, tea_b.o, with spoon.o)", False, result.failure_reason
    )
    assert ("holding", "spoon.o") in result.final_state.facts


def test_other_failure_reasons(symbolic) -> None:
    assert symbolic.execute("Pour_Coffee_e.t", []).failure_reason == (
        "goal_not_met: contains(cup.o, coffee_e.o)"
    )
    odd = ActionStep("fly_AAAAAA.a", "fly.a", "ur5.i", "cup.o", (("to", "kitchen.l"),))
    assert symbolic.execute("Pour_Coffee_e.t", [odd]).failure_reason == "unknown_action: fly.a"
    bad = ActionStep("pick_AAAAAA.a", "pick.a", "ur5.i", "cup.o", (("into", "kitchen.l"),))
    assert symbolic.execute("Pour_Coffee_e.t", [bad]).failure_reason == (
        "invalid_complement: pick takes one of from"
    )


def test_execution_is_deterministic(symbolic, catalogue) -> None:
    steps = ground_truth(catalogue, "Make_Tea_b")
    a, b = symbolic.execute("Make_Tea_b.t", steps, 1), symbolic.execute("Make_Tea_b.t", steps, 2)
    assert (a.success, a.steps, a.final_state) == (b.success, b.steps, b.final_state)


def test_stepwise_execution_leaves_the_state_on_failure(symbolic, catalogue) -> None:
    symbolic.begin("Pour_Coffee_e.t")
    start = symbolic.state
    pour = ground_truth(catalogue, "Pour_Coffee_e")[1]
    outcome = symbolic.step(pour)
    assert not outcome.success and outcome.failure_reason == "precondition_failed: holding(?object)"
    assert symbolic.state == start


def test_a_backend_with_a_missing_dependency_is_reported(restore_physics, catalogue, kb) -> None:
    assert available("physics")  # the MuJoCo backend ships with the package
    assert resolve_factory("physics") is physics_executor
    register_executor("physics", FakePhysics, requires=("mujoco", "no_such_simulator"))
    assert not available("physics")
    with pytest.raises(
        ExecutionUnavailableError,
        match=r"execution='physics' needs no_such_simulator, which is not installed here",
    ):
        make_executor("physics", ExecutorContext(catalogue, kb))
    with pytest.raises(ValueError, match="unknown execution 'real'; environments accept"):
        make_executor("real", ExecutorContext(catalogue, kb))


def test_the_registry_imports_no_simulation_until_physics_is_built() -> None:
    code = (
        "import sys; from skillkg_env.execution import available, make_executor;"
        "assert available('physics');"
        "assert not [m for m in sys.modules if m.startswith(('mujoco', 'skillkg_env.sim'))];"
        "from kg.makedrink import load_catalogue;"
        "from skillkg_env.execution import ExecutorContext;"
        "executor = make_executor('physics', ExecutorContext(load_catalogue(), None));"
        "assert type(executor).__name__ == 'PhysicsExecutor' and 'mujoco' in sys.modules"
    )
    env = {**os.environ, "PYTHONPATH": os.getcwd()}
    subprocess.run([sys.executable, "-c", code], check=True, env=env, timeout=300)


class FakePhysics:
    """A stand-in physics backend: every execution succeeds after 2.5 simulated seconds."""

    def __init__(self, context: ExecutorContext) -> None:
        self.context = context

    def execute(self, task, steps, seed=None) -> ExecutionResult:
        outcomes = tuple(StepOutcome(i, s.describe(), True, None, 0.5) for i, s in enumerate(steps))
        return ExecutionResult(True, None, outcomes, 2.5, 0.0)

    def render(self) -> np.ndarray:
        return np.full((32, 32, 3), 7, np.uint8)

    def close(self) -> None:
        pass


def test_a_registered_physics_backend_plugs_in(restore_physics) -> None:
    register_executor("physics", FakePhysics)
    env = gym.make("SkillKG/Pour-v0", execution="physics", render_mode="rgb_array")
    env.reset(seed=0, options={"task": "Pour_Coffee_c"})
    _, reward, _, _, info = env.step(0)
    assert info["sim_time_s"] == 2.5 and info["execution_success"] and reward == 1.0
    assert info["step_outcomes"][0]["sim_time_s"] == 0.5
    assert env.render().shape == (32, 32, 3)
    with pytest.raises(OptionError, match="the 'physics' executor cannot run one step at a time"):
        gym.make("SkillKG/MakeDrinkPrimitives-v0", execution="physics")


def test_a_factory_must_return_an_executor(restore_physics, catalogue, kb) -> None:
    register_executor("physics", lambda context: object())
    with pytest.raises(TypeError, match="lacks execute"):
        make_executor("physics", ExecutorContext(catalogue, kb))
    with pytest.raises(ValueError, match="unknown execution 'quantum'"):
        register_executor("quantum", FakePhysics)
