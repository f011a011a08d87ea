"""Inverse kinematics of the tcp site."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from skillkg_env.sim import AREAS, IKSolver, area_position, solve_ik, top_down_quat
from skillkg_env.sim.robot.ik import POSITION_TOLERANCE, wrap_into_limits
from skillkg_env.sim.robot.model import HOME_QPOS, RobotIndex


@pytest.fixture(scope="module")
def solver(drink_scene) -> IKSolver:
    model, _ = drink_scene
    return IKSolver(model)


def tcp_pose(model: mujoco.MjModel, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Forward kinematics of the tcp on a scratch data."""
    index = RobotIndex.from_model(model)
    data = mujoco.MjData(model)
    data.qpos[index.qpos_adr] = q
    mujoco.mj_kinematics(model, data)
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, data.site_xmat[index.tcp_site_id])
    return data.site_xpos[index.tcp_site_id].copy(), quat


@pytest.mark.parametrize("area", list(AREAS))
@pytest.mark.parametrize("height", [0.12, 0.3])
@pytest.mark.parametrize("yaw", [0.0, np.pi / 2])
def test_reachable_targets_above_each_area(solver, drink_scene, area, height, yaw):
    model, data = drink_scene
    target = area_position(area) + np.array([0.0, 0.0, height])
    quat = top_down_quat(yaw)
    result = solver.solve(target, quat, data=data)
    assert result.success, result
    assert result.pos_err <= POSITION_TOLERANCE
    position, reached = tcp_pose(model, result.qpos)
    assert np.linalg.norm(position - target) <= POSITION_TOLERANCE
    assert abs(np.dot(reached, quat)) == pytest.approx(1.0, abs=1e-4)
    limits = solver.index.limits
    assert np.all((result.qpos >= limits[:, 0]) & (result.qpos <= limits[:, 1]))


def test_position_only_target(solver, drink_scene):
    _, data = drink_scene
    target = area_position("production_area") + np.array([0.0, 0.0, 0.2])
    result = solver.solve(target, data=data)
    assert result.success and result.rot_err == 0.0


def test_unreachable_target_is_a_failure_not_an_error(solver, drink_scene):
    _, data = drink_scene
    result = solver.solve([2.0, 0.0, 1.0], top_down_quat(), data=data, restarts=3)
    assert not result.success
    assert result.message == "unreachable"
    assert result.pos_err > 0.5
    assert result.attempts == 4
    assert result.qpos.shape == (6,)


def test_caller_state_is_untouched(solver, drink_scene):
    _, data = drink_scene
    before = data.qpos.copy()
    solver.solve(
        area_position("material_area_1") + np.array([0, 0, 0.2]), top_down_quat(), data=data
    )
    np.testing.assert_array_equal(data.qpos, before)


def test_validity_check_rejects_solutions(solver, drink_scene):
    _, data = drink_scene
    target = area_position("production_area") + np.array([0.0, 0.0, 0.2])
    result = solver.solve(target, top_down_quat(), data=data, restarts=2, is_valid=lambda q: False)
    assert not result.success and result.message == "invalid"


def test_solve_ik_convenience_matches_solver(drink_scene):
    model, data = drink_scene
    target = area_position("stirring_area") + np.array([0.0, 0.0, 0.15])
    result = solve_ik(model, data, target, top_down_quat())
    assert result.success


def test_wrap_into_limits_picks_the_equivalent_angle_nearest_reference():
    limits = np.array([[-np.pi, np.pi], [-2 * np.pi, 2 * np.pi]])
    q = np.array([3 * np.pi / 2, 5.0])
    wrapped = wrap_into_limits(q, limits, reference=np.array([0.0, -1.0]))
    np.testing.assert_allclose(wrapped, [-np.pi / 2, 5.0 - 2 * np.pi])


def test_home_pose_is_top_down(drink_scene):
    model, _ = drink_scene
    _, quat = tcp_pose(model, HOME_QPOS)
    assert abs(np.dot(quat, top_down_quat(np.pi / 2))) == pytest.approx(1.0, abs=1e-6) or abs(
        np.dot(quat, top_down_quat(-np.pi / 2))
    ) == pytest.approx(1.0, abs=1e-6)


def test_linear_path_keeps_the_tcp_on_a_straight_line(solver, drink_scene):
    model, data = drink_scene
    start = solver.solve(
        area_position("production_area") + np.array([0.0, 0.0, 0.25]), top_down_quat(), data=data
    )
    goal = area_position("production_area") + np.array([0.05, 0.05, 0.1])
    result = solver.linear_path(start.qpos, goal, top_down_quat(0.5), data=data)
    assert result.success, result.message
    first, _ = tcp_pose(model, result.path[0])
    points = np.array([tcp_pose(model, q)[0] for q in result.path])
    direction = (goal - first) / np.linalg.norm(goal - first)
    offsets = points - first
    off_line = offsets - np.outer(offsets @ direction, direction)
    assert np.max(np.linalg.norm(off_line, axis=1)) < POSITION_TOLERANCE
    assert np.max(np.linalg.norm(np.diff(points, axis=0), axis=1)) <= 0.0101
    np.testing.assert_allclose(points[-1], goal, atol=POSITION_TOLERANCE)
    _, last_quat = tcp_pose(model, result.path[-1])
    assert abs(np.dot(last_quat, top_down_quat(0.5))) == pytest.approx(1.0, abs=1e-4)


def test_linear_path_out_of_reach_fails_with_a_reason(solver, drink_scene):
    _, data = drink_scene
    result = solver.linear_path(HOME_QPOS, np.array([1.6, 0.0, 1.0]), data=data)
    assert not result.success
    assert "waypoint" in result.message
    assert len(result.path) >= 1
