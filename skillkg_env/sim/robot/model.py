"""The UR5 + 2F-85 model: its files, names, constants, and an index into compiled scenes.

Everything here is about the robot alone: names as they appear in a scene built by
:func:`skillkg_env.sim.world.scene.build_scene` (the arm is attached under
:data:`~skillkg_env.sim.naming.ROBOT_PREFIX`, the gripper under
:data:`~skillkg_env.sim.naming.GRIPPER_PREFIX`), the home pose, the UR5's published limits, the
DH parameters used to check the model, the gripper's pads, and :class:`RobotIndex`, which
resolves those names to ids and addresses of one compiled :class:`mujoco.MjModel` once.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from skillkg_env.sim.naming import GRIPPER_PREFIX, ROBOT_PREFIX

ASSETS_DIR = Path(__file__).resolve().parents[2] / "assets"
UR5_XML = ASSETS_DIR / "ur5.xml"
GRIPPER_XML = ASSETS_DIR / "gripper_2f85.xml"

ARM_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)
ARM_ACTUATORS = ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")
GRIPPER_ACTUATOR = "fingers"
FINGER_JOINTS = ("left_finger_joint", "right_finger_joint")
TCP_SITE = "tcp"
FLANGE_SITE = "attachment_site"
GRIPPER_BASE_BODY = "gripper_base"
PAD_GEOMS = ("left_pad_geom", "right_pad_geom")
PAD_HALF_HEIGHT = 0.016  # m, pads' half height (gripper_2f85.xml): their reach below the tcp

# Home: facing +x (the DH zero points along -x), upper arm vertical, forearm horizontal, tool
# pointing down (rad).
HOME_QPOS = np.array([np.pi, -np.pi / 2, np.pi / 2, -np.pi / 2, -np.pi / 2, 0.0])

# UR5 CB-series limits.
JOINT_LIMITS = np.array([[-2 * np.pi, 2 * np.pi]] * 6)  # rad
JOINT_LIMITS[2] = (-np.pi, np.pi)  # rad, the elbow
MAX_JOINT_VELOCITY = np.full(6, np.pi)  # rad/s, the UR5 datasheet (180 deg/s)
# Conservative planning limits for time parameterisation.
PLANNING_VELOCITY = np.full(6, 1.5)  # rad/s
PLANNING_ACCELERATION = np.full(6, 4.0)  # rad/s^2
TORQUE_LIMITS = np.array([150.0, 150.0, 150.0, 28.0, 28.0, 28.0])  # N·m

# Standard DH parameters published by Universal Robots for the UR5 (CB-series).
DH_D = np.array([0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823])  # m
DH_A = np.array([0.0, -0.425, -0.39225, 0.0, 0.0, 0.0])  # m
DH_ALPHA = np.array([np.pi / 2, 0.0, 0.0, np.pi / 2, -np.pi / 2, 0.0])  # rad

GRIPPER_OPEN = 0.0  # m, finger travel command: pads 85 mm apart
GRIPPER_CLOSED = 0.0425  # m, finger travel command: pads touching
# m, finger travel command that closes and squeezes: 6 mm past the pads touching, so the
# 10,000 N/m servo (gripper_2f85.xml) stays at its 60 N limit whatever the object's width, as
# the force-regulated 2F-85 does (at GRIPPER_CLOSED a 10 mm spoon handle got 51 N of the 60 N)
GRIPPER_SQUEEZE = GRIPPER_CLOSED + 0.006
GRIPPER_STROKE = 0.085  # m


def dh_forward_kinematics(q: np.ndarray) -> np.ndarray:
    """Flange pose in the base frame from the UR5 standard DH parameters.

    Args:
        q: Joint angles, shape (6,), rad.

    Returns:
        The 4x4 homogeneous transform of DH frame {6} (the tool flange) in frame {0}.
    """
    transform = np.eye(4)
    for theta, d, a, alpha in zip(q, DH_D, DH_A, DH_ALPHA, strict=True):
        ct, st = np.cos(theta), np.sin(theta)
        ca, sa = np.cos(alpha), np.sin(alpha)
        link = np.array(
            [
                [ct, -st * ca, st * sa, a * ct],
                [st, ct * ca, -ct * sa, a * st],
                [0.0, sa, ca, d],
                [0.0, 0.0, 0.0, 1.0],
            ]
        )
        transform = transform @ link
    return transform


def _id(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    index = mujoco.mj_name2id(model, kind, name)
    if index < 0:
        raise KeyError(
            f"{kind.name} {name!r} not found in the model; build it with "
            "skillkg_env.sim.world.scene.build_scene so that the robot names are prefixed as "
            "expected"
        )
    return index


@dataclass(frozen=True)
class RobotIndex:
    """Ids and addresses of the robot in one compiled model.

    Attributes:
        joint_ids: Arm joint ids, shape (6,).
        qpos_adr: Arm qpos addresses, shape (6,).
        dof_adr: Arm dof addresses, shape (6,).
        actuator_ids: Arm actuator ids, shape (6,).
        gripper_actuator_id: The finger actuator id.
        finger_qpos_adr: qpos addresses of the two finger joints, shape (2,).
        tcp_site_id: Id of the ``tcp`` site.
        gripper_body_id: Id of the gripper base body.
        body_ids: Ids of every robot body (arm and gripper).
        gripper_body_ids: Ids of the gripper bodies (base and fingers).
        joint_names: Full (prefixed) arm joint names.
        tcp_site: Full (prefixed) tcp site name.
        kp: Position gains of the arm actuators, shape (6,), N·m/rad.
        kv: Velocity gains of the arm actuators, shape (6,), N·m·s/rad.
        limits: Arm joint ranges, shape (6, 2), rad.
    """

    joint_ids: np.ndarray
    qpos_adr: np.ndarray
    dof_adr: np.ndarray
    actuator_ids: np.ndarray
    gripper_actuator_id: int
    finger_qpos_adr: np.ndarray
    tcp_site_id: int
    gripper_body_id: int
    body_ids: frozenset[int]
    gripper_body_ids: frozenset[int]
    joint_names: tuple[str, ...]
    tcp_site: str
    kp: np.ndarray
    kv: np.ndarray
    limits: np.ndarray

    @classmethod
    def from_model(cls, model: mujoco.MjModel) -> RobotIndex:
        """Resolve the robot's names in ``model``.

        Raises:
            KeyError: If the model lacks a robot element (names the element and the fix).
        """
        joint_names = tuple(ROBOT_PREFIX + name for name in ARM_JOINTS)
        joint_ids = np.array([_id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in joint_names])
        actuator_ids = np.array(
            [_id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, ROBOT_PREFIX + n) for n in ARM_ACTUATORS]
        )
        fingers = [_id(model, mujoco.mjtObj.mjOBJ_JOINT, GRIPPER_PREFIX + n) for n in FINGER_JOINTS]
        base_id = _id(model, mujoco.mjtObj.mjOBJ_BODY, ROBOT_PREFIX + "base")
        gripper_id = _id(model, mujoco.mjtObj.mjOBJ_BODY, GRIPPER_PREFIX + GRIPPER_BASE_BODY)
        bodies = subtree(model, base_id)
        gripper_bodies = subtree(model, gripper_id)
        return cls(
            joint_ids=joint_ids,
            qpos_adr=model.jnt_qposadr[joint_ids].copy(),
            dof_adr=model.jnt_dofadr[joint_ids].copy(),
            actuator_ids=actuator_ids,
            gripper_actuator_id=_id(
                model, mujoco.mjtObj.mjOBJ_ACTUATOR, GRIPPER_PREFIX + GRIPPER_ACTUATOR
            ),
            finger_qpos_adr=model.jnt_qposadr[fingers].copy(),
            tcp_site_id=_id(model, mujoco.mjtObj.mjOBJ_SITE, GRIPPER_PREFIX + TCP_SITE),
            gripper_body_id=gripper_id,
            body_ids=frozenset(bodies),
            gripper_body_ids=frozenset(gripper_bodies),
            joint_names=joint_names,
            tcp_site=GRIPPER_PREFIX + TCP_SITE,
            kp=model.actuator_gainprm[actuator_ids, 0].copy(),
            kv=-model.actuator_biasprm[actuator_ids, 2].copy(),
            limits=model.jnt_range[joint_ids].copy(),
        )

    def arm_qpos(self, data: mujoco.MjData) -> np.ndarray:
        """A copy of the arm joint angles, shape (6,), rad."""
        return data.qpos[self.qpos_adr].copy()

    def set_arm_qpos(self, model: mujoco.MjModel, data: mujoco.MjData, q: np.ndarray) -> None:
        """Set the arm angles (and matching position targets), zero the arm velocities.

        Meant for resets only: during an episode the arm moves through its actuators.
        """
        data.qpos[self.qpos_adr] = q
        data.qvel[self.dof_adr] = 0.0
        data.ctrl[self.actuator_ids] = q
        mujoco.mj_forward(model, data)

    def tcp_pose(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """World position (3,) and rotation matrix (3, 3) of the tcp site (after kinematics)."""
        return (
            data.site_xpos[self.tcp_site_id].copy(),
            data.site_xmat[self.tcp_site_id].reshape(3, 3).copy(),
        )


def subtree(model: mujoco.MjModel, root: int) -> list[int]:
    """Ids of body ``root`` and all its descendants, in id order."""
    ids = [root]
    members = {root}
    for body in range(root + 1, model.nbody):  # bodies are numbered depth-first
        if model.body_parentid[body] in members:
            ids.append(body)
            members.add(body)
    return ids
