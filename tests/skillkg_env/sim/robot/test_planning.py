"""Collision checking, RRTConnect planning and time parameterisation."""

from __future__ import annotations

import itertools

import mujoco
import numpy as np
import pytest

from skillkg_env.sim import (
    AREAS,
    CheckerConfig,
    CollisionChecker,
    IKSolver,
    JointPlanner,
    ObjectSpec,
    PlannerConfig,
    area_position,
    make_scene,
    time_parameterize,
    top_down_quat,
)
from skillkg_env.sim.robot.model import HOME_QPOS, PLANNING_ACCELERATION, PLANNING_VELOCITY
from tests.skillkg_env.sim.helpers import CUP, MAKE_DRINK

# A 45 cm tall box between the two material areas forces the planner around it.
WALL = ObjectSpec(
    "wall",
    "carton",
    (0.08, 0.12, 0.45),
    5.0,
    (0.5, 0.5, 0.5, 1.0),
    "production_area",
    offset=(-0.08, 0.0),
)


@pytest.fixture(scope="module")
def setup(drink_scene):
    model, data = drink_scene
    checker = CollisionChecker(model, data)
    return model, data, IKSolver(model), checker, JointPlanner(checker, PlannerConfig(seed=5))


def path_is_free(planner: JointPlanner, path: np.ndarray) -> bool:
    return all(planner.motion_valid(a, b) for a, b in itertools.pairwise(path))


def test_home_is_valid_and_margin_is_applied(setup):
    _, _, _, checker, _ = setup
    assert checker.is_valid(HOME_QPOS)
    robot_geoms = [g for g in range(checker.model.ngeom) if checker.model.geom_contype[g] == 2]
    assert robot_geoms and np.all(checker.model.geom_margin[robot_geoms] == 0.01)


@pytest.mark.parametrize("area", list(AREAS))
def test_plans_from_home_to_a_pregrasp_above_each_area(setup, area):
    _, data, solver, checker, planner = setup
    goal = solver.solve(
        area_position(area) + np.array([0.0, 0.0, 0.25]),
        top_down_quat(np.pi / 2),
        data=data,
        is_valid=checker.is_valid,
    )
    assert goal.success
    result = planner.plan(HOME_QPOS, goal.qpos)
    assert result.success, result.status
    np.testing.assert_allclose(result.path[0], HOME_QPOS)
    np.testing.assert_allclose(result.path[-1], goal.qpos)
    assert path_is_free(planner, result.path)


def test_goal_inside_the_table_fails_cleanly(setup):
    _, data, solver, _, planner = setup
    below = solver.solve(
        area_position("production_area") + np.array([0.0, 0.0, -0.03]), top_down_quat(), data=data
    )
    assert below.success  # kinematically fine, but in collision
    result = planner.plan(HOME_QPOS, below.qpos)
    assert not result.success
    assert result.status == "invalid_goal"
    assert result.path.shape == (0, 6)


def test_goal_outside_joint_limits_is_invalid(setup):
    _, _, _, _, planner = setup
    goal = HOME_QPOS.copy()
    goal[2] = 3.5  # beyond the elbow's ±pi
    assert planner.plan(HOME_QPOS, goal).status == "invalid_goal"


def test_rrt_connect_goes_around_an_obstacle():
    model, data = make_scene([WALL])
    solver = IKSolver(model)
    checker = CollisionChecker(model, data)
    planner = JointPlanner(checker, PlannerConfig(seed=11, timeout=5.0))
    quat = top_down_quat(np.pi / 2)
    start = solver.solve(area_position("material_area_1") + np.array([0, 0, 0.12]), quat, data=data)
    goal = solver.solve(area_position("material_area_2") + np.array([0, 0, 0.12]), quat, data=data)
    assert start.success and goal.success
    assert not planner.motion_valid(start.qpos, goal.qpos)  # the straight line hits the wall
    result = planner.plan(start.qpos, goal.qpos)
    assert result.success and result.status == "planned"
    assert len(result.path) >= 3
    assert path_is_free(planner, result.path)


