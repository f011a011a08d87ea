"""Trajectory tracking in physics."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from skillkg_env.sim import (
    IKSolver,
    area_position,
    engage_grasp_weld,
    hold,
    make_scene,
    release_grasp_weld,
    time_parameterize,
    top_down_quat,
    track,
)
from skillkg_env.sim.robot.model import GRIPPER_CLOSED, HOME_QPOS, RobotIndex
from tests.skillkg_env.sim.helpers import CUP, MAKE_DRINK, warnings


@pytest.fixture()
def scene():
    model, data = make_scene(MAKE_DRINK)
    return model, data, RobotIndex.from_model(model)


def test_tracking_reaches_a_pregrasp_pose(scene):
    model, data, index = scene
    target = area_position("material_area_1") + np.array([0.0, 0.0, 0.25])
    goal = IKSolver(model, index).solve(target, top_down_quat(np.pi / 2), data=data)
    trajectory = time_parameterize(np.array([HOME_QPOS, goal.qpos]))
    result = track(model, data, trajectory, index=index)
    assert result.success, result
    assert result.final_error <= 0.005
    assert result.max_error < 0.01  # rad, with the velocity feed-forward
    assert result.sim_time == pytest.approx(trajectory.duration, abs=0.3)
    tcp = data.site_xpos[index.tcp_site_id]
    assert np.linalg.norm(tcp - target) < 0.005  # m
    assert warnings(data) == {}


def test_tracking_through_several_waypoints(scene):
    model, data, index = scene
    path = np.array([HOME_QPOS, HOME_QPOS + np.array([0.4, 0.2, -0.3, 0.1, 0.0, 0.5]), HOME_QPOS])
    result = track(model, data, time_parameterize(path), index=index)
    assert result.success
    np.testing.assert_allclose(index.arm_qpos(data), HOME_QPOS, atol=0.005)


def test_blocked_motion_times_out(scene):
    model, data, index = scene
    # Drive the tcp 5 cm into the table: the arm stops on the table and never settles there.
    target = area_position("production_area") + np.array([0.12, 0.0, -0.05])
    goal = IKSolver(model, index).solve(target, top_down_quat(), data=data)
    assert goal.success
    result = track(
        model, data, time_parameterize([HOME_QPOS, goal.qpos]), index=index, settle_timeout=0.3
    )
    assert result.status == "timeout"
    assert result.final_error > 0.01
    assert data.site_xpos[index.tcp_site_id][2] > 0.75 - 0.01  # did not pass through


def test_step_callback_stops_tracking(scene):
    model, data, index = scene
    path = np.array([HOME_QPOS, HOME_QPOS + np.array([0.5, 0.0, 0.0, 0.0, 0.0, 0.0])])
    result = track(
        model,
        data,
        time_parameterize(path),
        index=index,
        step_callback=lambda m, d: d.time > 0.2,
    )
    assert result.status == "stopped"
    assert result.sim_time == pytest.approx(0.2, abs=0.01)


def test_divergence_is_reported_as_unstable(scene):
    model, data, index = scene
    data.qvel[index.dof_adr] = 1e12  # a blow-up MuJoCo detects and resets
    path = np.array([HOME_QPOS, HOME_QPOS + 0.1])
    result = track(model, data, time_parameterize(path), index=index)
    assert result.status == "unstable"


def test_hold_closes_the_gripper(scene):
    model, data, index = scene
    data.ctrl[index.gripper_actuator_id] = GRIPPER_CLOSED
    result = hold(model, data, 1.0)
    assert result.success
    np.testing.assert_allclose(data.qpos[index.finger_qpos_adr], GRIPPER_CLOSED, atol=2e-3)
    np.testing.assert_allclose(index.arm_qpos(data), HOME_QPOS, atol=1e-3)


def test_nan_state_is_unstable(scene):
    model, data, index = scene
    data.qpos[index.qpos_adr[0]] = np.nan
    result = hold(model, data, 0.1)
    assert result.status == "unstable"
    assert data.warning[mujoco.mjtWarning.mjWARN_BADQPOS].number > 0


def test_top_down_grasp_lifts_the_cup(scene):
    """The gripper holds the 75 mm cup by friction alone (no weld) while the arm lifts it."""
    model, data, index = scene
    solver = IKSolver(model, index)
    cup = model.body("cup/").id
    base = data.xpos[cup].copy()
    quat = top_down_quat(np.pi / 2)
    above = solver.solve(base + np.array([0.0, 0.0, 0.2]), quat, data=data)
    assert track(model, data, time_parameterize([HOME_QPOS, above.qpos]), index=index).success
    grip = CUP.size[2] - 0.02  # m, pads over the top 4 cm of the wall
    for height, close in ((grip, True), (grip + 0.1, False)):
        line = solver.linear_path(index.arm_qpos(data), base + np.array([0.0, 0.0, height]), quat)
        assert line.success
        slow = time_parameterize(
            line.path, np.full(6, 0.3), np.full(6, 2.0), stop_at_waypoints=False
        )
        assert track(model, data, slow, index=index).success
        if close:
            data.ctrl[index.gripper_actuator_id] = GRIPPER_CLOSED
            assert hold(model, data, 0.5).success
            gap = 0.085 - 2 * data.qpos[index.finger_qpos_adr]
            np.testing.assert_allclose(gap, CUP.size[0], atol=0.002)  # pads rest on the wall
    assert data.xpos[cup][2] - base[2] > 0.09
    assert warnings(data) == {}


def test_same_inputs_give_the_same_physics():
    finals = []
    for _ in range(2):
        model, data = make_scene(MAKE_DRINK)
        index = RobotIndex.from_model(model)
        goal = IKSolver(model, index).solve(
            area_position("material_area_2") + np.array([0.0, 0.0, 0.3]), top_down_quat(), data=data
        )
        track(model, data, time_parameterize([HOME_QPOS, goal.qpos]), index=index)
        finals.append(data.qpos.copy())
    np.testing.assert_array_equal(finals[0], finals[1])


def test_grasp_weld_carries_an_object_and_releases_it(scene):
    model, data, index = scene
    kettle = model.body("kettle/").id
    start = data.xpos[kettle].copy()
    engage_grasp_weld(model, data, "kettle")  # held at its current offset from the gripper
    assert hold(model, data, 0.2).success
    np.testing.assert_allclose(data.xpos[kettle], start, atol=0.002)  # no jump on engaging
    solver = IKSolver(model, index)
    tcp = data.site_xpos[index.tcp_site_id].copy()
    up = solver.linear_path(index.arm_qpos(data), tcp + np.array([0.0, 0.0, 0.08]), data=data)
    assert up.success
    lift = time_parameterize(up.path, stop_at_waypoints=False)
    # The uncompensated 1 kg payload 30 cm off the wrist makes the wrist servos sag ~6 mrad.
    assert track(model, data, lift, index=index, tolerance=0.01).success
    assert data.xpos[kettle][2] - start[2] == pytest.approx(0.08, abs=0.005)
    particles = [b for b in range(model.nbody) if model.body(b).name.startswith("kettle_particle")]
    assert np.all(data.xpos[particles][:, 2] > start[2] + 0.08)  # the water came along
    release_grasp_weld(model, data, "kettle")
    assert hold(model, data, 0.6).success
    assert data.xpos[kettle][2] == pytest.approx(start[2], abs=0.005)  # back on the table
    assert warnings(data) == {}
