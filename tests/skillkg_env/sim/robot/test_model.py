"""The UR5 model against Universal Robots' published DH parameters and limits."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from skillkg_env.sim.robot import model as robot
from skillkg_env.sim.robot.model import RobotIndex

UR5_LINK_MASSES = (3.7, 8.393, 2.33, 1.219, 1.219, 0.1879)  # kg
LINKS = (
    "shoulder_link",
    "upper_arm_link",
    "forearm_link",
    "wrist_1_link",
    "wrist_2_link",
    "wrist_3_link",
)


@pytest.fixture(scope="module")
def arm() -> tuple[mujoco.MjModel, mujoco.MjData]:
    model = mujoco.MjModel.from_xml_path(str(robot.UR5_XML))
    return model, mujoco.MjData(model)


def test_flange_matches_dh_forward_kinematics(arm):
    model, data = arm
    site = model.site(robot.FLANGE_SITE).id
    rng = np.random.default_rng(7)
    for _ in range(5):
        q = rng.uniform(robot.JOINT_LIMITS[:, 0], robot.JOINT_LIMITS[:, 1])
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        expected = robot.dh_forward_kinematics(q)
        assert np.linalg.norm(data.site_xpos[site] - expected[:3, 3]) < 1e-3  # 1 mm
        rotation = data.site_xmat[site].reshape(3, 3)
        angle = np.arccos(np.clip((np.trace(rotation.T @ expected[:3, :3]) - 1) / 2, -1, 1))
        assert angle < 1e-3  # rad


def test_reach_is_about_850_mm(arm):
    model, data = arm
    data.qpos[:] = 0.0  # DH zero: arm stretched out horizontally
    mujoco.mj_kinematics(model, data)
    flange = data.site(robot.FLANGE_SITE).xpos
    assert np.linalg.norm(flange[:2]) == pytest.approx(0.85, abs=0.015)  # m
    assert flange[2] == pytest.approx(robot.DH_D[0] - robot.DH_D[4], abs=1e-9)


def test_masses_limits_and_torques(arm):
    model, _ = arm
    masses = [model.body_mass[model.body(name).id] for name in LINKS]
    np.testing.assert_allclose(masses, UR5_LINK_MASSES)
    ranges = np.array([model.joint(name).range for name in robot.ARM_JOINTS])
    np.testing.assert_allclose(ranges, robot.JOINT_LIMITS)
    force = np.array([model.actuator(name).forcerange for name in robot.ARM_ACTUATORS])
    np.testing.assert_allclose(force[:, 1], robot.TORQUE_LIMITS)
    np.testing.assert_allclose(force[:, 0], -robot.TORQUE_LIMITS)
    assert np.all(model.dof_armature > 0) and np.all(model.dof_damping > 0)


def test_home_keyframe_holds_against_gravity(arm):
    model, data = arm
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    np.testing.assert_allclose(data.qpos, robot.HOME_QPOS)
    for _ in range(500):  # 1 s
        mujoco.mj_step(model, data)
    assert np.max(np.abs(data.qpos - robot.HOME_QPOS)) < 1e-3
    flange = data.site(robot.FLANGE_SITE).xmat.reshape(3, 3)
    assert flange[2, 2] == pytest.approx(-1.0, abs=1e-3)  # pointing down


def test_robot_index_resolves_scene_names(drink_scene):
    model, data = drink_scene
    index = RobotIndex.from_model(model)
    assert index.joint_names[0] == "ur5/shoulder_pan_joint"
    assert index.tcp_site == "ur5/gripper/tcp"
    np.testing.assert_allclose(index.arm_qpos(data), robot.HOME_QPOS)
    assert index.gripper_body_ids <= index.body_ids
    assert np.all(index.kp > 0) and np.all(index.kv > 0)
    position, rotation = index.tcp_pose(data)
    assert position[2] > 0.75 + 0.2  # well above the table
    assert rotation[2, 2] == pytest.approx(-1.0)


def test_robot_index_names_missing_elements():
    model = mujoco.MjModel.from_xml_path(str(robot.UR5_XML))
    with pytest.raises(KeyError, match="build_scene"):
        RobotIndex.from_model(model)