def test_ignored_and_attached_bodies(setup):
    model, data, solver, _, _ = setup
    # The tcp inside the cup: a collision, unless the cup is ignored.
    inside_cup = solver.solve(
        area_position("production_area") + np.array([0.0, 0.0, 0.06]), top_down_quat(), data=data
    )
    assert inside_cup.success
    assert not CollisionChecker(model, data).is_valid(inside_cup.qpos)
    ignoring = CollisionChecker(model, data, CheckerConfig(ignore_bodies=("cup/",)))
    assert ignoring.is_valid(inside_cup.qpos)
    # Holding the cup: it moves rigidly with the gripper. On the table it touches the table.
    assert not CollisionChecker(model, data, CheckerConfig(attached_body="cup/")).is_valid(
        HOME_QPOS
    )
    lift_off = CheckerConfig(attached_body="cup/", attached_may_touch=("table",))
    assert CollisionChecker(model, data, lift_off).is_valid(HOME_QPOS)
    lifted = mujoco.MjData(model)
    lifted.qpos[:] = data.qpos
    cup = model.body("cup/").id
    lifted.qpos[model.jnt_qposadr[model.body_jntadr[cup]] + 2] += 0.05  # 5 cm up
    held = CollisionChecker(model, lifted, CheckerConfig(attached_body="cup/"))
    assert held.is_valid(HOME_QPOS)
    index = held.index
    home_tcp = index.tcp_pose(data)[0]
    home_quat = np.empty(4)
    mujoco.mju_mat2Quat(home_quat, data.site_xmat[index.tcp_site_id])
    lowered = solver.solve(home_tcp - np.array([0.0, 0.0, 0.1]), home_quat, data=data)
    assert lowered.success
    assert CollisionChecker(model, data).is_valid(lowered.qpos)
    assert not held.is_valid(lowered.qpos)  # the carried cup would sink 5 cm into the table
    assert any("cup/" in a or "cup/" in b for a, b, _ in held.contacts(lowered.qpos))


def test_time_parameterisation_respects_limits():
    path = np.array([HOME_QPOS, HOME_QPOS + np.array([0.8, -0.3, 0.4, 0.1, 0.0, 2.0]), HOME_QPOS])
    trajectory = time_parameterize(path)
    dt = 0.002
    times = np.arange(0.0, trajectory.duration + dt, dt)
    q, qd = trajectory.sample(times)
    np.testing.assert_allclose(q[0], path[0])
    np.testing.assert_allclose(q[-1], path[-1], atol=1e-9)
    np.testing.assert_allclose(trajectory.sample(trajectory.starts[1])[0], path[1], atol=1e-9)
    assert np.all(np.abs(qd) <= PLANNING_VELOCITY + 1e-9)
    qdd = np.diff(qd, axis=0) / dt
    assert np.all(np.abs(qdd) <= PLANNING_ACCELERATION * 1.01 + 1e-6)
    np.testing.assert_allclose(np.diff(q, axis=0) / dt, (qd[1:] + qd[:-1]) / 2, atol=2e-2)
    # The slowest joint (wrist 3, 2 rad) sets each segment's time: at least 2 / 1.5 s.
    assert trajectory.durations[0] >= 2.0 / PLANNING_VELOCITY[5]


def test_short_move_uses_a_triangular_profile():
    path = np.array([HOME_QPOS, HOME_QPOS + 0.01])
    trajectory = time_parameterize(path)
    _, qd = trajectory.sample(np.linspace(0, trajectory.duration, 101))
    assert trajectory.durations[0] == pytest.approx(2 * np.sqrt(0.01 / PLANNING_ACCELERATION[0]))
    assert np.max(np.abs(qd)) < PLANNING_VELOCITY[0]


def test_cup_scene_only_counts_robot_contacts():
    model, data = make_scene([CUP, *MAKE_DRINK[1:]])
    checker = CollisionChecker(model, data)
    # Particles rest in contact with their containers and objects with the table: none count.
    assert checker.contacts(HOME_QPOS) == []


def test_gliding_through_dense_waypoints():
    arc = np.linspace(0.0, 1.0, 21)[:, None]
    path = HOME_QPOS + arc * np.array([0.6, 0.0, 0.3, 0.0, 0.0, 0.0])
    path[:, 1] += 0.1 * np.sin(np.pi * arc[:, 0])  # a gentle bend
    glide = time_parameterize(path, stop_at_waypoints=False)
    stops = time_parameterize(path)
    assert len(glide.durations) == 1 and len(stops.durations) == 20
    assert glide.duration < stops.duration / 3
    times = np.linspace(0.0, glide.duration, 2001)
    q, qd = glide.sample(times)
    np.testing.assert_allclose(q[-1], path[-1], atol=1e-9)
    assert np.all(np.abs(qd) <= PLANNING_VELOCITY + 1e-9)
    middle = (times > 0.3 * glide.duration) & (times < 0.7 * glide.duration)
    assert np.all(np.linalg.norm(qd[middle], axis=1) > 0.1)  # never stops on the way
