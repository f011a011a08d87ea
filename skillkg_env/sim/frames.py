"""Rotations and orientations shared by the world build, the robot's motions and the primitives.

Pure arithmetic (no model, no state). Quaternions are MuJoCo's (w, x, y, z); rotation
matrices are 3x3 and map body coordinates to world coordinates.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np


def yaw_of(rotation: np.ndarray) -> float:
    """Heading of a frame's x axis about world z, rad."""
    return math.atan2(rotation[1, 0], rotation[0, 0])


def yaw_rotation(yaw: float) -> np.ndarray:
    """Rotation matrix about the vertical by ``yaw`` rad (a frame standing level)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def yaw_quat(yaw: float) -> list[float]:
    """Quaternion (w, x, y, z) of a turn about the vertical by ``yaw`` rad."""
    return [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]


def quat_of(rotation: np.ndarray) -> np.ndarray:
    """A unit quaternion (w, x, y, z) from a rotation matrix."""
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, np.asarray(rotation, dtype=float).ravel())
    return quat


def mat_of(quat: np.ndarray) -> np.ndarray:
    """A rotation matrix from a unit quaternion (w, x, y, z)."""
    rotation = np.empty(9)
    mujoco.mju_quat2Mat(rotation, np.asarray(quat, dtype=float))
    return rotation.reshape(3, 3)


def axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation matrix of ``angle`` rad about unit ``axis``."""
    quat = np.empty(4)
    mujoco.mju_axisAngle2Quat(quat, np.asarray(axis, dtype=float), angle)
    return mat_of(quat)
