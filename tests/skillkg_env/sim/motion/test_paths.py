"""The path planner reads an arm through its protocol: no robot needed, nothing stepped."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from kg.makedrink import load_catalogue
from skillkg_env.sim.motion.errors import PrimitiveError
from skillkg_env.sim.motion.paths import PathPlanner
from skillkg_env.sim.robot.ik import IKSolver, top_down_quat
from skillkg_env.sim.world import NOMINAL, World, build_world
from skillkg_env.sim.world.scene import area_position


@dataclass
class BareArm:
    """The least an arm must offer the planner (the robot offers more)."""

    world: World
    ik: IKSolver
    held: str | None = None


@pytest.fixture(scope="module")
def arm() -> BareArm:
    world = build_world(load_catalogue(), "Pour_Coffee_e", seed=0, randomization=NOMINAL)
    return BareArm(world, IKSolver(world.model, world.index))


def test_a_joint_plan_over_an_area_leaves_the_state_untouched(arm) -> None:
    paths = PathPlanner(arm)
    qpos, time = arm.world.data.qpos.copy(), arm.world.data.time
    target = area_position("stirring_area") + np.array([0.0, 0.0, 0.25])
    goal = paths.solve(target, top_down_quat(0.0), "reaching over the stirring area")
    path = paths.plan(goal, "reaching over the stirring area")
    np.testing.assert_allclose(path[0], arm.world.index.arm_qpos(arm.world.data))
    np.testing.assert_allclose(path[-1], goal)
    np.testing.assert_allclose(paths.fk(goal)[0], target, atol=1e-3)
    assert np.array_equal(arm.world.data.qpos, qpos) and arm.world.data.time == time
    assert paths.plans == 1 and paths.random_plans == 0  # a deterministic strategy sufficed


def test_out_of_reach_is_a_primitive_failure(arm) -> None:
    paths = PathPlanner(arm)
    with pytest.raises(PrimitiveError, match=r"^ik_unreachable: reaching the moon"):
        paths.solve(np.array([3.0, 0.0, 1.0]), top_down_quat(0.0), "reaching the moon")
    with pytest.raises(PrimitiveError, match=r"^ik_unreachable: going far: pose 0"):
        paths.pose_path([(np.array([3.0, 0.0, 1.0]), top_down_quat(0.0))], "going far")
